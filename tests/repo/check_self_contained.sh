#!/usr/bin/env bash
# A clone must explain itself: no tracked file may point at the design notes outside the
# repository or at an absolute path of one machine (home, work or root folders).
# Usage: check_self_contained.sh REPOSITORY_ROOT
set -euo pipefail
root="${1:?usage: check_self_contained.sh REPOSITORY_ROOT}"
cd "$root"
# The patterns are assembled from pieces so that this file does not match itself.
design='\.\./shared/''design'
machine='(^|[[:space:]("`'"'"'=:])/(w''ork|h''ome|r''oot)/'
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  files=$(git ls-files)
else
  files=$(find . -path ./build -prune -o -path './build-*' -prune -o -path ./node_modules -prune \
    -o -type f -print | sed 's#^\./##')
fi
status=0
while IFS= read -r file; do
  [ -f "$file" ] || continue
  case "$file" in *.png|*.jpg|*.h5|*.bin|*.stl|*.dae|*.pgm|*.bt|*.gz) continue ;; esac
  if hits=$(grep -n -E -e "$design" -e "$machine" -- "$file" 2>/dev/null); then
    while IFS= read -r hit; do
      echo "$file:$hit: points outside the repository (write it into docs/ instead)" >&2
    done <<<"$hits"
    status=1
  fi
done <<<"$files"
[ "$status" -eq 0 ] && echo "self-contained: no tracked file points at the design notes or a machine path"
exit "$status"
