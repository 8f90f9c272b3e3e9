#!/usr/bin/env bash
# ultron info / cut / verify [--repair], driven like a user does.
set -euo pipefail
ultron=$1 make=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$make" a.ult --segments 5 --frames 30 --payload 1000

# info: a table and JSON whose byte ranges tile the file's segments.
"$ultron" info a.ult > info.txt
grep -q "a.ult: .* bytes, .ult format 1.0, closed (index and footer valid)" info.txt || fail "info header: $(cat info.txt)"
grep -q "^total: 5 segments, 150 frames, 0.000-4.967 s; checksums ok$" info.txt || fail "info total: $(cat info.txt)"
[ "$(grep -c '  ok$' info.txt)" = 5 ] || fail "info rows: $(cat info.txt)"
# Another codec's segments say nothing of their attributes: the header's are shown as they are.
grep -q "^stream: codec TEST .*, attributes normals, colors, codec config" info.txt || fail "info attributes of another codec: $(cat info.txt)"
"$ultron" info a.ult --json > a.json
python3 - <<'PY'
import json, os
d = json.load(open("a.json"))
s = d["segments"]
assert d["segments_count"] == len(s) == 5 and d["frames"] == 150, d
assert d["has_footer"] is True and d["checksums_ok"] is True and d["problems"] == [], d
assert d["timebase"] == [1, 90000] and d["codec"] == "TEST" and d["bytes"] == os.path.getsize("a.ult"), d
assert [x["index"] for x in s] == [0, 1, 2, 3, 4] and [x["number"] for x in s] == [0, 1, 2, 3, 4]
assert [x["first_frame"] for x in s] == [0, 30, 60, 90, 120] and all(x["frames"] == 30 for x in s)
assert all(a["offset"] + a["size"] == b["offset"] for a, b in zip(s, s[1:])), s
assert abs(s[1]["first_time_s"] - 1.0) < 1e-9, s[1]
data = open("a.ult", "rb").read()
for x in s:
    chunk = data[x["offset"]:x["offset"] + x["size"]]
    assert chunk[4:8] == b"SEGM" and int.from_bytes(chunk[:4], "little") + 16 == x["size"], x
PY

# A torn tail (no footer): the segments' checksums are fine, and the total
# says there is more below rather than that all is ok.
head -c $(( $(stat -c %s a.ult) - 100 )) a.ult > torn.ult
"$ultron" info torn.ult > torn.txt
grep -q "^total: [^;]*; 1 problem(s) below$" torn.txt || fail "info total of a torn file: $(cat torn.txt)"
grep -q "^problem: " torn.txt || fail "info of a torn file: no problem line: $(cat torn.txt)"

# extract-key of another codec's stream says so (it read a version number out of the payload).
set +e; "$ultron" extract-key a.ult --segment 0 -o k.drc 2> ek.err; rc=$?; set -e
[ "$rc" = 1 ] && grep -q "^ultron: a.ult: segments of codec TEST, not Ultron's" ek.err || fail "extract-key of TEST: exit $rc, $(cat ek.err)"

# verify: a valid file passes.
"$ultron" verify a.ult > v.txt || fail "verify rejected a valid file: $(cat v.txt)"
grep -q "a.ult: ok: 5 segments, 150 frames" v.txt || fail "verify output: $(cat v.txt)"

# cut: a splice of bytes that is itself valid, and keeps the segment numbers.
"$ultron" cut a.ult --segments 1:3 -o c.ult 2> cut.err
grep -q "ultron cut: wrote c.ult: $(stat -c %s c.ult) bytes, segments 1:3 (3 segments, 90 frames)" cut.err || fail "cut: $(cat cut.err)"
"$ultron" cut a.ult --segments 1:3 -o /dev/null 2> cut_null.err  # the bytes written, not the size of /dev/null
grep -q "ultron cut: wrote /dev/null: $(stat -c %s c.ult) bytes," cut_null.err || fail "cut -o /dev/null: $(cat cut_null.err)"
mkdir -p cut_dir
rc=0; "$ultron" cut a.ult --segments 1:3 -o cut_dir 2> cut_dir.err || rc=$?
[ "$rc" = 2 ] && grep -q "cut_dir: is a directory" cut_dir.err || fail "cut -o a directory: exit $rc, $(cat cut_dir.err)"
"$ultron" verify c.ult > /dev/null || fail "the cut is not a valid file"
"$ultron" info c.ult --json > c.json
python3 - <<'PY'
import json
a, c = json.load(open("a.json")), json.load(open("c.json"))
assert [x["number"] for x in c["segments"]] == [1, 2, 3] and c["frames"] == 90, c
A, C = open("a.ult", "rb").read(), open("c.ult", "rb").read()
first = a["segments"][0]["offset"]
assert C[:first] == A[:first], "the prefix (signature, header, metadata) is copied"
for x, y in zip(a["segments"][1:4], c["segments"]):
    assert A[x["offset"]:x["offset"] + x["size"]] == C[y["offset"]:y["offset"] + y["size"]]
