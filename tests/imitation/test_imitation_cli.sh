#!/usr/bin/env bash
# The CLI of issue 18: mocap info on every skeleton convention, a refusal, imitate with the
# NAOqi export and the replay, the swing foot's errors on the side kick, the head gaze, mobimo replay on a written trajectory, and bad input (exit 2,
# one stderr line naming the file).
set -uo pipefail
mobimo="$1"; root="$2"
cd "$root"
pass=0; fail=0
check() {  # check NAME CONDITION-COMMAND...
  local name="$1"; shift
  if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $name"; fi
}
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
data=tests/imitation/data/bvh_conventions

# a few conventions (every one is checked in test_conventions.cpp; a mobimo start costs ~0.5 s)
for name in mixamo optitrack_motive structure_facing_back; do
  file="$data/$name.bvh"
  expected="$name"; [ "$name" = structure_facing_back ] && expected=structure
  "$mobimo" mocap info "$file" --json >"$tmp/info.json" 2>"$tmp/err"; rc=$?
  check "mocap info $name exit 0" test "$rc" -eq 0
  check "mocap info $name: convention and every body part" python3 -c '
import json,sys
d=json.load(open(sys.argv[1]))
assert d["convention"]==sys.argv[2], d["convention"]
assert all(v is not None for v in d["body_parts"].values()), d["body_parts"]
assert d["frames"]==90 and d["format"]=="bvh"
' "$tmp/info.json" "$expected"
done

printf 'HIERARCHY\nROOT Base\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n JOINT Elbow\n {\n  OFFSET 0 100 0\n  CHANNELS 1 Xrotation\n  End Site\n  {\n   OFFSET 0 50 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0\n' >"$tmp/arm.bvh"
for cmd in "mocap info" "imitate"; do
  "$mobimo" $cmd "$tmp/arm.bvh" >/dev/null 2>"$tmp/err"; rc=$?
  check "$cmd: unknown skeleton exits 2" test "$rc" -eq 2
  check "$cmd: one stderr line naming the file and the conventions tried" bash -c \
    '[ "$(wc -l <"$1")" -eq 1 ] && grep -q "arm.bvh: no known skeleton: tried cmu (missing" "$1" && grep -q "by structure" "$1"' _ "$tmp/err"
done

"$mobimo" imitate "$data/mixamo.bvh" --out "$tmp/traj.csv" --naoqi "$tmp/naoqi.json" --replay \
  --json >"$tmp/imitate.json" 2>"$tmp/err"; rc=$?
check "imitate --naoqi --replay exit 0" test "$rc" -eq 0
check "imitate: one JSON object, no joint over its limit, the cost and the replay" python3 -c '
import json,sys
d=json.load(open(sys.argv[1]))
assert d["frames"]==90 and d["unstable_frames"]==0 and d["joint_speed_violation_frames"]==0
assert d["joint_speed_limit"] is True and "hand_err_cm" in d["without_joint_speed_limit"]
r=d["replay"]
assert r["frames"]==90 and r["fell"] is False and r["fall_frame"] is None, r
assert r["peak_tilt_deg"] < 15 and set(r) >= {"max_torso_drop_cm","peak_tilt_deg","fell","fall_frame"}
' "$tmp/imitate.json"
check "naoqi: names, angle lists and time lists as angleInterpolation takes them" python3 -c '
import json,sys
d=json.load(open(sys.argv[1]))
n=d["names"]; a=d["angleLists"]; t=d["timeLists"]
assert len(n)==len(a)==len(t) and "LShoulderPitch" in n and "RKneePitch" in n
assert "RHipYawPitch" not in n and "LHand" not in n and d["isAbsolute"] is True
for angles, times in zip(a, t):
    assert len(angles)==len(times)==90
    assert times[0] > 0 and all(b > x for x, b in zip(times, times[1:]))
' "$tmp/naoqi.json"

