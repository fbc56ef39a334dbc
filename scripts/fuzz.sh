#!/usr/bin/env bash
# `make fuzz`: builds the libFuzzer targets (clang, ASan + UBSan) in BUILD_DIR and runs each one for
# FUZZ_SECONDS on a copy of its seed corpus (fuzz/corpus/<target>/). Fails if any target finds a
# crash, a leak, a timeout, an out-of-memory or a sanitizer report; the reproducer is kept in
# ARTIFACTS/<target>/ (move it to tests/data/fuzz_regressions/<target>/ once fixed).
#
# usage: scripts/fuzz.sh [target ...]      (default: every fuzz/fuzz_*.cpp)
# env:   FUZZ_SECONDS (60 per target), BUILD_DIR (build-fuzz), FUZZ_JOBS (build jobs, nproc),
#        FUZZ_WORK (scratch dir, default BUILD_DIR/fuzz-run), FUZZ_EXTRA (more libFuzzer flags)
set -euo pipefail
cd "$(dirname "$0")/.."
FUZZ_SECONDS=${FUZZ_SECONDS:-60}
BUILD_DIR=${BUILD_DIR:-build-fuzz}
FUZZ_JOBS=${FUZZ_JOBS:-$(nproc)}
FUZZ_WORK=${FUZZ_WORK:-$BUILD_DIR/fuzz-run}
ARTIFACTS=$FUZZ_WORK/artifacts

if [ $# -gt 0 ]; then
  targets=("$@")
else
  targets=()
  for src in fuzz/fuzz_*.cpp; do targets+=("$(basename "$src" .cpp)"); done
fi

if ! command -v "${CXX:-clang++}" >/dev/null; then
  echo "fuzz: needs clang (Debian: apt-get install clang libclang-rt-14-dev)" >&2
  exit 1
fi
CC=${CC:-clang} CXX=${CXX:-clang++} cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPython3_EXECUTABLE=/usr/bin/python3 -DWEARMAP_FUZZ=ON -DWEARMAP_BUILD_TESTS=OFF \
  -DWEARMAP_BUILD_BENCH=OFF >/dev/null
cmake --build "$BUILD_DIR" -j "$FUZZ_JOBS" --target "${targets[@]}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=()
mkdir -p "$FUZZ_WORK"
printf '%-20s %10s %8s %8s %8s %s\n' target execs exec/s corpus seconds result >"$FUZZ_WORK.summary"
for t in "${targets[@]}"; do
  bin=$BUILD_DIR/bin/fuzz/$t
  work=$FUZZ_WORK/corpus/$t
  rm -rf "$work" "$ARTIFACTS/$t" && mkdir -p "$work" "$ARTIFACTS/$t"
  [ -d "fuzz/corpus/$t" ] && cp -r "fuzz/corpus/$t/." "$work/"
  dict=()
  [ -f "fuzz/dict/$t.dict" ] && dict=(-dict="fuzz/dict/$t.dict")
  log=$FUZZ_WORK/$t.log
  echo "== $t: ${FUZZ_SECONDS}s, corpus $(ls "$work" | wc -l) seeds"
  start=$(date +%s)
  set +e
  # shellcheck disable=SC2086
  "$bin" "$work" "${dict[@]}" -max_total_time="$FUZZ_SECONDS" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$ARTIFACTS/$t/" ${FUZZ_EXTRA:-} >"$log" 2>&1
  rc=$?
  set -e
  secs=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  rate=$(( secs > 0 ? ${execs:-0} / secs : 0 ))
  result=ok
  if [ $rc -ne 0 ] || ls "$ARTIFACTS/$t" | grep -q .; then
    result="FAILED (rc $rc): $(ls "$ARTIFACTS/$t" | tr '\n' ' ')"
    failed+=("$t")
    grep -m1 -E 'ERROR: |fuzz: BUG|runtime error' "$log" || tail -5 "$log"
  fi
  printf '%-20s %10s %8s %8s %8s %s\n' "$t" "${execs:-0}" "$rate" "$(ls "$work" | wc -l)" "$secs" "$result" \
    | tee -a "$FUZZ_WORK.summary"
done
echo "summary: $FUZZ_WORK.summary"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: findings in: ${failed[*]} (logs in $FUZZ_WORK/, reproducers in $ARTIFACTS/)" >&2
  exit 1
fi
