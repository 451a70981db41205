#!/usr/bin/env bash
# Refactoring guard (issue 13): builds glovebake at a baseline revision and at the working tree,
# runs the same jobs with both on the deterministic sample and compares what they write.
#   bench/compare_baseline.sh [--base REV] [--bound] [--keep] [--programs BASE CURRENT]
# Default: every output byte-identical (a pure refactor), model.json up to its absolute paths.
# --bound: outputs may differ in floating-point rounding, as the issue allows for changes that
# reorder operations (bench/compare_outputs.py): numbers in text outputs (markers, meshes)
# within 1e-6 mm (or a rounding flip of the text), in JSON (the model) within 1e-8
# relative, and in baked files each stored float within 1e-9 (1e-6 mm in metres) or 2 float
# ulps, every other byte identical.
# The baseline is the tag arch-baseline (0043160, the tree before the redesign) unless --base.
# --programs BASE CURRENT: compare two glovebake programs already built (any build type, the
# same for both) instead of building the revisions.
# Exit 0 when everything matches, 1 otherwise, 2 on usage errors.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
base=arch-baseline
base_fallback=0043160
bound=0
keep=0
programs=()
while (($#)); do
  case "$1" in
    --base) base=$2; shift 2 ;;
    --bound) bound=1; shift ;;
    --keep) keep=1; shift ;;
    --programs) programs=("$(realpath "$2")" "$(realpath "$3")"); shift 3 ;;
    *) echo "usage: bench/compare_baseline.sh [--base REV] [--bound] [--keep] [--programs BASE CURRENT]" >&2; exit 2 ;;
  esac
done
cd "$root"
work=$root/build/baseline
mkdir -p "$work"
if ((${#programs[@]})); then
  label="the base program"
  base_program=${programs[0]}
  current_program=${programs[1]}
  echo "compare_baseline: $base_program against $current_program"
else
  if ! rev=$(git rev-parse --verify -q "$base^{commit}"); then
    if [[ "$base" == arch-baseline ]] && rev=$(git rev-parse --verify -q "$base_fallback^{commit}"); then
      echo "compare_baseline: no tag arch-baseline here; using its commit $base_fallback"
    else
      echo "compare_baseline: unknown revision '$base'" >&2
      exit 2
    fi
  fi

  src=$work/src-$rev
  if [[ ! -d "$src" ]]; then
    git worktree add -q --detach "$src" "$rev"
  fi
  # The viewer's build needs its npm packages (scripts/install-deps.sh puts them in the working
  # tree): the same lock file shares them, another one installs its own.
  if [[ -f "$src/viewer/package-lock.json" && ! -e "$src/viewer/node_modules" ]]; then
    if cmp -s "$src/viewer/package-lock.json" "$root/viewer/package-lock.json" &&
      [[ -d "$root/viewer/node_modules" ]]; then
      ln -s "$root/viewer/node_modules" "$src/viewer/node_modules"
    else
      (cd "$src/viewer" && npm ci --no-audit --no-fund >/dev/null)
    fi
  fi
  echo "compare_baseline: baseline ${rev:0:10} in $src"
  build_one() {  # SOURCE BUILD_DIR TARGETS...
    local source=$1 dir=$2
    shift 2
    cmake -S "$source" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DGLOVEBAKE_TESTS=OFF \
      -DGLOVEBAKE_BENCH=OFF >/dev/null
    cmake --build "$dir" -j"$(nproc)" --target "$@" >/dev/null
  }
  build_one "$src" "$work/build-$rev" glovebake
  build_one "$root" "$work/build-current" glovebake
  label=${rev:0:10}
  base_program=$work/build-$rev/cli/glovebake
  current_program=$work/build-current/cli/glovebake
fi

# run SIDE PROGRAM: the same jobs in $work/out/SIDE, paths relative to it.
run() {
  local side=$1 g=$2
  local out=$work/out/$side
  rm -rf "$out" && mkdir -p "$out" && cd "$out"
  "$g" sample -o hand --long-take 60 >/dev/null
  "$g" calibrate hand/hand.json hand/examples.json -o model.json >/dev/null
  "$g" calibrate hand/hand.json hand/examples.json --method linear --reject none -o linear.json >/dev/null
  for take in hand/takes/*.csv; do
    "$g" bake model.json "$take" -o "$(basename "$take" .csv).glb" >/dev/null
  done
  "$g" bake linear.json hand/takes/fist_to_open.csv -o linear.glb >/dev/null
  # Every completion method's path (the vector kernels and the scalar one), clamp included.
  for method in idw1 idw2 markley2 kinematic coupled; do
    "$g" calibrate hand/hand.json hand/examples.json --method $method -o $method.json >/dev/null
    "$g" predict $method.json hand/takes/fist_to_open.csv -o $method.trc >/dev/null
  done
  "$g" calibrate hand/hand.json hand/examples.json --extrapolation clamp -o clamp.json >/dev/null
  "$g" bake clamp.json hand/takes/fist_to_open.csv -o clamp.glb >/dev/null
  "$g" bake model.json hand/takes/*.csv --rig skin --draco -o skin_draco.glb >/dev/null
  "$g" bake model.json hand/takes/*.csv --smooth 4,0.01 --tolerance-mm 0.5 -o reduced.glb >/dev/null
  "$g" bake model.json hand/takes/fist_to_open.csv --trim 0.5:3 --up y -o trim_up.gltf >/dev/null
  "$g" predict model.json hand/takes/fist_to_open.csv -o predict.trc >/dev/null
  "$g" pose model.json --frame hand/takes/fist_to_open.csv:240 -o mid.obj >/dev/null
  "$g" batch model.json hand/takes -o batch -j 2 >/dev/null
  rm -f batch/batch-report.json  # holds times
  cd "$root"
}
run baseline "$base_program"
run current "$current_program"

# model files name their meshes by absolute path: compare them with the side's folder removed.
status=0
compared=0
cd "$work/out"
while IFS= read -r file; do
  rel=${file#baseline/}
  a=baseline/$rel b=current/$rel
  compared=$((compared + 1))
  if [[ ! -f "$b" ]]; then
    echo "  missing in current: $rel"; status=1; continue
  fi
  if [[ "$rel" == *.json ]]; then
    if cmp -s <(sed "s#$work/out/baseline#@#g" "$a") <(sed "s#$work/out/current#@#g" "$b"); then continue; fi
  elif cmp -s "$a" "$b"; then
    continue
  fi
  if [[ $bound == 1 ]]; then
    # A .gltf's buffer is judged with it.
    [[ "$rel" == *.bin && -f "${a%.bin}.gltf" ]] && continue
    python3 "$root/bench/compare_outputs.py" "$a" "$b" "$work/out/baseline" "$work/out/current" && continue
    status=1; continue
  fi
  echo "  differs: $rel"
  status=1
done < <(find baseline -type f ! -path 'baseline/hand/*' | sort)
# The sample itself is written by both programs: it must not change either.
if ! diff -rq baseline/hand current/hand >/dev/null; then
  echo "  differs: the sample data set (diff -r $work/out/baseline/hand $work/out/current/hand)"
  status=1
fi
cd "$root"
if ((status == 0)); then
  echo "compare_baseline: $compared outputs and the sample identical to $label$([[ $bound == 1 ]] && echo " (or within the bounds of --bound)")"
  ((keep)) || rm -rf "$work/out"
else
  echo "compare_baseline: outputs differ from $label; both sides are in $work/out"
fi
exit $status