"$mobimo" replay "$tmp/traj.csv" --json >"$tmp/replay.json" 2>"$tmp/err"; rc=$?
check "replay exit 0" test "$rc" -eq 0
check "replay: the contract fields, stays up" python3 -c '
import json,sys
d=json.load(open(sys.argv[1]))
assert d["frames"]==90 and d["fell"] is False and d["fall_frame"] is None
assert 0 <= d["peak_tilt_deg"] < 15 and d["max_torso_drop_cm"] < 3
' "$tmp/replay.json"
"$mobimo" replay "$tmp/traj.csv" --servo soft --json >"$tmp/soft.json" 2>"$tmp/err"; rc=$?
check "replay --servo soft exit 0" test "$rc" -eq 0
"$mobimo" replay "$tmp/traj.csv" --servo wobbly >/dev/null 2>"$tmp/err"; rc=$?
check "replay --servo wobbly exits 2" test "$rc" -eq 2
head -c 200 "$tmp/traj.csv" >"$tmp/cut.csv"
"$mobimo" replay "$tmp/cut.csv" >/dev/null 2>"$tmp/err"; rc=$?
check "replay of a damaged file exits 2 naming file and line" bash -c \
  '[ "$(wc -l <"$1")" -eq 1 ] && grep -q "cut.csv:[0-9]" "$1"' _ "$tmp/err"

kick=tests/imitation/data/single_support/side_kick.bvh
"$mobimo" imitate "$kick" --json >"$tmp/kick.json" 2>"$tmp/err"; rc=$?
"$mobimo" imitate "$kick" --swing-foot-relative --json >"$tmp/kick_relative.json" 2>"$tmp/err"
check "imitate side_kick.bvh: the swing foot's errors, better than relative to the stance foot" \
  python3 -c '
import json,sys
d=json.load(open(sys.argv[1])); old=json.load(open(sys.argv[2]))
assert d["swing_foot_frames"] > 80 and d["unstable_frames"] == 0
assert 0 < d["swing_foot_err_reachable_cm"] <= d["swing_foot_err_cm"] + 1e-9
assert d["swing_foot_err_cm"] < 2.2 and old["swing_foot_err_cm"] > d["swing_foot_err_cm"] + 1
assert "swing_foot_err_cm" in d["error_definitions"]
' "$tmp/kick.json" "$tmp/kick_relative.json"
check "imitate side_kick.bvh exit 0" test "$rc" -eq 0

gaze=tests/imitation/data/gaze/head_turns.bvh
"$mobimo" imitate "$gaze" --head-gaze --json >"$tmp/gaze.json" 2>"$tmp/err"; rc=$?
check "imitate --head-gaze exit 0" test "$rc" -eq 0
check "imitate --head-gaze: head_err_deg over every frame, within the speed limits" python3 -c '
import json,sys
d=json.load(open(sys.argv[1]))
assert d["head_frames"] == d["frames"] == 300 and 0 < d["head_err_deg"] < d["head_err_max_deg"]
assert d["joint_speed_violation_frames"] == 0 and "head_err_deg" in d["error_definitions"]
' "$tmp/gaze.json"
"$mobimo" imitate "$kick" --swing-foot-speed -1 --json >"$tmp/out" 2>"$tmp/err"; rc=$?
check "imitate --swing-foot-speed -1 exits 2 with one line" bash -c \
  '[ "$1" -eq 2 ] && [ "$(wc -l <"$2")" -eq 1 ] && grep -q swing_foot_speed "$2"' _ "$rc" "$tmp/err"

bvh="${MOBIMO_SHARED_DIR:-../shared}/data/mocap/test_mocap.bvh"
if [ -f "$bvh" ]; then
  "$mobimo" imitate "$bvh" --no-joint-speed-limit --json >"$tmp/free.json" 2>"$tmp/err"
  "$mobimo" imitate "$bvh" --json >"$tmp/limited.json" 2>"$tmp/err"
  check "test_mocap.bvh: over the limits without it, within them by default" python3 -c '
import json,sys
free=json.load(open(sys.argv[1])); lim=json.load(open(sys.argv[2]))
assert free["joint_speed_violation_frames"] > 0 and lim["joint_speed_violation_frames"] == 0
assert "without_joint_speed_limit" not in free
assert lim["without_joint_speed_limit"]["joint_speed_violation_frames"] == free["joint_speed_violation_frames"]
' "$tmp/free.json" "$tmp/limited.json"
fi

echo "imitation CLI: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
