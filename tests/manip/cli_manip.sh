#!/usr/bin/env bash
# CLI contract of `mobimo ptrm` and `mobimo manip`: one JSON object on stdout, exit 2 with one
# stderr line on bad input (unknown object, corrupt map file), a grasp that succeeds.
set -u
mobimo="$1"
repo="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$repo" || fail "no repository"

"$mobimo" ptrm build --orientation upright --nodes 1500 --radius 0.12 --out "$tmp/upright.h5" \
  --svg "$tmp/map.svg" --json >"$tmp/build.json" 2>"$tmp/build.err" || fail "ptrm build: $(cat "$tmp/build.err")"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['nodes']==1500 and j['edges']>0 and j['build_s']>0, j" \
  "$tmp/build.json" || fail "ptrm build JSON"
grep -q "<svg" "$tmp/map.svg" || fail "no SVG"

# bad input: exit 2, exactly one stderr line naming the cause
expect_bad() {
  local what="$1"
  shift
  "$@" >"$tmp/out" 2>"$tmp/err"
  local code=$?
  [ "$code" -eq 2 ] || fail "$what: exit $code, expected 2"
  [ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "$what: stderr is not one line: $(cat "$tmp/err")"
  [ ! -s "$tmp/out" ] || fail "$what: stdout not empty"
}
expect_bad "unknown object" "$mobimo" manip run --world worlds/apartment.yaml \
  --action "grasp omnirob no-such-cup couch-table" --maps "$tmp" --json
grep -q "no-such-cup" "$tmp/err" || fail "the message does not name the object"
head -c 2000 "$tmp/upright.h5" >"$tmp/corrupt.h5"
expect_bad "corrupt map" "$mobimo" ptrm bench "$tmp/corrupt.h5" --world worlds/lab.yaml --json
grep -q "corrupt.h5" "$tmp/err" || fail "the message does not name the file"
expect_bad "unknown action" "$mobimo" manip run --world worlds/apartment.yaml \
  --action "fly omnirob g4 couch-table" --maps "$tmp" --json

# a grasp in the apartment: one JSON object, the glass in the gripper
"$mobimo" manip run --world worlds/apartment.yaml --action "grasp omnirob g4 couch-table" \
  --maps "$tmp" --svg "$tmp/path.svg" --json >"$tmp/run.json" 2>"$tmp/run.err" || fail "manip run: $(cat "$tmp/run.json" "$tmp/run.err")"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['status']=='succeeded' and j['attached']=='g4' and j['changes']['g4.on']=='omnirob', j" \
  "$tmp/run.json" || fail "manip run JSON"
grep -q "polyline" "$tmp/path.svg" || fail "no path in the SVG"
echo "cli_manip: ok"
