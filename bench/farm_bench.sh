#!/usr/bin/env bash
# Throughput of batch through Slurm against a local batch on this machine (docs/farm.md): the
# same tasks, tasks per minute from the command's start to its report.
#   bakes:   TAKES copies of the sample's take (seed 1, 480 frames at 120 Hz), --tolerance-mm 0.5;
#   renders: 4 of those takes, frames 0:210:30 (8 a take), 16 spp, 2 frames per farm task.
# Local: `batch -j CORES`. Slurm: a single-node cluster of CORES CPUs started for the bench
# (scripts/slurm-single-node.sh, as root), `batch --farm slurm --wait` with --mem-mib and
# --time given (so no measuring run comes first), one CPU per task. Median of --runs runs.
# Rewrites the farm-scaling block of docs/farm.md.
#
#   bench/farm_bench.sh [--takes N] [--runs N] [--no-doc]
#
# Builds glovebake in $GLOVEBAKE_BENCH_BUILD (default build/bench-release, Release; an existing
# build keeps its type). Needs slurm-wlm and munge (scripts/install-deps.sh --test) and root.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=bench/doc_block.sh
source "$root/bench/doc_block.sh"
build=${GLOVEBAKE_BENCH_BUILD:-$root/build/bench-release}
takes=24
runs=3
write_doc=1
while (($#)); do
  case "$1" in
    --takes) takes=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --no-doc) write_doc=0; shift ;;
    *) echo "usage: bench/farm_bench.sh [--takes N] [--runs N] [--no-doc]" >&2; exit 2 ;;
  esac
done

bench_build farm_bench "$root" "$build"
cores=$(nproc)

work=$(mktemp -d "${TMPDIR:-/tmp}/glovebake-farm-bench-XXXXXX")
cluster=$work/slurm
trap '"$root/scripts/slurm-single-node.sh" stop "$cluster"; rm -rf "$work"' EXIT
if ! why=$("$root/scripts/slurm-single-node.sh" start "$cluster" "$cores"); then
  echo "farm_bench: no single-node Slurm here: $why" >&2
  exit 1
fi
export SLURM_CONF=$cluster/slurm.conf

"$glovebake" sample -o "$work/s" --seed 1 >/dev/null
"$glovebake" calibrate "$work/s/hand.json" "$work/s/examples.json" -o "$work/model.json" >/dev/null
mkdir -p "$work/takes" "$work/render_takes"
for i in $(seq -w 1 "$takes"); do cp "$work/s/takes/fist_to_open.csv" "$work/takes/t$i.csv"; done
for i in 1 2 3 4; do cp "$work/s/takes/fist_to_open.csv" "$work/render_takes/r$i.csv"; done
render_options=(--render --camera "$work/s/camera.json" --frames 0:210:30 --spp 16)
render_tasks=16

# Seconds of one command (a fresh output folder each time).
seconds() {
  rm -rf "$work/out"
  local start end
  start=$(date +%s.%N)
  "$@" >"$work/last.log" 2>&1 || { cat "$work/last.log" >&2; exit 1; }
  end=$(date +%s.%N)
  echo "$end - $start" | bc -l
}
median() { printf '%s\n' "$@" | sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }
measure() {
  local values=()
  for _ in $(seq "$runs"); do values+=("$(seconds "$@")"); done
  median "${values[@]}"
}
farm=(--farm slurm --wait --mem-mib 512 --time 10)
bake_local=$(measure "$glovebake" batch "$work/model.json" "$work/takes" -o "$work/out" -j "$cores" --tolerance-mm 0.5)
bake_slurm=$(measure "$glovebake" batch "$work/model.json" "$work/takes" -o "$work/out" --tolerance-mm 0.5 "${farm[@]}")
render_local=$(measure "$glovebake" batch "$work/model.json" "$work/render_takes" -o "$work/out" -j "$cores" "${render_options[@]}")
render_slurm=$(measure "$glovebake" batch "$work/model.json" "$work/render_takes" -o "$work/out" "${render_options[@]}" --frames-per-task 2 "${farm[@]}")

row() {  # name, tasks, local s, slurm s
  awk -v n="$1" -v t="$2" -v l="$3" -v s="$4" 'BEGIN {
    printf "| %s | %d | %.1f s | %.0f | %.1f s | %.0f | %.2f |\n", n, t, l, 60 * t / l, s, 60 * t / s, l / s }'
}
block="<!-- farm-scaling:begin (bench/farm_bench.sh; $type build, commit $(bench_commit "$root")) -->
The same tasks as a local \`batch -j $cores\` and through a single-node Slurm of $cores CPUs (one CPU
per task, \`--wait\`, resources given so no measuring run comes first), from the command's start
to its report; median of $runs runs, $(bench_cpu):

| work | tasks | local | tasks/min | Slurm | tasks/min | Slurm / local |
|---|---|---|---|---|---|---|
$(row "bakes (480 frames each)" "$takes" "$bake_local" "$bake_slurm")
$(row "renders (2 frames of 1920 × 1080, 16 spp, each)" "$render_tasks" "$render_local" "$render_slurm")
<!-- farm-scaling:end -->"
echo "$block"
if ((write_doc)); then
  replace_doc_block "$root/docs/farm.md" farm-scaling "$block"
  echo "farm_bench: wrote docs/farm.md"
fi
