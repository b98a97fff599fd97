#!/usr/bin/env bash
# `mobimo kb` end to end with curl: seed from a problem, move things over HTTP, stop with SIGTERM,
# export the database as PDDL and plan on it with `mobimo pddl plan`; the plan must use the moves.
set -uo pipefail
mobimo="$1"; root="$2"
cd "$root"
pass=0; fail=0
check() {  # check NAME COMMAND...
  local name="$1"; shift
  if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $name"; fi
}
tmp="$(mktemp -d)"; server=""
cleanup() { [ -n "$server" ] && kill -9 "$server" 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
if ! command -v curl >/dev/null; then echo "curl missing: skipped"; exit 77; fi

echo "s3cret" >"$tmp/token"
"$mobimo" kb serve --db "$tmp/kb.sqlite" --port 0 --token-file "$tmp/token" \
  --problem scenes/assist/domestic-s5.pddl --json >"$tmp/ready.json" 2>"$tmp/server.log" &
server=$!
for _ in $(seq 1 100); do python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$tmp/ready.json" 2>/dev/null && break; sleep 0.1; done
port=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["port"])' "$tmp/ready.json")
base="http://127.0.0.1:$port"
auth="Authorization: Bearer s3cret"

code=$(curl -s -o "$tmp/r" -w '%{http_code}' -X PATCH -d '{"attributes":{"position":"couch-table"}}' "$base/objects/b2")
check "write without token is 401" test "$code" = 401
code=$(curl -s -o "$tmp/r" -w '%{http_code}' -X PATCH -H "$auth" -d '{"attributes":{"position":"couch-table"}}' "$base/objects/b2")
check "write with token is 200" test "$code" = 200
# the robot starts in the garden now, next to the friend
code=$(curl -s -o "$tmp/r" -w '%{http_code}' -X PATCH -H "$auth" -d '{"attributes":{"in-room":"garden"}}' "$base/objects/omnirob")
check "moving a constant is 200" test "$code" = 200
code=$(curl -s -o "$tmp/r" -w '%{http_code}' -X PATCH -H "$auth" -d '{"attributes":{"in-room":"couch-table"}}' "$base/objects/omnirob")
check "a table is not a room: 400" test "$code" = 400
check "the 400 names the reason" grep -q "is a table, not a room" "$tmp/r"
curl -s "$base/problem.pddl?goal=%28%3D%20%28in-room%20omnirob%29%20kitchen%29" >"$tmp/http.pddl"
"$mobimo" pddl plan scenes/assist/domestic.pddl "$tmp/http.pddl" --json >"$tmp/p1.json" 2>/dev/null
check "GET /problem.pddl plans from the garden" python3 -c '
import json,sys
d=json.load(open(sys.argv[1]))
assert d["solved"] and d["plan"]==["(move omnirob garden kitchen)"], d
' "$tmp/p1.json"

kill -TERM "$server"; wait "$server"; rc=$?; server=""
check "SIGTERM exits 0" test "$rc" -eq 0
check "server log says it stopped" grep -q "SIGTERM, stopping at revision 37" "$tmp/server.log"

goal='(exists (?g - glass) (and (= (shape ?g) balloon) (= (content ?g) red-wine) (= (position ?g) friend)))'
"$mobimo" kb export --db "$tmp/kb.sqlite" --goal "$goal" --out "$tmp/state.pddl"
check "export exits 0" test $? -eq 0
"$mobimo" pddl plan scenes/assist/domestic.pddl "$tmp/state.pddl" --json >"$tmp/plan.json" 2>/dev/null
check "the exported state plans" python3 -c '
import json,sys
d=json.load(open(sys.argv[1]))
assert d["solved"], d
plan=d["plan"]
assert "(grasp omnirob b2 couch-table)" in plan, plan
assert not any(p.startswith("(move omnirob kitchen") for p in plan), plan
' "$tmp/plan.json"
python3 -c 'import json,sys; print("\n".join(json.load(open(sys.argv[1]))["plan"]))' "$tmp/plan.json" >"$tmp/plan.txt"
"$mobimo" pddl validate scenes/assist/domestic.pddl "$tmp/state.pddl" "$tmp/plan.txt" >/dev/null 2>&1
check "the plan validates on the export" test $? -eq 0
"$mobimo" kb serve --db "$tmp/kb.sqlite" --port 0 >/dev/null 2>"$tmp/err"; rc=$?
check "serve without a token exits 2" test "$rc" -eq 2
check "and says why" grep -q "writes need a token" "$tmp/err"

"$mobimo" kb bench --writes 5 --json >"$tmp/bench.json" 2>/dev/null
check "kb bench prints one JSON object with both settings" python3 -c '
import json,sys
d=json.load(open(sys.argv[1]))
assert [r["synchronous"] for r in d["runs"]]==["full","normal"], d
assert all(r["writes"]==5 and r["write"]["median_ms"]<=r["write"]["max_ms"] for r in d["runs"]), d
' "$tmp/bench.json"

echo "kb_cli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
