#!/usr/bin/env bash
# glovebake render's speed: the sample's take (seed 1) through its studio camera moved to 230 mm
# from the hand, 1920 × 1080, 16 samples per pixel, 20 frames (every 24th), on every core and
# pinned to one (taskset), EXR writing included; the hand's share of the frame measured from the
# frames' alpha (oiiotool).
# Median of 3 runs. Rewrites the render-speed block of docs/performance.md.
#
#   bench/render_bench.sh [--no-doc]
#
# Builds glovebake in $GLOVEBAKE_BENCH_BUILD (default build/bench-release, Release; an existing
# build keeps its type).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=bench/doc_block.sh
source "$root/bench/doc_block.sh"
build=${GLOVEBAKE_BENCH_BUILD:-$root/build/bench-release}
write_doc=1
case "${1:-}" in
  "") ;;
  --no-doc) write_doc=0 ;;
  *) echo "usage: bench/render_bench.sh [--no-doc]" >&2; exit 2 ;;
esac
for tool in taskset oiiotool; do
  command -v "$tool" >/dev/null || { echo "render_bench: $tool is missing" >&2; exit 1; }
done

bench_build render_bench "$root" "$build"

work=$(mktemp -d "${TMPDIR:-/tmp}/glovebake-render-bench-XXXXXX")
trap 'rm -rf "$work"' EXIT
"$glovebake" sample -o "$work/s" --seed 1 >/dev/null
"$glovebake" calibrate "$work/s/hand.json" "$work/s/examples.json" -o "$work/model.json" >/dev/null
# The sample's camera moved closer (230 mm instead of 380), so that the hand covers about a
# third of the frame, as in a typical plate.
sed 's/^\( *\)380\.0$/\1230.0/' "$work/s/camera.json" >"$work/camera.json"
grep -q '^ *230\.0$' "$work/camera.json" || { echo "render_bench: camera.json changed form" >&2; exit 1; }
frames=0:479:24
count=20

# Seconds per frame of one run (the command's own figure: posing, tracing and writing).
run() {
  rm -rf "$work/frames"
  "$@" "$glovebake" render "$work/model.json" "$work/s/takes/fist_to_open.csv" \
    --camera "$work/camera.json" -o "$work/frames" --frames "$frames" --spp 16 |
    sed -n 's/.*(\([0-9.]*\) s per frame).*/\1/p'
}
median3() { printf '%s\n' "$@" | sort -g | sed -n 2p; }
all=$(median3 "$(run)" "$(run)" "$(run)")
mb=$(du -sm "$work/frames" | cut -f1)
coverage=$(for f in "$work"/frames/*.exr; do
  oiiotool "$f" --ch A --printstats 2>/dev/null | sed -n 's/.*Stats Avg: \([0-9.]*\).*/\1/p'
done | awk '{s += $1} END {printf "%.1f", 100 * s / NR}')
one=$(median3 "$(run taskset -c 0)" "$(run taskset -c 0)" "$(run taskset -c 0)")

block="<!-- render-speed:begin (bench/render_bench.sh; $type build, commit $(bench_commit "$root")) -->
\`glovebake render\` of the sample's take (seed 1) through its camera moved to 230 mm, 1920 × 1080, 16
samples per pixel, $count frames, EXR (24 channels, ZIP) written; the hand covers $coverage % of the frame (mean
alpha). Median of 3 runs, $(bench_cpu), $(nproc) cores:

| cores | s per frame | frames written |
|---|---|---|
| $(nproc) | $all | $count ($mb MB) |
| 1 (taskset) | $one | $count |
<!-- render-speed:end -->"
echo "$block"
if ((write_doc)); then
  replace_doc_block "$root/docs/performance.md" render-speed "$block"
  echo "render_bench: wrote docs/performance.md"
fi
