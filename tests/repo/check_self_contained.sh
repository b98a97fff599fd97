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
binary_globs=(':!*.png' ':!*.jpg' ':!*.h5' ':!*.bin' ':!*.stl' ':!*.dae' ':!*.pgm' ':!*.bt' ':!*.gz')
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  hits=$(git grep -n -I -E -e "$design" -e "$machine" -- . "${binary_globs[@]}" || true)
else
  hits=$(grep -rnI -E -e "$design" -e "$machine" --exclude-dir=build --exclude-dir='build-*' \
    --exclude-dir=node_modules --exclude-dir=.git . || true)
fi
if [ -n "$hits" ]; then
  while IFS= read -r hit; do
    echo "$hit: points outside the repository (write it into docs/ instead)" >&2
  done <<<"$hits"
  exit 1
fi
echo "self-contained: no tracked file points at the design notes or a machine path"
