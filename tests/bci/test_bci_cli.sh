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
echo "bci CLI contract: ok"
