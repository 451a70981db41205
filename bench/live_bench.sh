#!/usr/bin/env bash
# capture --live's latency: bench/live_latency (the sample take as a generic glove's reports at
# 120 Hz for 20 s through capture, the preview and its server to a reading page), 3 runs.
# Rewrites the live-latency block of docs/viewer.md.
#
#   bench/live_bench.sh [--no-doc]
#
# Builds in $GLOVEBAKE_BENCH_BUILD (default build/bench-release, Release; an existing build
# keeps its type).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=bench/doc_block.sh
source "$root/bench/doc_block.sh"
build=${GLOVEBAKE_BENCH_BUILD:-$root/build/bench-release}
write_doc=1
case "${1:-}" in
  "") ;;
  --no-doc) write_doc=0 ;;
  *) echo "usage: bench/live_bench.sh [--no-doc]" >&2; exit 2 ;;
esac

bench_build live_bench "$root" "$build"
cmake -S "$root" -B "$build" -DGLOVEBAKE_BENCH=ON >/dev/null
cmake --build "$build" -j"$(nproc)" --target live_latency >/dev/null

rows=""
for run in 1 2 3; do
  line=$("$build/bench/live_latency" --seconds 20 --rate 120 | tee /dev/stderr | sed -n 's/^arrival -> written, ms: //p')
  read -r _ median _ p90 _ p99 _ max <<<"$line"
  rows+="| $run | $median | $p90 | $p99 | $max |"$'\n'
done
block="<!-- live-latency:begin (bench/live_bench.sh writes this block) -->
$(date -u +%Y-%m-%d), commit $(bench_commit "$root"), $type build, $(bench_cpu), $(nproc) cores;
2400 reports at 120 Hz per run, milliseconds from arrival to written:

| run | median | p90 | p99 | max |
|---|---:|---:|---:|---:|
${rows%$'\n'}
<!-- live-latency:end -->"
echo "$block"
if ((write_doc)); then
  replace_doc_block "$root/docs/viewer.md" live-latency "$block"
  echo "live_bench: wrote docs/viewer.md"
fi
