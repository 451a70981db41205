#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang-14, build/fuzz) and runs each for a while on a
# scratch copy of its seed corpus (docs/fuzzing.md). One line per target: executions, coverage
# (libFuzzer's cov: edges and ft: features at the end), result. Exit 1 when a target found a
# crash, leak, timeout or out-of-memory; its reproducer's path is printed.
#   scripts/fuzz.sh [TARGET...]        every target when none is named (fuzz_read_trc or read_trc)
# Environment:
#   FUZZ_SECONDS=60     per target (-max_total_time)
#   FUZZ_JOBS=1         targets run at the same time (each one process)
#   FUZZ_TIMEOUT=10     seconds one input may take (-timeout; wall time: raise it on a machine
#                       busy with other work, where a starved process can stall past it)
#   FUZZ_KEEP_CORPUS=0  1: keep the scratch corpus of earlier runs (the seeds are read as well)
#   BUILD=build JOBS=$(nproc)
# Run folder per target: $BUILD/fuzz/run/<target>/ with corpus/ (libFuzzer writes new inputs
# there: never into tests/fuzz/corpus), findings/ (reproducers) and log.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds=${FUZZ_SECONDS:-60}
jobs=${FUZZ_JOBS:-1}
timeout=${FUZZ_TIMEOUT:-10}
build=${BUILD:-build}/fuzz
build_jobs=${JOBS:-$(nproc)}

all_targets=()
for source in tests/fuzz/fuzz_*.cpp; do all_targets+=("$(basename "$source" .cpp)"); done
targets=()
for name in "$@"; do
  name=fuzz_${name#fuzz_}
  [[ -f tests/fuzz/$name.cpp ]] || { echo "fuzz: no target $name (tests/fuzz/$name.cpp)" >&2; exit 2; }
  targets+=("$name")
done
((${#targets[@]})) || targets=("${all_targets[@]}")

# The build: every library instrumented (GLOVEBAKE_FUZZ); Debug keeps the asserts, at -O1.
if ! grep -qs '^GLOVEBAKE_FUZZ:BOOL=ON' "$build/CMakeCache.txt"; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug \
    -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" -DGLOVEBAKE_FUZZ=ON -DGLOVEBAKE_BENCH=OFF >/dev/null
else
  cmake "$build" >/dev/null  # a target added since: naming it alone would not re-run CMake
fi
cmake --build "$build" -j "$build_jobs" --target "${targets[@]}" >"$build/fuzz-build.log" 2>&1 || {
  tail -n 40 "$build/fuzz-build.log"
  echo "fuzz: build failed ($build/fuzz-build.log)" >&2
  exit 1
}

# OpenMesh leaks on its own (tests/lsan.supp); halt_on_error keeps UBSan findings fatal.
export LSAN_OPTIONS="suppressions=$root/tests/lsan.supp:print_suppressions=0"
export ASAN_OPTIONS="${ASAN_OPTIONS:-}${ASAN_OPTIONS:+:}abort_on_error=0:detect_leaks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"

# run_target NAME: fuzzes NAME in its run folder and writes its one-line result to result.
run_target() {
  local name=$1 run="$root/$build/run/$1"
  local seeds="$root/tests/fuzz/corpus/${name#fuzz_}" dict="$root/tests/fuzz/dict/${name#fuzz_}.dict"
  mkdir -p "$run/findings"
  if [[ "${FUZZ_KEEP_CORPUS:-0}" != 1 ]]; then rm -rf "$run/corpus"; fi
  mkdir -p "$run/corpus"
  local args=(-max_total_time="$seconds" -timeout="$timeout" -rss_limit_mb=2048 -print_final_stats=1
              -artifact_prefix="$run/findings/")
  [[ -f "$dict" ]] && args+=(-dict="$dict")
  local dirs=("$run/corpus")
  [[ -d "$seeds" ]] && dirs+=("$seeds")  # read, never written: libFuzzer writes the first
  local status=0 pid
  (cd "$run" && exec "$root/$build/tests/fuzz/$name" "${args[@]}" "${dirs[@]}") >"$run/log" 2>&1 &
  pid=$!
  wait "$pid" || status=$?
  # The target's scratch folder (tests/fuzz/fuzz_support.h), left behind when it died.
  rm -rf "/dev/shm/glovebake-fuzz-${name#fuzz_}-$pid" "${TMPDIR:-/tmp}/glovebake-fuzz-${name#fuzz_}-$pid"
  # Final figures: the last status line (DONE, or the last before a finding) and the stats.
  local execs cov ft line result
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$run/log" | tail -n 1)
  line=$(grep -aE '^#[0-9]+' "$run/log" | grep ' cov: ' | tail -n 1 || true)
  [[ -n "$execs" ]] || execs=$(sed -n 's/^#\([0-9]*\).*/\1/p' <<<"$line")
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$line")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$line")
  local artifact
  artifact=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$run/log" | tail -n 1)
  if ((status == 0)); then
    result=ok
  else
    if grep -aq 'ERROR: libFuzzer: timeout' "$run/log"; then result=timeout
    elif grep -aqE 'ERROR: libFuzzer: (out-of-memory|malloc)' "$run/log"; then result=out-of-memory
    elif grep -aqE 'ERROR: (LeakSanitizer|libFuzzer: detected memory leaks)' "$run/log"; then result=leak
    else result=crash; fi
    result+=" (exit $status): ${artifact:-no reproducer written} (log $run/log)"
  fi
  printf '%-26s execs %10s  cov %6s  ft %7s  %s\n' "$name" "${execs:-?}" "${cov:-?}" "${ft:-?}" \
    "$result" >"$run/result"
  cat "$run/result"
}

echo "fuzz: ${#targets[@]} targets, ${seconds} s each, $jobs at a time (runs in $build/run/)"
running=0
for name in "${targets[@]}"; do
  rm -f "$root/$build/run/$name/result"
  if ((running >= jobs)); then
    wait -n || true
    running=$((running - 1))
  fi
  run_target "$name" &
  running=$((running + 1))
done
wait
failed=0
for name in "${targets[@]}"; do
  result="$root/$build/run/$name/result"
  [[ -f "$result" ]] || echo "$name: no result (the run itself failed)" | tee "$result"
  grep -aq ' ok$' "$result" || failed=$((failed + 1))
done
if ((failed)); then
  echo "fuzz: $failed of ${#targets[@]} targets found a problem (reproducers above)" >&2
  exit 1
fi
echo "fuzz: ok"
