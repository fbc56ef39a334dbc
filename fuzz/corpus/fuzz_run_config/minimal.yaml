mode: scan-to-map
registration: ndt
ndt_resolution_m: 1.0
