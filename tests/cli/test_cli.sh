#!/usr/bin/env bash
# The CLI contract: --json prints exactly one JSON object, bad input exits 2 with a message
# naming the file (and line), --help teaches.
set -uo pipefail
mobimo="$1"; root="$2"
cd "$root"
pass=0; fail=0
check() {  # check NAME CONDITION-COMMAND...
  local name="$1"; shift
  if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $name"; fi
}
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT

"$mobimo" model info models/nao.urdf --json >"$tmp/nao.json" 2>"$tmp/err"; rc=$?
check "model info exit 0" test "$rc" -eq 0
check "model info is one JSON object with the contract fields" python3 -c '
import json,sys
d=json.load(open(sys.argv[1]))
assert d["name"]=="nao" and d["dof"]==25, d["dof"]
assert abs(d["total_mass_kg"]-5.19535)<1e-5
assert "r_gripper" in d["links"] and len(d["frames"])==len(d["links"])
assert any(j["name"]=="RHipYawPitch" and j["mimic"]["joint"]=="LHipYawPitch" for j in d["joints"])
' "$tmp/nao.json"
"$mobimo" model info models/omnirob.urdf --json >"$tmp/omni.json"
check "omnirob has 10 dof" python3 -c 'import json,sys; assert json.load(open(sys.argv[1]))["dof"]==10' "$tmp/omni.json"

printf '<robot name="r">\n<link name="a">\n</robot>\n' >"$tmp/broken.urdf"
"$mobimo" model info "$tmp/broken.urdf" >/dev/null 2>"$tmp/err"; rc=$?
check "malformed URDF exits 2" test "$rc" -eq 2
check "malformed URDF message names file and line" grep -q "broken.urdf:[0-9]" "$tmp/err"

printf '<robot name="r"><link name="a"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>' >"$tmp/incomplete.urdf"
"$mobimo" model info "$tmp/incomplete.urdf" >/dev/null 2>"$tmp/err"; rc=$?
check "incomplete URDF exits 2" test "$rc" -eq 2
check "incomplete URDF names the missing link" grep -q "b" "$tmp/err"

"$mobimo" model info /nonexistent.urdf >/dev/null 2>"$tmp/err"; rc=$?
check "missing file exits 2" test "$rc" -eq 2
"$mobimo" model info >/dev/null 2>&1; rc=$?
check "missing argument exits 2" test "$rc" -eq 2
"$mobimo" --help >"$tmp/help"; rc=$?
check "help exits 0" test "$rc" -eq 0
check "help lists commands" grep -q "model" "$tmp/help"

"$mobimo" bench kinematics --robot models/omnirob.urdf --samples 2000 --ik-trials 200 \
  --kdl-ik-trials 40 --json >"$tmp/bench.json"; rc=$?
check "bench kinematics exit 0" test "$rc" -eq 0
check "bench kinematics JSON fields" python3 -c '
import json,sys
d=json.load(open(sys.argv[1]))
for k in ["fk_ns","fk_kdl_ns","jac_ns","jac_kdl_ns"]: assert d[k]>0, k
assert d["ik6d_trials"]==200 and d["ik6d_kdl_trials"]==40
for k in ["ik6d_success","ik6d_norestart_success","ik6d_kdl_success","ik6d_restarts_success",
          "ik6d_kdl_restarts_success"]: assert 0<=d[k]<=1, k
# medians of a pair are over the targets both solved: present exactly when there is one
for pair, fields in [("ik6d_single_both_solved", ["ik6d_norestart_median_us","ik6d_kdl_median_us"]),
                     ("ik6d_restarts_both_solved", ["ik6d_restarts_median_us","ik6d_kdl_restarts_median_us"])]:
  assert 0<=d[pair]<=40
  for k in fields: assert (d[k] is None)==(d[pair]==0) and (d[k] is None or d[k]>0), k
assert d["ik6d_single_both_solved"] <= 40*min(d["ik6d_norestart_success"],d["ik6d_kdl_success"])+1e-9
' "$tmp/bench.json"
"$mobimo" bench kinematics --robot models/omnirob.urdf --ik-budget-us 0 >/dev/null 2>"$tmp/err"; rc=$?
check "bench kinematics: a zero budget exits 2" test "$rc" -eq 2
"$mobimo" bench kinematics --robot models/nao.urdf --chain nonsense >/dev/null 2>"$tmp/err"; rc=$?
check "bad --chain exits 2" test "$rc" -eq 2

# planning, assistant, planners: one cheap run each, and bad input exits 2
"$mobimo" pddl plan scenes/assist/domestic.pddl scenes/assist/domestic-s1.pddl --json >"$tmp/pddl.json"
check "pddl plan solves S1 with a one-line plan" python3 -c '
import json,sys
d=json.load(open(sys.argv[1])); assert d["solved"] and d["plan"] and d["cost"]>0' "$tmp/pddl.json"
"$mobimo" pddl plan /nonexistent.pddl x.pddl >/dev/null 2>"$tmp/err"; rc=$?
check "pddl missing file exits 2" test "$rc" -eq 2
printf 'select\nselect\nselect\nselect\n' | "$mobimo" assist menu --domain scenes/assist/domestic.pddl \
  --problem scenes/assist/domestic-s1.pddl --json >"$tmp/menu.json" 2>/dev/null
check "assist menu driven by typed commands ends with a planned goal" python3 -c '
import json,sys
d=json.load(open(sys.argv[1])); assert d["finished"] and d["solved"] and d["plan"]' "$tmp/menu.json"
"$mobimo" plan --scene scenes/plan/collision_free.yaml --planner bi2rrtstar --time 1 --seed 1 \
  --out "$tmp/path.json" --json >"$tmp/plan.json"
check "plan returns a valid path and writes path.json" python3 -c '
import json,sys
d=json.load(open(sys.argv[1])); p=json.load(open(sys.argv[2]))
# valid at the resolution of the planner (its contract); "valid" is the 5x finer verdict
assert d["solved"] and d["valid_at_planner_resolution"] and isinstance(d["valid"], bool)
assert d["valid"] or d["invalid_reason"].startswith("collision")
assert len(p["waypoints"])==d["waypoints"]
assert len(p["joint_names"])==10 and all(len(w)==10 for w in p["waypoints"])' "$tmp/plan.json" "$tmp/path.json"
"$mobimo" plan --scene scenes/plan/collision_free.yaml --planner bi2rrtstar --time 1 --seed 1 \
  --checker spheres --json >"$tmp/plan_spheres.json"
check "plan --checker spheres: certified edges hold under the 5x finer FCL validation" python3 -c '
import json,sys
d=json.load(open(sys.argv[1])); assert d["checker"]=="spheres" and d["solved"] and d["valid"]' "$tmp/plan_spheres.json"
"$mobimo" plan --scene scenes/plan/collision_free.yaml --checker cubes 2>"$tmp/err" >/dev/null; rc=$?
check "plan --checker cubes exits 2 naming the option" test "$rc" -eq 2 -a -n "$(grep -- --checker "$tmp/err")"
for args in "imitate /nonexistent.mvnx" "motor learn /nonexistent.mvnx" "reach stance /nonexistent.h5 --grasp 0,0,0,0,0,0" "mocap info /nonexistent.bvh" "plan --scene /nonexistent.yaml --planner rrt"; do
  # shellcheck disable=SC2086
  "$mobimo" $args >/dev/null 2>"$tmp/err"; rc=$?
  check "'$args' exits 2 with a message" test "$rc" -eq 2 -a -s "$tmp/err"
done

echo "$pass passed, $fail failed"
test "$fail" -eq 0
