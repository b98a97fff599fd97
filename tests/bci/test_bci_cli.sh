#!/usr/bin/env bash
# bci CLI contract: --json is one JSON object; bad files exit 2 with one stderr line naming them.
set -euo pipefail
mobimo="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$mobimo" bci synth --trials 5 --separability 1 --seed 3 --out "$tmp/s.edf" --json > "$tmp/synth.json" 2>/dev/null
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['files'][0]['trials']==5" "$tmp/synth.json" \
  || fail "synth --json"
"$mobimo" bci info "$tmp/s.edf" --json > "$tmp/info.json"
python3 - "$tmp/info.json" <<'PY' || fail "info --json"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["format"] == "EDF+" and len(d["channels"]) == 64, d["format"]
assert d["channels"][0]["name"] == "Fp1" and d["channels"][0]["rate_hz"] == 250
assert len(d["annotations"]) == 5
PY
# truncated: exit 2, one line naming the file
head -c 300000 "$tmp/s.edf" > "$tmp/t.edf"
set +e
"$mobimo" bci info "$tmp/t.edf" > /dev/null 2> "$tmp/err"
code=$?
set -e
[ "$code" -eq 2 ] || fail "truncated file: exit $code"
[ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "truncated file: not one stderr line"
grep -q "t.edf" "$tmp/err" || fail "truncated file: message does not name the file"
# a model file that is not a model
echo "garbage" > "$tmp/m.pt"
set +e
"$mobimo" bci decode "$tmp/m.pt" --replay "$tmp/s.edf" > /dev/null 2> "$tmp/err"
code=$?
set -e
[ "$code" -eq 2 ] || fail "bad model: exit $code"
grep -q "m.pt" "$tmp/err" || fail "bad model: message does not name the file"
# a missing file
set +e
"$mobimo" bci info "$tmp/none.edf" > /dev/null 2> "$tmp/err"
code=$?
set -e
[ "$code" -eq 2 ] || fail "missing file: exit $code"
# samples over a socket: `bci stream` into `bci decode --socket 0` gives the replay's commands
"$mobimo" bci train "$tmp/s.edf" --net hybrid --width 0.1 --epochs 1 --no-fbcsp --holdout 0.4 \
  --threads 1 --out "$tmp/n.pt" --json > /dev/null 2>&1 || fail "tiny train"
"$mobimo" bci decode "$tmp/n.pt" --replay "$tmp/s.edf" --threshold 0.2 --json > "$tmp/file.json"
"$mobimo" bci decode "$tmp/n.pt" --socket 0 --threshold 0.2 --accept-timeout 30 --json \
  > "$tmp/sock.json" 2> "$tmp/sock.err" &
decoder=$!
port=""
for _ in $(seq 1 300); do
  port="$(sed -n 's/.*listening on 127.0.0.1:\([0-9]*\).*/\1/p' "$tmp/sock.err")"
  [ -n "$port" ] && break
  sleep 0.1
done
[ -n "$port" ] || fail "socket decoder never listened"
"$mobimo" bci stream "$tmp/s.edf" --port "$port" 2> /dev/null || fail "bci stream"
wait "$decoder" || fail "socket decoder exit"
python3 - "$tmp/file.json" "$tmp/sock.json" <<'PY' || fail "socket commands differ from the replay's"
import json, sys
f, s = (json.load(open(p)) for p in sys.argv[1:3])
key = lambda d: [(c["time_s"], c["command"]) for c in d["command_list"]]
assert f["commands"] > 0, "no command to compare"
assert f["steps"] == s["steps"] and key(f) == key(s), (f["steps"], s["steps"])
PY
# a port nobody listens on: exit 2, one line
set +e
"$mobimo" bci stream "$tmp/s.edf" --port 1 --connect-timeout 0.2 > /dev/null 2> "$tmp/err"
code=$?
set -e
[ "$code" -eq 2 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "stream to a closed port: exit $code"
echo "bci CLI contract: ok"
