# Sourced by the bench scripts (bake_bench.sh, complete_bench.sh): what they share to write their
# generated blocks into docs/performance.md.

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
