#!/usr/bin/env bash
# make demo: simulate a short backpack walk, run the paper's four registration cases on it
# (`wearmap compare`), print Table 4 and leave the reports in $out (default demo-output/).
set -euo pipefail
bin="${1:-build/bin/wearmap}"; out="${2:-demo-output}"
duration="${DEMO_DURATION:-20}"
rm -rf "$out"
mkdir -p "$out"
echo "demo: simulating a ${duration} s walk (2 VLP-16 + IMU, university-floor site) ..."
"$bin" simulate --out "$out/dataset" --duration "$duration" --seed 1
echo "demo: wearmap compare (scan-to-scan / scan-to-map x IMU off / on) ..."
"$bin" compare "$out/dataset" --out "$out/compare" --config data/run.yaml
echo
cat "$out/compare/table.md"
echo
echo "demo: Table 4 in $out/compare/table.md, report: $out/compare/report.html"
echo "demo: the suggested case alone: $out/compare/scan-to-map_imu-on/ (map.las, trajectory.tum, report.html)"
