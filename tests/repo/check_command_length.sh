#!/usr/bin/env bash
# The CLI stays thin (issue 20): no apps/mobimo/*_command.cpp may exceed MAX lines; the work
# belongs in the library (a function with a typed result that the command calls and prints).
# Files still being thinned on other branches are allowed for now: ALLOWED below. Empty the
# list as those branches merge (a listed file that is already short enough is noted).
# Usage: check_command_length.sh REPOSITORY_ROOT [MAX]
#        check_command_length.sh --self-test   (plants a long file and checks that it fails)
set -euo pipefail
ALLOWED=()
if [ "${1:-}" = "--self-test" ]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  mkdir -p "$tmp/apps/mobimo"
  seq 1 250 >"$tmp/apps/mobimo/short_command.cpp"
  if [ "${#ALLOWED[@]}" -gt 0 ]; then seq 1 300 >"$tmp/apps/mobimo/${ALLOWED[0]}"; fi  # allowed
  "$0" "$tmp" >/dev/null 2>&1 || { echo "self-test: a clean tree failed" >&2; exit 1; }
  seq 1 251 >"$tmp/apps/mobimo/long_command.cpp"
  if "$0" "$tmp" >/dev/null 2>"$tmp/err"; then
    echo "self-test: a 251-line command file passed" >&2
    exit 1
  fi
  grep -q "long_command.cpp: 251 lines" "$tmp/err" || { echo "self-test: offender not named" >&2; exit 1; }
  echo "self-test: the check fails on a long command file and names it"
  exit 0
fi
root="${1:?usage: check_command_length.sh REPOSITORY_ROOT [MAX]}"
max="${2:-250}"
cd "$root/apps/mobimo"
status=0
checked=0
for file in *_command.cpp; do
  [ -f "$file" ] || continue
  checked=$((checked + 1))
  lines=$(wc -l <"$file")
  allowed=0
  for name in "${ALLOWED[@]}"; do [ "$name" = "$file" ] && allowed=1; done
  if [ "$lines" -gt "$max" ]; then
    if [ "$allowed" = 1 ]; then
      echo "allowed for now: apps/mobimo/$file has $lines lines (> $max)"
    else
      echo "apps/mobimo/$file: $lines lines, more than $max: move the work into the library" >&2
      status=1
    fi
  elif [ "$allowed" = 1 ]; then
    echo "note: apps/mobimo/$file has $lines lines, within $max: remove it from ALLOWED"
  fi
done
[ "$checked" -gt 0 ] || { echo "no apps/mobimo/*_command.cpp found" >&2; exit 1; }
[ "$status" = 0 ] && echo "thin CLI: $checked command files, none over $max lines outside the allow-list"
exit "$status"