PY
"$ultron" cut a.ult --segments 1:3 -o - > c_stdout.ult
cmp -s c.ult c_stdout.ult || fail "cut to stdout differs from cut to a file"
"$ultron" cut c.ult --segments 3: -o c3.ult 2> /dev/null
[ "$("$ultron" info c3.ult --json | python3 -c 'import json,sys; print([s["number"] for s in json.load(sys.stdin)["segments"]])')" = "[3]" ] ||
  fail "a cut of a cut keeps the numbers"
# Bad ranges (malformed, or naming segments the file lacks) are command-line errors: exit 2.
if "$ultron" cut a.ult --segments 3:1 -o x.ult 2> e1; then fail "accepted 3:1"; fi
[ "$(cat e1)" = "ultron: --segments: range '3:1' ends before it starts" ] || fail "3:1: $(cat e1)"
if "$ultron" cut a.ult --segments 2:9 -o x.ult 2> e2; then fail "accepted a range past the end"; else rc=$?; fi
[ "$rc" = 2 ] || fail "range past the end: exit $rc"
grep -q "no segment 9 for --segments 2:9 (the file has segments 0:4)" e2 || fail "range message: $(cat e2)"
[ ! -e x.ult ] || fail "a refused cut left a file"
if "$ultron" cut a.ult --segments 0:1 -o a.ult 2> e3; then fail "cut over its own input"; fi
"$ultron" verify a.ult > /dev/null || fail "a refused cut damaged its input"

# A crashed writer: the file ends inside a segment and has no index.
size=$(stat -c %s a.ult)
head -c $((size - 500)) a.ult > torn.ult
if "$ultron" verify torn.ult > torn.txt; then fail "verify accepted a torn file"; fi
grep -q "torn.ult: segment 4 at byte .*: incomplete chunk" torn.txt || fail "torn: $(cat torn.txt)"
grep -q "torn.ult: no valid index and footer" torn.txt || fail "torn: $(cat torn.txt)"
"$ultron" info torn.ult | grep -q "not closed (no valid index: segments found by scanning)" || fail "info on torn"
"$ultron" verify --repair torn.ult > repair.txt || fail "repair failed: $(cat repair.txt)"
grep -q "torn.ult: repaired: 4 segments, 120 frames kept" repair.txt || fail "repair: $(cat repair.txt)"
"$ultron" verify torn.ult > /dev/null || fail "repaired file does not verify"
"$ultron" verify --repair torn.ult | grep -q "nothing to repair" || fail "second repair did something"
# An unclosed file with all its segments complete loses none.
"$make" open.ult --segments 3 --open
"$ultron" verify --repair open.ult | grep -q "repaired: 3 segments, 90 frames kept; 0 bytes cut" || fail "open file"

# Damage in the middle: verify names it; repair refuses and leaves the file alone.
"$make" d.ult --segments 4 --open
seg2=$("$ultron" info d.ult --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["segments"][2]["offset"])')
python3 -c "
b = bytearray(open('d.ult', 'rb').read()); b[$seg2 + 100] ^= 0x20; open('d.ult', 'wb').write(b)"
cp d.ult d_before.ult
if "$ultron" verify d.ult > d.txt; then fail "verify missed a flipped bit"; fi
grep -q "d.ult: segment 2 at byte $seg2: checksum mismatch; bytes $seg2-.* skipped" d.txt || fail "damage: $(cat d.txt)"
if "$ultron" verify --repair d.ult 2> d.err; then fail "repair accepted a damaged file"; fi
grep -q "cannot repair d.ult: segment 2 at byte $seg2: checksum mismatch" d.err || fail "refusal: $(cat d.err)"
[ "$(wc -l < d.err)" = 1 ] || fail "refusal is not one line"
cmp -s d.ult d_before.ult || fail "a refused repair changed the file"
"$ultron" info d.ult | grep -q "segment 2 at byte $seg2: checksum mismatch" || fail "info does not show the bad segment"

# Not a .ult: one line, exit 1.
printf 'ply\nformat ascii 1.0\n' > not.ult
for cmd in info verify "verify --repair"; do
  # shellcheck disable=SC2086
  if "$ultron" $cmd not.ult 2> n.err; then fail "$cmd accepted a PLY"; else rc=$?; fi
  [ "$rc" = 1 ] || fail "$cmd exit $rc"
  [ "$(cat n.err)" = "ultron: not.ult: not a .ult file (bad signature at byte 0)" ] || fail "$cmd: $(cat n.err)"
done
if "$ultron" info missing.ult 2> m.err; then fail "info accepted a missing file"; fi
grep -q "cannot open missing.ult (No such file or directory)" m.err || fail "missing: $(cat m.err)"
echo "container CLI tests passed"
