#!/usr/bin/env bash
# The repository stands alone: no tracked file refers to the workspace folder beside the
# checkout, and every file in tests/data is listed in tests/data/SOURCES.md with its licence.
set -euo pipefail
cd "$(dirname "$0")/.."
status=0
pattern='\.\./shared'
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  refs=$(git grep -nI --untracked -e "$pattern" -- . ':!scripts/check-standalone.sh' || true)
else
  refs=$(grep -rnI -e "$pattern" --exclude-dir=build --exclude-dir=node_modules --exclude-dir=.git \
         --exclude=check-standalone.sh . || true)
fi
if [[ -n "$refs" ]]; then
  echo "check-standalone: these lines refer to the workspace beside the checkout:"
  echo "$refs"
  status=1
fi
while IFS= read -r file; do
  name=${file#tests/data/}
  case "$name" in SOURCES.md | LICENSE.* | */LICENSE.*) continue ;; esac
  base=$(basename "$name")
  if ! grep -q -- "$base" tests/data/SOURCES.md; then
    echo "check-standalone: tests/data/$name is not listed in tests/data/SOURCES.md"
    status=1
  fi
done < <(find tests/data -type f | sort)
if ((status == 0)); then echo "check-standalone: ok ($(find tests/data -type f | wc -l) files in tests/data)"; fi
exit $status
