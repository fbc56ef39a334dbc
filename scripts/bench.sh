#!/usr/bin/env bash
# make bench: runs every Google Benchmark program (medians of 5 repetitions) and writes the raw
# results to BUILD/bench-results/*.txt. Results worth keeping go into BENCHMARK.md by hand, with the
# date and the machine (benchmarks are not tests: nothing here fails on a slow machine).
set -euo pipefail
build="$1"
out="$build/bench-results"
mkdir -p "$out"
{ date -u; lscpu | grep 'Model name'; nproc; uptime; } > "$out/machine.txt"
for b in "$build"/bench/bench_*; do
  [ -x "$b" ] || continue
  name=$(basename "$b")
  echo "== $name"
  "$b" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true | tee "$out/$name.txt"
done
echo "bench: raw results in $out (machine: $out/machine.txt)"
