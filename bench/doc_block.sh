# Sourced by the bench scripts (bake_bench.sh, complete_bench.sh, render_bench.sh,
# farm_bench.sh): what they share to build glovebake and to write their generated blocks into the
# docs.

# The CPU's model name and the checked-out commit, for a block's heading.
bench_cpu() { awk -F': ' '/model name/ {print $2; exit}' /proc/cpuinfo; }
bench_commit() { git -C "$1" rev-parse --short HEAD 2>/dev/null || echo unknown; }

# replace_doc_block DOC NAME BLOCK: BLOCK (from "<!-- NAME:begin" to "<!-- NAME:end -->") in
# place of DOC's block of that name, or appended to DOC when it has none.
replace_doc_block() {
  local doc=$1 name=$2 block=$3
  if [[ -f "$doc" ]] && grep -q "<!-- $name:begin" "$doc"; then
    BLOCK=$block NAME=$name perl -0pi -e 's/<!-- \Q$ENV{NAME}\E:begin.*?<!-- \Q$ENV{NAME}\E:end -->/$ENV{BLOCK}/s' "$doc"
  else
    printf '\n%s\n' "$block" >>"$doc"
  fi
}

# bench_build NAME ROOT BUILD: glovebake built in BUILD (configured as Release without tests
# when it has no cache yet; an existing build keeps its type); sets `type` (the build type) and
# `glovebake` (the program).
bench_build() {
  local name=$1 root=$2 build=$3
  if [[ ! -f "$build/CMakeCache.txt" ]]; then
    cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DGLOVEBAKE_TESTS=OFF >/dev/null
  fi
  type=$(sed -n 's/^CMAKE_BUILD_TYPE:STRING=//p' "$build/CMakeCache.txt")
  echo "$name: $type build in $build"
  cmake --build "$build" -j"$(nproc)" --target glovebake >/dev/null
  glovebake=$build/cli/glovebake
}
