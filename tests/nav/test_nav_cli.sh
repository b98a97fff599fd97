#!/usr/bin/env bash
# The CLI contract of `world map|info` and `nav plan|run|bench`: one JSON object with the issue's
# fields, bad input (pose outside the map, corrupt map, unknown key, unknown object) exits 2 with
# one line naming the file (and line).
set -uo pipefail
mobimo="$1"; root="$2"
cd "$root"
pass=0; fail=0
check() {  # check NAME CONDITION-COMMAND...
  local name="$1"; shift
  if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $name"; fi
}
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT

"$mobimo" world map worlds/apartment.yaml --resolution 0.05 --out "$tmp/map.yaml" --json >"$tmp/map.json"; rc=$?
check "world map exit 0" test "$rc" -eq 0
check "world map writes the pair" test -s "$tmp/map.yaml" -a -s "$tmp/map.pgm"
check "world map JSON" python3 -c '
import json,sys; d=json.load(open(sys.argv[1])); assert d["width"]==400 and d["height"]==400 and d["occupied_cells"]>0' "$tmp/map.json"
"$mobimo" world info worlds/lab.yaml --json >"$tmp/info.json"; rc=$?
check "world info JSON" python3 -c '
import json,sys; d=json.load(open(sys.argv[1])); assert sum(f["type"]=="shelf" for f in d["furniture"])==2' "$tmp/info.json"

"$mobimo" nav run --map "$tmp/map.yaml" --world worlds/apartment.yaml --from 5.5,12.6,0 --to 12,6,1.57 --json --svg "$tmp/run.svg" >"$tmp/run.json"; rc=$?
check "nav run exit 0" test "$rc" -eq 0
check "nav run fields" python3 -c '
import json,sys; d=json.load(open(sys.argv[1]))
for k in ["solved","plan_ms","path_length_m","duration_s","final_error_m","final_error_rad","max_tracking_error_m"]: assert k in d, k
assert d["solved"] and d["final_error_m"] < 0.02 and d["final_error_rad"] < 0.02 and d["trajectory_valid"]' "$tmp/run.json"
check "nav run svg has both trees and the trajectory" python3 -c '
import sys; s=open(sys.argv[1]).read(); assert s.startswith("<svg") and "#3060d0" in s and "#d03030" in s and "#ff8c00" in s' "$tmp/run.svg"
"$mobimo" nav bench --map "$tmp/map.yaml" --pairs 5 --seed 3 --json >"$tmp/bench.json" 2>/dev/null; rc=$?
check "nav bench fields" python3 -c '
import json,sys; d=json.load(open(sys.argv[1]))
for k in ["pairs","solved_rate","plan_ms_p99","final_error_m_max","final_error_rad_max","collisions"]: assert k in d, k
assert d["pairs"]==5 and d["collisions"]==0' "$tmp/bench.json"

"$mobimo" nav plan --map "$tmp/map.yaml" --from 25,3,0 --to 12,6,0 --json >"$tmp/out" 2>"$tmp/err"; rc=$?
check "pose outside the map exits 2" test "$rc" -eq 2
check "one line naming the map" test "$(wc -l <"$tmp/err")" -eq 1 -a -n "$(grep map.yaml "$tmp/err")"
check "nothing on stdout" test ! -s "$tmp/out"
for bad in 1,x,0 inf,1,0 1,1; do
  "$mobimo" nav plan --map "$tmp/map.yaml" --from "$bad" --to 12,6,0 --json >"$tmp/out" 2>"$tmp/err"; rc=$?
  check "--from $bad exits 2 with one line naming --from" test "$rc" -eq 2 -a "$(wc -l <"$tmp/err")" -eq 1 -a -n "$(grep -- --from "$tmp/err")"
done
printf 'image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n' >"$tmp/bad.yaml"
printf 'P5\n10 10\n255\nxx' >"$tmp/m.pgm"
"$mobimo" nav plan --map "$tmp/bad.yaml" --from 1,1,0 --to 2,2,0 2>"$tmp/err" >/dev/null; rc=$?
check "corrupt map exits 2" test "$rc" -eq 2
check "corrupt map names file and line" grep -q "m.pgm:3:" "$tmp/err"
sed 's/  - {name: dining-table, type: table,/  - {name: dining-table, legs: 4, type: table,/' worlds/apartment.yaml >"$tmp/w.yaml"
"$mobimo" world info "$tmp/w.yaml" 2>"$tmp/err" >/dev/null; rc=$?
check "unknown key exits 2 with file:line" test "$rc" -eq 2 -a -n "$(grep -E 'w.yaml:[0-9]+: unknown key .legs.' "$tmp/err")"
"$mobimo" nav approach --world worlds/apartment.yaml --irm "$tmp/none.h5" --target couch-table --object g99 2>"$tmp/err" >/dev/null; rc=$?
check "unknown object exits 2" test "$rc" -eq 2 -a -n "$(grep "unknown object 'g99'" "$tmp/err")"
"$mobimo" nav --help >"$tmp/help"; rc=$?
check "nav --help" test "$rc" -eq 0 -a -n "$(grep approach "$tmp/help")"

echo "$pass passed, $fail failed"
test "$fail" -eq 0
