#!/usr/bin/env bash
# make demo: the main job on a bundled default. For now: inspect and convert a bundled real scan.
set -euo pipefail
bin="$1"; out="$2"
mkdir -p "$out"
scan=data/hdl32/251370668.pcd
"$bin" info "$scan"
"$bin" convert "$scan" "$out/scan.ply" --voxel 0.1
echo "demo: wrote $out/scan.ply"
