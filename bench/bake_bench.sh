#!/usr/bin/env bash
# The bake benchmark (docs/performance.md). With a Release build of glovebake, on the sample
# hand's long takes (fixed seed, so the inputs are the same every run):
#   A. a long take (default 1 hour at 120 Hz = 432 000 frames): wall time, peak RSS and size of
#      the plain, Draco and keyframe-reduced bakes (the raw take, and smoothed first: smooth
#      real-looking motion), with the reduced files' max error against the plain bake of the same
#      take (every frame, every mesh vertex); the share of each stage; throughput in frames/s on
#      one core (taskset) and on all cores (batch of one copy of the take per core);
#   B. a 10-minute take: size and max error (every frame, every mesh vertex) of the keyframe-
#      reduced file and of what a user would otherwise run on the plain file (gltfpack with its
#      defaults; gltf-transform resample + draco).
# Updates the generated block of docs/performance.md (between the bench:begin/end markers).
#
#   bench/bake_bench.sh [--seconds N] [--compare-seconds N] [--runs N] [--no-doc]
#
# Needs: scripts/install-deps.sh --bench (GNU time; gltfpack and gltf-transform via npm ci in
# bench/). Times are medians of --runs runs (default 3). Run it on an otherwise idle machine:
# it measures wall time.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=bench/doc_block.sh
source "$root/bench/doc_block.sh"
build=${GLOVEBAKE_BENCH_BUILD:-$root/build/bench-release}
seconds=3600
compare_seconds=600
runs=3
write_doc=1
while (($#)); do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --compare-seconds) compare_seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --no-doc) write_doc=0; shift ;;
    *) echo "usage: bench/bake_bench.sh [--seconds N] [--compare-seconds N] [--runs N] [--no-doc]" >&2; exit 2 ;;
  esac
done
if [[ ! -x /usr/bin/time ]]; then
  echo "bake_bench: GNU time is missing: scripts/install-deps.sh --bench" >&2
  exit 1
fi

echo "bake_bench: Release build in $build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DGLOVEBAKE_TESTS=OFF -DGLOVEBAKE_BENCH=ON >/dev/null
cmake --build "$build" -j"$(nproc)" --target glovebake gltf_motion_error >/dev/null
glovebake=$build/cli/glovebake
motion_error=$build/bench/gltf_motion_error

work=$(mktemp -d "${TMPDIR:-/tmp}/glovebake-bench-XXXXXX")
trap 'rm -rf "$work"' EXIT

echo "bake_bench: samples with a ${seconds} s and a ${compare_seconds} s take"
"$glovebake" sample -o "$work/s" --long-take "$seconds" >/dev/null
"$glovebake" sample -o "$work/c" --long-take "$compare_seconds" >/dev/null
"$glovebake" calibrate "$work/s/hand.json" "$work/s/examples.json" -o "$work/model.json" >/dev/null
take=$(ls "$work"/s/takes/long_*.csv)
short=$(ls "$work"/c/takes/long_*.csv)
frames=$(($(grep -vc '^#' "$take") - 1))
short_frames=$(($(grep -vc '^#' "$short") - 1))
cores=$(nproc)

# measure NAME OUTPUT COMMAND...: runs COMMAND $runs times; sets WALL (median s), RSS (largest
# peak, MiB) and BYTES (of OUTPUT); the last run's stdout is in $work/last.stdout.
measure() {
  local name=$1 output=$2
  shift 2
  local walls=() rss=0 kb
  for ((r = 0; r < runs; r++)); do
    rm -rf "$output"
    /usr/bin/time -v -o "$work/last.time" "$@" >"$work/last.stdout" 2>"$work/last.stderr" || {
      echo "bake_bench: $name failed:" >&2
      cat "$work/last.stdout" "$work/last.stderr" >&2
      exit 1
    }
    cp "$work/last.stdout" "$work/run$r.stdout"
    walls+=("$(awk -F': ' '/Elapsed \(wall clock\)/ {
        n = split($2, p, ":"); s = 0; for (i = 1; i <= n; i++) s = s * 60 + p[i]; print s }' "$work/last.time")")
    kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$work/last.time")
    ((kb > rss)) && rss=$kb
  done
  WALL=$(printf '%s\n' "${walls[@]}" | sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}')
  RSS=$((rss / 1024))
  BYTES=$(du -cb "$output" | tail -1 | cut -f1)
  printf 'bake_bench: %-48s %7.2f s %6d MiB peak %11d bytes\n' "$name" "$WALL" "$RSS" "$BYTES"
}
mib() { awk -v b="$1" 'BEGIN {printf "%.1f", b / 1048576}'; }
# stage_median STAGE: the median over the last measure's runs of a --timings stage, in s.
stage_median() {
  for ((r = 0; r < runs; r++)); do
    grep '^timings:' "$work/run$r.stdout" | tr ',' '\n' | sed -n "s/^ *\(timings: \)\?$1 \([0-9.e+-]*\) s$/\2/p"
  done | sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'
}
max_error() { "$motion_error" "$1" "$2" "$3" | awk '{print $2}'; }

echo "bake_bench: A. $frames frames"
rows_a=()
measure "glovebake bake (plain .glb)" "$work/plain.glb" "$glovebake" bake "$work/model.json" "$take" -o "$work/plain.glb" --timings
stages=$(grep '^timings:' "$work/last.stdout" | sed 's/^timings: //')
rows_a+=("| \`bake\` plain .glb | $WALL | $(awk -v f="$frames" -v w="$WALL" 'BEGIN {printf "%.0f", f / w}') | $RSS | $(mib "$BYTES") | 0 (reference) |")
measure "glovebake bake --no-frame-tables" "$work/bare.glb" "$glovebake" bake "$work/model.json" "$take" -o "$work/bare.glb" --no-frame-tables
rows_a+=("| \`bake --no-frame-tables\` (as before the tables) | $WALL | $(awk -v f="$frames" -v w="$WALL" 'BEGIN {printf "%.0f", f / w}') | $RSS | $(mib "$BYTES") | $(max_error "$work/plain.glb" "$work/bare.glb" 120) |")
rm -f "$work/bare.glb"
measure "glovebake bake --draco" "$work/draco.glb" "$glovebake" bake "$work/model.json" "$take" -o "$work/draco.glb" --draco
rows_a+=("| \`bake --draco\` | $WALL | $(awk -v f="$frames" -v w="$WALL" 'BEGIN {printf "%.0f", f / w}') | $RSS | $(mib "$BYTES") | |")
measure "glovebake bake --tolerance-mm 0.5" "$work/reduced.glb" "$glovebake" bake "$work/model.json" "$take" -o "$work/reduced.glb" --tolerance-mm 0.5 --timings
reduced_stages=$(grep '^timings:' "$work/last.stdout" | sed 's/^timings: //')
reduce_median=$(stage_median "pose + reduce")
rows_a+=("| \`bake --tolerance-mm 0.5\` | $WALL | $(awk -v f="$frames" -v w="$WALL" 'BEGIN {printf "%.0f", f / w}') | $RSS | $(mib "$BYTES") | $(max_error "$work/plain.glb" "$work/reduced.glb" 120) |")
"$glovebake" bake "$work/model.json" "$take" -o "$work/smooth.glb" --smooth 4,0.01 >/dev/null
measure "glovebake bake --smooth 4,0.01 --tolerance-mm 0.5" "$work/smooth_reduced.glb" "$glovebake" bake "$work/model.json" "$take" -o "$work/smooth_reduced.glb" --smooth 4,0.01 --tolerance-mm 0.5 --timings
smooth_stages=$(grep '^timings:' "$work/last.stdout" | sed 's/^timings: //')
smooth_reduce_median=$(stage_median "pose + reduce")
rows_a+=("| \`bake --smooth 4,0.01 --tolerance-mm 0.5\` (error vs the smoothed plain bake) | $WALL | $(awk -v f="$frames" -v w="$WALL" 'BEGIN {printf "%.0f", f / w}') | $RSS | $(mib "$BYTES") | $(max_error "$work/smooth.glb" "$work/smooth_reduced.glb" 120) |")
measure "glovebake bake --smooth 4,0.01 --tolerance-mm 0.5 --no-frame-tables" "$work/smooth_bare.glb" "$glovebake" bake "$work/model.json" "$take" -o "$work/smooth_bare.glb" --smooth 4,0.01 --tolerance-mm 0.5 --no-frame-tables
rows_a+=("| \`bake --smooth 4,0.01 --tolerance-mm 0.5 --no-frame-tables\` (vs the smoothed plain bake) | $WALL | $(awk -v f="$frames" -v w="$WALL" 'BEGIN {printf "%.0f", f / w}') | $RSS | $(mib "$BYTES") | $(max_error "$work/smooth.glb" "$work/smooth_bare.glb" 120) |")
rm -f "$work/smooth.glb" "$work/smooth_reduced.glb" "$work/smooth_bare.glb"
measure "one core: taskset -c 0 bake (plain)" "$work/one.glb" taskset -c 0 "$glovebake" bake "$work/model.json" "$take" -o "$work/one.glb"
one_core=$(awk -v f="$frames" -v w="$WALL" 'BEGIN {printf "%.0f", f / w}')
mkdir -p "$work/copies"
for ((i = 0; i < cores; i++)); do ln -sf "$take" "$work/copies/copy$i.csv"; done
measure "all $cores cores: batch -j $cores (plain, $cores copies)" "$work/batch" "$glovebake" batch "$work/model.json" "$work/copies" -o "$work/batch" -j "$cores"
all_cores=$(awk -v f="$frames" -v n="$cores" -v w="$WALL" 'BEGIN {printf "%.0f", n * f / w}')

echo "bake_bench: B. $short_frames frames"
rows_b=()
measure "10 min: bake (plain)" "$work/c_plain.glb" "$glovebake" bake "$work/model.json" "$short" -o "$work/c_plain.glb"
rows_b+=("| \`bake\` plain | $WALL | $(mib "$BYTES") | 0 (reference) |")
measure "10 min: bake --tolerance-mm 0.5" "$work/c_reduced.glb" "$glovebake" bake "$work/model.json" "$short" -o "$work/c_reduced.glb" --tolerance-mm 0.5
rows_b+=("| \`bake --tolerance-mm 0.5\` | $WALL | $(mib "$BYTES") | $(max_error "$work/c_plain.glb" "$work/c_reduced.glb" 120) |")
"$glovebake" bake "$work/model.json" "$short" -o "$work/c_smooth.glb" --smooth 4,0.01 >/dev/null
measure "10 min: bake --smooth 4,0.01 --tolerance-mm 0.5" "$work/c_smooth_reduced.glb" "$glovebake" bake "$work/model.json" "$short" -o "$work/c_smooth_reduced.glb" --smooth 4,0.01 --tolerance-mm 0.5
rows_b+=("| \`bake --smooth 4,0.01 --tolerance-mm 0.5\` (vs the smoothed plain bake) | $WALL | $(mib "$BYTES") | $(max_error "$work/c_smooth.glb" "$work/c_smooth_reduced.glb" 120) |")
measure "10 min: ... --no-frame-tables" "$work/c_smooth_bare.glb" "$glovebake" bake "$work/model.json" "$short" -o "$work/c_smooth_bare.glb" --smooth 4,0.01 --tolerance-mm 0.5 --no-frame-tables
rows_b+=("| \`bake --smooth 4,0.01 --tolerance-mm 0.5 --no-frame-tables\` (vs the smoothed plain bake) | $WALL | $(mib "$BYTES") | $(max_error "$work/c_smooth.glb" "$work/c_smooth_bare.glb" 120) |")

tools=""
if command -v node >/dev/null && [[ -x "$root/bench/node_modules/.bin/gltf-transform" && -x "$root/bench/node_modules/.bin/gltfpack" ]]; then
  gt=$root/bench/node_modules/.bin/gltf-transform
  gp=$root/bench/node_modules/.bin/gltfpack
  export NODE_OPTIONS=--max-old-space-size=8000
  measure "10 min: gltfpack (defaults, on the plain bake)" "$work/c_packed.glb" "$gp" -i "$work/c_plain.glb" -o "$work/c_packed.glb"
  rows_b+=("| \`gltfpack\` (defaults) on the plain bake | $WALL | $(mib "$BYTES") | $(max_error "$work/c_plain.glb" "$work/c_packed.glb" 120) |")
  measure "10 min: gltfpack (defaults, on the smoothed bake)" "$work/c_smooth_packed.glb" "$gp" -i "$work/c_smooth.glb" -o "$work/c_smooth_packed.glb"
  rows_b+=("| \`gltfpack\` (defaults) on the smoothed bake (vs it) | $WALL | $(mib "$BYTES") | $(max_error "$work/c_smooth.glb" "$work/c_smooth_packed.glb" 120) |")
  measure "10 min: gltf-transform resample (on the plain bake)" "$work/c_resampled.glb" "$gt" resample "$work/c_plain.glb" "$work/c_resampled.glb"
  resample_wall=$WALL
  resample_error=$(max_error "$work/c_plain.glb" "$work/c_resampled.glb" 120)
  measure "10 min: gltf-transform draco (on the resampled)" "$work/c_resampled_draco.glb" "$gt" draco "$work/c_resampled.glb" "$work/c_resampled_draco.glb"
  rows_b+=("| \`gltf-transform resample\` + \`draco\` on the plain bake | $(awk -v a="$resample_wall" -v b="$WALL" 'BEGIN {print a + b}') | $(mib "$BYTES") | $resample_error |")
  tools="@gltf-transform/cli $(node -p "require('$root/bench/node_modules/@gltf-transform/cli/package.json').version"), gltfpack $(node -p "require('$root/bench/node_modules/gltfpack/package.json').version") (npm, bench/package-lock.json), node $(node --version)"
else
  echo "bake_bench: skipping gltfpack / gltf-transform (scripts/install-deps.sh --bench)" >&2
fi

cpu=$(bench_cpu)
commit=$(bench_commit "$root")
block=$(
  echo "<!-- bench:begin (generated by bench/bake_bench.sh; edits here are overwritten) -->"
  echo
  echo "$(date -u +%Y-%m-%d), commit $commit, $cores cores ($cpu), Release build; times are the"
  echo "median of $runs runs, peak RSS the largest."
  echo
  echo "**A. Bake of the sample's \`--long-take $seconds\` take: $frames frames at 120 Hz, 18 segments.**"
  echo
  echo "| command | wall (s) | frames/s | peak RSS (MiB) | output (MiB) | max error (mm) |"
  echo "|---|---:|---:|---:|---:|---:|"
  printf '%s\n' "${rows_a[@]}"
  echo
  echo "Throughput of the plain bake: $one_core frames/s on one core (\`taskset -c 0\`), $all_cores frames/s"
  echo "on all $cores cores (\`batch -j $cores\` over $cores copies of the take)."
  echo
  echo "Stages (\`--timings\`, last run), plain: $stages."
  echo "With \`--tolerance-mm 0.5\`: $reduced_stages; smoothed first: $smooth_stages."
  echo "Median over the $runs runs of the pose + reduce stage: $reduce_median s (raw), $smooth_reduce_median s (smoothed)."
  echo
  echo "**B. Size and accuracy on the \`--long-take $compare_seconds\` take ($short_frames frames).** Max error: the"
  echo "largest distance of any mesh vertex at any of the $short_frames frames from where the reference"
  echo "bake puts it (\`bench/gltf_motion_error\`)."
  echo
  echo "| file | wall (s) | size (MiB) | max error (mm) |"
  echo "|---|---:|---:|---:|"
  printf '%s\n' "${rows_b[@]}"
  if [[ -n "$tools" ]]; then
    echo
    echo "Tools: $tools."
  fi
  echo
  echo "<!-- bench:end -->"
)
echo
echo "$block"
if ((write_doc)); then
  doc=$root/docs/performance.md
  replace_doc_block "$doc" bench "$block"
  echo "bake_bench: updated $doc"
fi
