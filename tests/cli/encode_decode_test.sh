#!/usr/bin/env bash
# encode -> decode -> eval, pipes, extract-key, decode after damage, as a user runs them.
set -euo pipefail
ultron=$1 work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$ultron" synth --kind constant --frames 12 --detail 0.2 -o input
"$ultron" encode -i input -o seq.ult --max-segment 5 2> encode.err
grep -q "encoded 12 frames in 3 segments" encode.err || fail "summary: $(cat encode.err)"
"$ultron" info seq.ult --json > info.json
python3 - <<'PY'
import json
d = json.load(open("info.json"))
assert d["frames"] == 12 and [s["frames"] for s in d["segments"]] == [5, 5, 2], d
assert all(s["key_vertices"] > 0 for s in d["segments"]), d
PY

"$ultron" decode -i seq.ult -o out 2> /dev/null
[ "$(ls out | wc -l)" = 12 ] || fail "decode wrote $(ls out | wc -l) frames"
"$ultron" eval input out --json > eval.json
python3 - <<'PY'
import json
s = json.load(open("eval.json"))["summary"]
assert s["frames"] == 12 and 60 < s["psnr_db_mean"] < 200, s
PY

# Colours the frames carry are shown though the header, written before the
# first frame, declares none.
mkdir -p coloured
python3 - <<'PY'
for t in range(2):
    with open(f"coloured/frame_{t:05d}.ply", "w") as f:
        f.write("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                "property uchar red\nproperty uchar green\nproperty uchar blue\nelement face 4\n"
                "property list uchar int vertex_indices\nend_header\n")
        for v in ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)):
            f.write("%g %g %g 200 %d 10\n" % (v[0] + 0.1 * t, v[1], v[2], 20 * t))
        f.write("3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
PY
"$ultron" encode -q -i coloured -o coloured.ult
"$ultron" info coloured.ult | grep -q "attributes colors in the segments (none declared)," ||
  fail "info of coloured frames: $("$ultron" info coloured.ult)"
"$ultron" info coloured.ult --json | python3 -c "import json,sys; d=json.load(sys.stdin); assert d['segments'][0]['attributes'] == ['colors'], d" ||
  fail "info --json of coloured frames"
"$ultron" info seq.ult | grep -q "attributes none," || fail "info of frames without attributes: $("$ultron" info seq.ult)"
# Own times that go back (or repeat) are kept non-decreasing, with one warning.
mkdir -p backwards
for t in 0 1 2; do
  sed "s/^format ascii 1.0$/format ascii 1.0\ncomment time $(( (t == 2) ? 0 : t + 1 ))/" "coloured/frame_0000$(( t % 2 )).ply" > "backwards/frame_0000$t.ply"
done
"$ultron" encode -q -i backwards -o backwards.ult 2> back.err || fail "encode of frames whose time goes back: $(cat back.err)"
[ "$(grep -c "warning: backwards/frame_00002.ply: time 0 s is not after the previous frame's (2 s)" back.err)" = 1 ] &&
  [ "$(wc -l < back.err)" = 1 ] || fail "the warning for a time going back: $(cat back.err)"

# Without its footer: exit 1 with one line, unless the selection's end was
# reached; a damaged footer on stdin is said once.
seg1_end=$("$ultron" info seq.ult --json | python3 -c 'import json,sys; s=json.load(sys.stdin)["segments"][1]; print(s["offset"] + s["size"])')
head -c "$seg1_end" seq.ult > open.ult
for args in "-i open.ult" "-i - --stdin"; do
  run_decode() { if [ "$args" = "-i - --stdin" ]; then "$ultron" decode -q -i - "$@" < open.ult; else "$ultron" decode -q -i open.ult "$@"; fi; }
  rc=0; rm -rf o_open; run_decode -o o_open 2> open.err || rc=$?
  [ "$rc" = 1 ] && [ "$(wc -l < open.err)" = 1 ] && grep -q ": no footer: the stream was not closed" open.err &&
    [ "$(ls o_open | wc -l)" = 10 ] || fail "decode $args of a file without footer: exit $rc, $(cat open.err)"
  rc=0; rm -rf o_open; run_decode -o o_open --segments 0:1 2> open.err || rc=$?
  [ "$rc" = 0 ] && [ ! -s open.err ] && [ "$(ls o_open | wc -l)" = 10 ] || fail "decode $args --segments 0:1: exit $rc, $(cat open.err)"
  rc=0; rm -rf o_open; run_decode -o o_open --frames 2:4 2> open.err || rc=$?
  [ "$rc" = 0 ] && [ ! -s open.err ] || fail "decode $args --frames 2:4: exit $rc, $(cat open.err)"
done
# Torn inside the chunk after segment 1 (a writer that crashed mid-write):
# --segments 0:1 has all it selects (exit 0, a note), 0:2 does not (exit 1).
head -c "$((seg1_end + 100))" seq.ult > torn.ult
for input in "-i torn.ult" "-i -"; do
  # shellcheck disable=SC2086
  rc=0; rm -rf o_torn; "$ultron" decode $input -o o_torn --segments 0:1 < torn.ult 2> torn.err || rc=$?
  [ "$rc" = 0 ] && [ "$(ls o_torn | wc -l)" = 10 ] && grep -q "^ultron decode: past the selected segments: " torn.err &&
    ! grep -q "^ultron:" torn.err || fail "decode $input --segments 0:1 of a torn file: exit $rc, $(cat torn.err)"
  # shellcheck disable=SC2086
  rc=0; rm -rf o_torn; "$ultron" decode -q $input -o o_torn --segments 0:2 < torn.ult 2> torn.err || rc=$?
  [ "$rc" = 1 ] && [ "$(ls o_torn | wc -l)" = 10 ] || fail "decode $input --segments 0:2 of a torn file: exit $rc, $(cat torn.err)"
done
# A damaged selected segment is never excused, however far the file goes on:
# segment 1 of --segments 0:1 flipped, segment 2 intact, no index (review: the
# damage was taken for a note past the selection, exit 0).
seg1=$("$ultron" info seq.ult --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["segments"][1]["offset"])')
python3 - "$seg1" <<'PY'
import sys
b = bytearray(open("seq.ult", "rb").read())
b[int(sys.argv[1]) + 1] ^= 0x40  # its length: the walk drops it and resynchronises
open("bad1.ult", "wb").write(b)
PY
data_end=$("$ultron" info seq.ult --json | python3 -c 'import json,sys; s=json.load(sys.stdin)["segments"][-1]; print(s["offset"] + s["size"])')
head -c "$data_end" bad1.ult > bad1_open.ult  # without its index and footer: read by a walk
rc=0; rm -rf o_bad1; "$ultron" decode -q -i bad1_open.ult -o o_bad1 --segments 0:1 2> bad1.err || rc=$?
[ "$rc" = 1 ] && [ "$(ls o_bad1 | wc -l)" = 5 ] && grep -q "at byte $seg1: " bad1.err ||
  fail "decode --segments 0:1 with segment 1 damaged: exit $rc, $(cat bad1.err)"
python3 -c "b = bytearray(open('seq.ult', 'rb').read()); b[-5] ^= 1; open('bad_foot.ult', 'wb').write(b)"
rc=0; "$ultron" decode -q -i - -o o_foot < bad_foot.ult 2> foot.err || rc=$?
[ "$rc" = 1 ] && [ "$(wc -l < foot.err)" = 1 ] && grep -q "^ultron: stdin: footer at byte .*: checksum mismatch" foot.err ||
  fail "a damaged footer on stdin: exit $rc, $(cat foot.err)"

# An answer on stdout that could not be written is a failure, one line on stderr.
for cmd in "info seq.ult" "info seq.ult --json" "verify seq.ult" "eval input out" "eval input out --json"; do
  rc=0
  # shellcheck disable=SC2086
  "$ultron" $cmd > /dev/full 2> full.err || rc=$?
  [ "$rc" = 1 ] && [ "$(cat full.err)" = "ultron: stdout: write failed (No space left on device)" ] ||
    fail "ultron $cmd > /dev/full: exit $rc, $(cat full.err)"
done

# Pipes: a PLY stream in, a .ult stream out, decoded from stdin: the same frames as the file path.
"$ultron" synth --kind constant --frames 12 --detail 0.2 -o - | "$ultron" encode -i - -o - --fps 30 --max-segment 5 -q |
  "$ultron" decode -i - -o piped 2> /dev/null
for f in out/*.ply; do cmp -s "$f" "piped/$(basename "$f")" || fail "piped frame $(basename "$f") differs"; done

# Selections.
"$ultron" decode -i seq.ult -o sel --frames 4:6 2> /dev/null
[ "$(ls sel | tr '\n' ' ')" = "frame_00004.ply frame_00005.ply frame_00006.ply " ] || fail "frames 4:6 gave $(ls sel)"
"$ultron" decode -i seq.ult -o seg --segments 2 2> /dev/null
[ "$(ls seg | tr '\n' ' ')" = "frame_00010.ply frame_00011.ply " ] || fail "segment 2 gave $(ls seg)"

# The key frame is a plain Draco file.
"$ultron" extract-key seq.ult --segment 1 -o key.drc
if command -v draco_decoder > /dev/null; then
  draco_decoder -i key.drc -o key.ply > /dev/null || fail "draco_decoder rejected the key frame"
fi
if "$ultron" extract-key seq.ult --segment 9 -o x.drc 2> nokey.err; then fail "extract-key of a missing segment"; fi
grep -q "no segment 9 (3 segments)" nokey.err || fail "message: $(cat nokey.err)"

# Damage: a flipped byte inside segment 1 loses that segment only; exit 1 with the reason.
python3 - <<'PY'
import json
d = json.load(open("info.json"))
s = d["segments"][1]
b = bytearray(open("seq.ult", "rb").read())
b[s["offset"] + s["size"] // 2] ^= 0x40
open("damaged.ult", "wb").write(b)
PY
if "$ultron" decode -i damaged.ult -o dmg 2> dmg.err; then fail "decode of a damaged file exited 0"; fi
[ "$(ls dmg | wc -l)" = 7 ] || fail "damaged decode wrote $(ls dmg | wc -l) frames, want 7"
grep -q "checksum" dmg.err || fail "damage message: $(cat dmg.err)"
# A truncated file decodes up to its last complete segment.
head -c "$(python3 -c "import json; d=json.load(open('info.json')); s=d['segments'][2]; print(s['offset'] + 10)")" seq.ult > cut.ult
"$ultron" decode -i cut.ult -o cut 2> /dev/null || true
[ "$(ls cut | wc -l)" = 10 ] || fail "truncated decode wrote $(ls cut | wc -l) frames, want 10"

# Varying topology: one key frame per frame, still exact enough to evaluate.
"$ultron" synth --kind varying --frames 3 --detail 0.2 -o var
"$ultron" encode -i var -o var.ult --log-decisions decisions.tsv -q
[ "$(grep -c $'\tkey\t' decisions.tsv)" = 3 ] || fail "decisions: $(cat decisions.tsv)"
"$ultron" eval var var.ult > /dev/null
# A .ult without its footer is measured as far as it decodes, and said so
# with exit 1, as decode does (QA: exit 0 without a word).
head -c $(( $(stat -c %s var.ult) - 32 )) var.ult > var_torn.ult
set +e; "$ultron" eval var var_torn.ult > torn_eval.out 2> torn_eval.err; rc=$?; set -e
[ "$rc" = 1 ] && grep -q "var_torn.ult: no footer" torn_eval.err && grep -q "^summary: 3 frames" torn_eval.out ||
  fail "eval of a .ult without footer: exit $rc: $(cat torn_eval.err)"
# A cut keeps its frame numbers: its first frame is not 0, which is no gap (review).
"$ultron" cut var.ult --segments 1: -o var_cut.ult 2> /dev/null
mkdir -p var_tail && cp var/frame_00001.ply var/frame_00002.ply var_tail/
"$ultron" eval var_tail var_cut.ult > cut_eval.out 2> cut_eval.err && grep -q "^summary: 2 frames" cut_eval.out ||
  fail "eval of a cut .ult: $(cat cut_eval.err)"
# Two streams in one file: the second is said, not a missing footer (the first has one; QA).
cat var.ult var.ult > var_twice.ult
set +e; "$ultron" eval var var_twice.ult > /dev/null 2> twice_eval.err; rc=$?; set -e
[ "$rc" = 1 ] && grep -q "another stream begins" twice_eval.err && ! grep -q "no footer" twice_eval.err ||
  fail "eval of two streams: exit $rc: $(cat twice_eval.err)"
# A damaged segment: the frames before it are measured (QA: nothing was printed).
seg1=$("$ultron" info --json var.ult | python3 -c 'import json,sys; print(json.load(sys.stdin)["segments"][1]["offset"] + 60)')
cp var.ult var_bad.ult && printf '\x55' | dd of=var_bad.ult bs=1 seek="$seg1" conv=notrunc 2> /dev/null
first1=$("$ultron" info --json var.ult | python3 -c 'import json,sys; print(json.load(sys.stdin)["segments"][1]["first_frame"])')
set +e; "$ultron" eval var var_bad.ult > bad_eval.out 2> bad_eval.err; rc=$?; set -e
[ "$rc" = 1 ] && grep -q "var_bad.ult: segment 1 at byte [0-9]*: checksum mismatch" bad_eval.err &&
  grep -q "^summary: $first1 frames" bad_eval.out || fail "eval of a damaged .ult: exit $rc: $(cat bad_eval.err), $(cat bad_eval.out)"
# The same without index and footer (the segments found by a walk): it stops there too.
ends=$("$ultron" info --json var.ult | python3 -c 'import json,sys; s=json.load(sys.stdin)["segments"][-1]; print(s["offset"] + s["size"])')
head -c "$ends" var_bad.ult > var_bad_open.ult
set +e; "$ultron" eval var var_bad_open.ult > bad_open.out 2> bad_open.err; rc=$?; set -e
[ "$rc" = 1 ] && grep -Eq "var_bad_open.ult: (segment 1 at byte [0-9]*: checksum mismatch|frames $first1 to [0-9]* are missing)" bad_open.err &&
  grep -q "^summary: $first1 frames" bad_open.out || fail "eval of a damaged .ult without footer: exit $rc: $(cat bad_open.err), $(cat bad_open.out)"
# A damaged chunk header there: the walk skips the segment, whose frames are then missing.
typeat=$("$ultron" info --json var.ult | python3 -c 'import json,sys; print(json.load(sys.stdin)["segments"][1]["offset"] + 5)')
head -c "$ends" var.ult > var_gap.ult && printf '\x7f' | dd of=var_gap.ult bs=1 seek="$typeat" conv=notrunc 2> /dev/null
set +e; "$ultron" eval var var_gap.ult > gap.out 2> gap.err; rc=$?; set -e
[ "$rc" = 1 ] && grep -q "var_gap.ult: frames $first1 to [0-9]* are missing (a damaged segment)" gap.err &&
  grep -q "^summary: $first1 frames" gap.out || fail "eval of a .ult missing a segment: exit $rc: $(cat gap.err), $(cat gap.out)"
# The same lines on stdout with `-`; stdout cannot carry both the log and the .ult.
"$ultron" encode -i var -o var_stdout.ult --log-decisions - -q > decisions_stdout.tsv
cmp -s var.ult var_stdout.ult && [ ! -e ./- ] || fail "--log-decisions - changed the .ult or wrote a file '-'"
diff <(cut -f1-5 decisions.tsv) <(cut -f1-5 decisions_stdout.tsv) > /dev/null || fail "--log-decisions -: $(cat decisions_stdout.tsv)"
set +e; "$ultron" encode -i var -o - --log-decisions - -q > /dev/null 2> both.err; rc=$?; set -e
[ "$rc" = 2 ] && [ "$(cat both.err)" = "ultron: --log-decisions - and -o - would both write to stdout" ] ||
  fail "--log-decisions - with -o -: exit $rc, $(cat both.err)"
# Other names of stdout too (QA: -o - --log-decisions /dev/stdout wrote a .ult that began with the log).
for pair in "- /dev/stdout" "/dev/stdout -" "/dev/stdout /proc/self/fd/1"; do
  set -- $pair
  set +e; "$ultron" encode -i var -o "$1" --log-decisions "$2" -q > both.out 2> both.err; rc=$?; set -e
  [ "$rc" = 2 ] && [ ! -s both.out ] && grep -q "are the same file" both.err || fail "-o $1 --log-decisions $2: exit $rc, $(cat both.err)"
done

# With --tolerance the same frames are tracked onto the key; the surface fit
# (default) and the pull (--fit-rounds 0) both decode to every frame.
"$ultron" synth --kind varying --frames 4 --detail 0.25 -o var4
for rounds in 2 0; do
  "$ultron" encode -i var4 -o "track$rounds.ult" --tolerance 0.002 --fit-rounds $rounds --log-decisions "track$rounds.tsv" -q
  grep -q $'\ttracked\t' "track$rounds.tsv" || fail "--fit-rounds $rounds tracked nothing: $(cat "track$rounds.tsv")"
  "$ultron" decode -i "track$rounds.ult" -o "track$rounds" 2> /dev/null
  [ "$(ls "track$rounds" | wc -l)" = 4 ] || fail "--fit-rounds $rounds decoded $(ls "track$rounds" | wc -l) frames"
done
cmp -s track2.ult track0.ult && fail "--fit-rounds made no difference"
# Tracked frames are coded along the surface by default; --tracked-lambda 0
# rounds them to their cells: other bytes, the same decisions, both decode.
"$ultron" encode -i var4 -o exact.ult --tolerance 0.002 --tracked-lambda 0 --log-decisions exact.tsv -q
cut -f1-3 exact.tsv | cmp -s - <(cut -f1-3 track2.tsv) || fail "--tracked-lambda 0 changed the decisions"
cmp -s exact.ult track2.ult && fail "--tracked-lambda made no difference"
"$ultron" decode -i exact.ult -o exact 2> /dev/null
[ "$(ls exact | wc -l)" = 4 ] || fail "--tracked-lambda 0 decoded $(ls exact | wc -l) frames"
set +e
"$ultron" encode -i var4 -o x.ult --tolerance 0.002 --tracked-lambda -1 2> lambda.err
code=$?
set -e
[ $code = 2 ] && grep -q "^ultron: --tracked-lambda" lambda.err || fail "--tracked-lambda -1: exit $code, $(cat lambda.err)"
set +e
"$ultron" encode -i var4 -o x.ult --tolerance 0.002 --fit-rounds 9 2> rounds.err
code=$?
set -e
[ $code = 2 ] && grep -q "^ultron: --fit-rounds: an integer from 0 to 8, not 9" rounds.err || fail "--fit-rounds 9: exit $code, $(cat rounds.err)"

# --key-error: key frames on fewer vertices (the log says how many), smaller,
# every frame decoded with the key's smaller vertex count. 0 keeps them whole;
# the default (auto) is half the tolerance.
"$ultron" encode -i var4 -o whole.ult --tolerance 0.002 --key-error 0 --log-decisions whole.tsv -q
grep -q 'simplified' whole.tsv && fail "--key-error 0 simplified a key: $(cat whole.tsv)"
"$ultron" decode -i whole.ult -o whole 2> /dev/null
"$ultron" encode -i var4 -o simple.ult --tolerance 0.002 --key-error 0.0005 --log-decisions simple.tsv -q
grep -q $'\tkey\tfirst frame; simplified to [0-9]* of [0-9]* vertices' simple.tsv || fail "--key-error log: $(cat simple.tsv)"
grep -q $'\ttracked\t' simple.tsv || fail "--key-error tracked nothing: $(cat simple.tsv)"
[ "$(stat -c %s simple.ult)" -lt "$(stat -c %s whole.ult)" ] || fail "--key-error made nothing smaller"
"$ultron" decode -i simple.ult -o simple 2> /dev/null
[ "$(ls simple | wc -l)" = 4 ] || fail "--key-error decoded $(ls simple | wc -l) frames"
vertices() { grep -a -m1 '^element vertex' "$1" | cut -d' ' -f3; }
[ "$(vertices simple/frame_00003.ply)" -lt "$(vertices whole/frame_00003.ply)" ] || fail "--key-error kept every vertex"
grep -q 'simplified' track2.tsv || fail "the default simplified no key: $(cat track2.tsv)"
"$ultron" encode -i var4 -o half.ult --tolerance 0.002 --key-error 0.001 -q
cmp -s half.ult track2.ult || fail "the default key error is not half the tolerance"
"$ultron" encode -i var4 -o auto.ult --tolerance 0.002 --key-error auto -q
cmp -s auto.ult track2.ult || fail "--key-error auto is not the default"
for bad in 0.9 -0.1 abc ' 0.01' 0x1p-10 1e-400 nan; do
  set +e
  "$ultron" encode -i var4 -o x.ult --tolerance 0.002 --key-error "$bad" 2> keyerr.err
  code=$?
  set -e
  [ $code = 2 ] && grep -q "^ultron: --key-error is auto or a distance" keyerr.err || fail "--key-error $bad: exit $code, $(cat keyerr.err)"
done
set +e
"$ultron" encode -i var4 -o x.ult --key-error 0.001 2> keyerr2.err
code=$?
set -e
[ $code = 2 ] && grep -q "key-error needs --tolerance" keyerr2.err || fail "--key-error without --tolerance: exit $code, $(cat keyerr2.err)"
# The other tracking options too, and an empty tolerance (an unset variable) is
# a mistake, not "no tracking" (QA).
for args in "--fit-rounds 3" "--tracked-lambda 5" "--color-tolerance 30dB"; do
  # shellcheck disable=SC2086
  set +e; "$ultron" encode -i var4 -o x.ult $args 2> track.err; code=$?; set -e
  [ $code = 2 ] && grep -q "^ultron: ${args% *} needs --tolerance" track.err || fail "$args without --tolerance: exit $code, $(cat track.err)"
done
for bad in "" 1 999dB; do
  set +e; "$ultron" encode -i var4 -o x.ult --tolerance "$bad" 2> track.err; code=$?; set -e
  [ $code = 2 ] && grep -q "^ultron: --tolerance: " track.err || fail "--tolerance '$bad': exit $code, $(cat track.err)"
done
for bad in "" 1 0 -0.1 999dB abc; do
  set +e; "$ultron" encode -i var4 -o x.ult --tolerance 0.002 --color-tolerance "$bad" 2> color.err; code=$?; set -e
  [ $code = 2 ] && grep -q "^ultron: --color-tolerance is auto, off, a colour RMS" color.err ||
    fail "--color-tolerance '$bad': exit $code, $(cat color.err)"
done
# Frames without colours: the colour term has nothing to measure.
for ct in off 0.01 20dB; do
  "$ultron" encode -i var4 -o "color_$ct.ult" --tolerance 0.002 --color-tolerance "$ct" -q
  cmp -s "color_$ct.ult" track2.ult || fail "--color-tolerance $ct changed frames without colours"
done

# eval measures colours when both sides carry them: a square whose red is 10
# higher everywhere is 10/sqrt(3) off in RMS over the three channels.
mkdir -p red_a red_b
square() {
  printf 'ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n'
  printf 'property uchar red\nproperty uchar green\nproperty uchar blue\nelement face 2\n'
  printf 'property list uchar int vertex_indices\nend_header\n'
  printf '0 0 0 %d 20 30\n1 0 0 %d 20 30\n1 1 0 %d 20 30\n0 1 0 %d 20 30\n' "$1" "$1" "$1" "$1"
  printf '3 0 1 2\n3 0 2 3\n'
}
square 100 > red_a/frame_00000.ply
square 110 > red_b/frame_00000.ply
"$ultron" eval red_a red_b --json > red.json
python3 -c "
import json, math; d = json.load(open('red.json'))
assert abs(d['summary']['color_rms'] - 10 / math.sqrt(3)) < 1e-9, d['summary']
assert abs(d['frames'][0]['color_psnr_db'] - 20 * math.log10(255 * math.sqrt(3) / 10)) < 1e-9, d['frames'][0]
assert d['frames'][0]['rms'] == 0, d['frames'][0]" || fail "eval colour: $(cat red.json)"
"$ultron" eval red_a red_b | grep -q 'colour PSNR mean' || fail "eval's table has no colour summary"
"$ultron" eval var4 var4 | grep -q 'colour' && fail "eval shows a colour term for frames without colours"

# Bad input: one line, non-zero exit, what came before is kept.
cp -r input badin && printf 'ply\nformat ascii 1.0\nelement vertex 1\nend_header\n' > badin/frame_00006.ply
if "$ultron" encode -i badin -o bad.ult --max-segment 5 -q 2> bad.err; then fail "encode accepted a malformed frame"; fi
[ "$(wc -l < bad.err)" = 1 ] || fail "not one line: $(cat bad.err)"
"$ultron" info bad.ult --json > bad.json
python3 -c "import json; d=json.load(open('bad.json')); assert d['frames'] == 6 and d['has_footer'], d"

# A run that fails before it has taken a frame leaves an existing output as it
# was (it used to be truncated first), and encode never writes over its input.
cp seq.ult keep.ult
expect_kept() {  # expected exit, what the one-line error says, encode arguments...
  local want=$1 says=$2; shift 2
  set +e; "$ultron" encode "$@" 2> kept.err; local rc=$?; set -e
  [ "$rc" = "$want" ] || fail "encode $*: exit $rc, not $want: $(cat kept.err)"
  grep -q "$says" kept.err || fail "encode $*: said $(cat kept.err)"
  cmp -s seq.ult keep.ult || fail "encode $*: keep.ult changed"
}
mkdir -p bad && echo garbage > bad/garbage.ply
expect_kept 1 "no such file" -i nonexistent/ -o keep.ult
expect_kept 1 "no file matches the pattern" -i 'nonexistent_%d.ply' -o keep.ult
expect_kept 2 "needs --tolerance" -i input -o keep.ult --key-error 0.001
expect_kept 1 "expected the PLY magic" -i bad/garbage.ply -o keep.ult
echo "an older log" > keep.tsv && cp keep.tsv keep0.tsv
expect_kept 1 "expected the PLY magic" -i bad/garbage.ply -o keep.ult --log-decisions keep.tsv
cmp -s keep.tsv keep0.tsv || fail "a run that failed on its first frame rewrote its --log-decisions file"
cp -r input own
expect_kept 2 "is one of the input frames" -i own -o own/frame_00003.ply
expect_kept 2 "is one of the input frames" -i 'own/frame_%05d.ply' -o own/frame_00000.ply
expect_kept 2 "is one of the input frames" -i own/frame_00001.ply -o own/frame_00001.ply
for f in input/*.ply; do cmp -s "$f" "own/$(basename "$f")" || fail "own/$(basename "$f") was written over"; done
set +e; "$ultron" encode -i nonexistent/ -o never.ult 2> /dev/null; set -e
[ ! -e never.ult ] || fail "a failed encode created never.ult"
"$ultron" encode -q -i input -o keep.ult --max-segment 6
cmp -s seq.ult keep.ult && fail "a good encode did not replace keep.ult"
"$ultron" verify keep.ult > /dev/null || fail "keep.ult after a good encode does not verify"

# Small promises of the README, each once: a pattern output makes its
# directory; --fps and --metadata are checked (exit 2); a selection past the
# end is an error, not an empty success; extract-key -o - writes stdout.
"$ultron" decode -i seq.ult -o 'patdir/f_%03d.obj' --frames 0:1 2> /dev/null
[ "$(ls patdir | tr '\n' ' ')" = "f_000.obj f_001.obj " ] || fail "pattern output wrote $(ls patdir 2>&1)"
set +e; "$ultron" decode -i seq.ult -o 'patdir/f_%03d.stl' 2> stl.err; rc=$?; set -e
[ "$rc" = 2 ] && grep -q "ends in .ply or .obj" stl.err || fail "a .stl pattern: exit $rc, $(cat stl.err)"
set +e; "$ultron" decode -i seq.ult -o one/f.ply 2> one.err; rc=$?; set -e
[ "$rc" = 2 ] && grep -q "one/f.ply: frames go to a directory or a pattern with %d (e.g. one/f_%05d.ply)" one.err &&
  [ ! -e one/f.ply ] || fail "-o one/f.ply: exit $rc, $(cat one.err)"
for fps in 0 -5 nan inf 1e-300 1e9 0x1e " 30" 30x; do
  set +e; "$ultron" encode -q -i input -o fps.ult --fps "$fps" 2> fps.err; rc=$?; set -e
  [ "$rc" = 2 ] && grep -q "frame rate from" fps.err || fail "--fps $fps: exit $rc, $(cat fps.err)"
done
# Integers are decimal: CLI11 alone read "010" as octal (--qp 010 coded at 8 bits) and took hex.
"$ultron" encode -q -i input -o qp10.ult --qp 10
"$ultron" encode -q -i input -o qp010.ult --qp 010
cmp -s qp10.ult qp010.ult || fail "--qp 010 did not encode as --qp 10"
for qp in 0x10 +10 10.0 " 10"; do
  set +e; "$ultron" encode -q -i input -o qp.ult --qp "$qp" 2> qp.err; rc=$?; set -e
  [ "$rc" = 2 ] && grep -q "an integer from 1 to 20, not" qp.err || fail "--qp $qp: exit $rc, $(cat qp.err)"
done
for metadata in '{bad' '5' '[1]'; do
  set +e; "$ultron" encode -q -i input -o meta.ult --metadata "$metadata" 2> meta.err; rc=$?; set -e
  [ "$rc" = 2 ] && grep -q "one JSON object" meta.err || fail "--metadata $metadata: exit $rc, $(cat meta.err)"
done
"$ultron" encode -q -i input -o meta.ult --metadata '{"source": "synth"}' || fail "a JSON object as --metadata refused"
# Nesting is bounded (QA: 5000 levels overflowed the stack of info --json).
deep() { python3 -c "import sys; n = int(sys.argv[1]); print('{\"a\":' + '[' * (n - 1) + ']' * (n - 1) + '}')" "$1"; }
"$ultron" encode -q -i input -o deep64.ult --metadata "$(deep 64)" || fail "--metadata of 64 levels refused"
"$ultron" info --json deep64.ult | python3 -c "import json, sys; m = json.load(sys.stdin)['metadata'][0]; assert 'a' in m, m" ||
  fail "info --json lost 64-level metadata"
set +e; "$ultron" encode -q -i input -o deep.ult --metadata "$(deep 65)" 2> deep.err; rc=$?; set -e
[ "$rc" = 2 ] && grep -q "^ultron: --metadata nests deeper than 64 levels$" deep.err || fail "--metadata of 65 levels: exit $rc, $(cat deep.err)"
set +e; "$ultron" decode -i seq.ult -o past --frames 60:70 2> past.err; rc=$?; set -e
[ "$rc" = 1 ] && [ "$(cat past.err)" = "ultron: --frames 60:70: no frame of seq.ult is selected" ] ||
  fail "--frames past the end: exit $rc, $(cat past.err)"
for option in --segments --frames; do  # an empty range is a mistake, not "all" (QA)
  set +e; "$ultron" decode -i seq.ult -o empty "$option" '' 2> empty.err; rc=$?; set -e
  [ "$rc" = 2 ] && grep -q "^ultron: $option: bad range '' (expected A:B, A: or A)" empty.err && [ ! -e empty ] ||
    fail "$option '': exit $rc, $(cat empty.err)"
done
"$ultron" extract-key seq.ult --segment 1 -o - > key_stdout.drc
cmp -s key.drc key_stdout.drc || fail "extract-key -o - differs from -o key.drc"
[ ! -e ./- ] || fail "extract-key -o - wrote a file named -"

# A bad command line is one line and exit 2; decode -q writes frames, says nothing.
set +e; "$ultron" bogus 2> cmd.err; rc=$?; set -e
[ "$rc" = 2 ] && [ "$(wc -l < cmd.err)" = 1 ] && grep -q "no command 'bogus'; the commands are synth, " cmd.err ||
  fail "ultron bogus: exit $rc, $(cat cmd.err)"
set +e; "$ultron" decode -i seq.ult -o quiet --no-such-option 2> cmd.err; rc=$?; set -e
[ "$rc" = 2 ] && [ "$(wc -l < cmd.err)" = 1 ] || fail "an unknown option: exit $rc, $(cat cmd.err)"
# An empty file name (an unset variable) is a bad command line too.
for cmd in "encode -i input -o" "encode -i input -o e.ult --log-decisions" "decode -i seq.ult -o" "info" "verify" \
  "cut seq.ult --segments 0:0 -o" "extract-key seq.ult --segment 0 -o" "synth -o" "eval input"; do
  set +e
  # shellcheck disable=SC2086
  "$ultron" $cmd "" 2> cmd.err
  rc=$?
  set -e
  [ "$rc" = 2 ] && [ "$(wc -l < cmd.err)" = 1 ] && grep -q ": an empty name " cmd.err ||
    fail "ultron $cmd '': exit $rc, $(cat cmd.err)"
done
"$ultron" decode -q -i seq.ult -o quiet 2> quiet.err
[ "$(ls quiet | wc -l)" = 12 ] && [ ! -s quiet.err ] || fail "decode -q: $(ls quiet | wc -l) frames, said $(cat quiet.err)"

# Live inputs replace the output at once (a follower sees the new stream
# begin before any frame); decode --follow waits for a file not there yet;
# on a pipe, --idle-timeout bounds the wait for another stream after a footer.
mkfifo live.fifo
exec 3<> live.fifo  # a writer held open, so that the encoder's open does not wait for one
"$ultron" encode -q -i - -o live_now.ult < live.fifo 3>&- &
encoder=$!
for _ in $(seq 100); do [ -s live_now.ult ] && break; sleep 0.1; done
[ -s live_now.ult ] || fail "encode -i - did not create its output before the first frame"
"$ultron" synth --kind constant --frames 3 --detail 0.2 -o - 2> /dev/null >&3
exec 3>&-
wait $encoder || fail "encode from the fifo failed"
"$ultron" info live_now.ult --json | python3 -c "import json,sys; d=json.load(sys.stdin); assert d['frames'] == 3 and d['has_footer'], d" ||
  fail "live_now.ult is not the 3 frames"
"$ultron" decode --follow -i appears.ult -o appears --idle-timeout 20 2> /dev/null 3>&- &
follower=$!
sleep 0.5
cp seq.ult appears.tmp && mv appears.tmp appears.ult
wait $follower || fail "decode --follow of a file that appeared later failed"
[ "$(ls appears | wc -l)" = 12 ] || fail "decode --follow of a late file wrote $(ls appears | wc -l) frames"
# --follow ends once the selection is written, footer or not (QA: --follow
# --frames 0:2 of a file whose writer had stopped waited for good).
head -c $(( $(stat -c %s seq.ult) - 32 )) seq.ult > unclosed.ult
timeout 20 "$ultron" decode -q --follow -i unclosed.ult --frames 0:2 -o sel_frames ||
  fail "decode --follow --frames 0:2 of an unclosed file did not end once it was written"
[ "$(ls sel_frames)" = "$(printf 'frame_%05d.ply\n' 0 1 2)" ] || fail "decode --follow --frames 0:2 wrote $(ls sel_frames)"
timeout 20 "$ultron" decode -q --follow -i unclosed.ult --segments 0:0 -o sel_segments ||
  fail "decode --follow --segments 0:0 of an unclosed file did not end once it was written"
seg0=$("$ultron" info seq.ult --json | python3 -c "import json, sys; print(json.load(sys.stdin)['segments'][0]['frames'])")
[ "$(ls sel_segments | wc -l)" = "$seg0" ] || fail "decode --follow --segments 0:0 wrote $(ls sel_segments | wc -l) frames, segment 0 has $seg0"
cmp -s sel_frames/frame_00000.ply sel_segments/frame_00000.ply || fail "the two selections decoded frame 0 differently"
mkfifo idle.fifo
exec 4<> idle.fifo  # held open past the footer, as a producer that has not gone away
cat seq.ult >&4
timeout 20 "$ultron" decode -q -i - -o idle --idle-timeout 1 < idle.fifo 4>&- ||
  fail "decode -i - --idle-timeout 1 did not stop after the footer"
exec 4>&-
[ "$(ls idle | wc -l)" = 12 ] || fail "decode -i - --idle-timeout wrote $(ls idle | wc -l) frames"

# Network errors say what failed, once: no frame before the first byte, no
# stale errno after a resolver's or libuv's own message.
set +e; "$ultron" encode -q -i tcp-connect://127.0.0.1:1 -o net.ult 2> net.err; rc=$?; set -e
[ "$rc" = 1 ] && [ "$(cat net.err)" = "ultron: tcp-connect://127.0.0.1:1: cannot connect: connection refused" ] ||
  fail "tcp-connect to a closed port: exit $rc, $(cat net.err)"
set +e; "$ultron" decode -q -i http://127.0.0.1:1/x.ult -o net 2> net.err; rc=$?; set -e
[ "$rc" = 1 ] && [ "$(cat net.err)" = "ultron: cannot connect to 127.0.0.1:1: Connection refused" ] ||
  fail "decode of an http URL nothing serves: exit $rc, $(cat net.err)"
# A consumer that goes away: the output's error, not the frame being encoded.
python3 -c "
import socket
s = socket.socket(); s.bind(('127.0.0.1', 0)); s.listen(1)
open('consumer.port', 'w').write(str(s.getsockname()[1])); c, _ = s.accept(); c.recv(64); c.close()" &
consumer=$!
for _ in $(seq 100); do [ -s consumer.port ] && break; sleep 0.05; done
# (The frames after the first come half a second later, long after the
# consumer has gone, so that the writes fail whatever the machine's load.)
set +e
(cat input/frame_00000.ply; sleep 0.5; cat input/frame_0000[1-5].ply) |
  "$ultron" encode -q -i - -o "tcp://127.0.0.1:$(cat consumer.port)" --max-segment 1 2> net.err
rc=$?; set -e
wait $consumer || true
[ "$rc" = 1 ] && [ "$(wc -l < net.err)" = 1 ] && grep -q "^ultron: cannot write tcp://127.0.0.1:[0-9]* (" net.err ||
  fail "a consumer that went away: exit $rc, $(cat net.err)"
set +e; "$ultron" encode -q -i tcp-connect://999.0.0.1:17011 -o net.ult 2> net.err; rc=$?; set -e
[ "$rc" = 1 ] && grep -q "^ultron: tcp-connect://999.0.0.1:17011: cannot resolve 999.0.0.1: [^(]*$" net.err ||
  fail "tcp-connect to a bad address: exit $rc, $(cat net.err)"

# A second QA pass, each once: a first frame that fails only in its coding, a
# nan option and a refused tcp-connect leave an existing output as it was;
# --log-decisions may not name an input frame or the output; extract-key may
# not write over its input; a failed cut keeps the file it would replace, and
# a damaged file is not cut; --follow on a pipe ends with it; output
# directories are made with their parents; nan and negative numbers are
# command-line errors; a mesh the metric cannot take is bad data (exit 1).
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 0 0\n' > bad/degenerate.ply
cp seq.ult keep.ult
expect_kept 1 "bad/degenerate.ply: frame 0: key frame has no non-degenerate triangle" -q -i bad/degenerate.ply -o keep.ult
expect_kept 2 "tracked-lambda: a number from 0 to" -q -i input -o keep.ult --tracked-lambda nan
expect_kept 1 "cannot connect: connection refused" -q -i tcp-connect://127.0.0.1:1 -o keep.ult
expect_kept 2 "log-decisions own/frame_00002.ply is one of the input frames" -q -i own -o keep.ult --log-decisions own/frame_00002.ply
expect_kept 2 "log-decisions keep.ult and -o keep.ult are the same file" -q -i own -o keep.ult --log-decisions keep.ult
for f in input/*.ply; do cmp -s "$f" "own/$(basename "$f")" || fail "own/$(basename "$f") was written over by a log"; done
expect_code() {  # expected exit, what the one-line error says, command...
  local want=$1 says=$2; shift 2
  set +e; timeout 20 "$@" > /dev/null 2> code.err; local rc=$?; set -e
  [ "$rc" = "$want" ] && [ "$(wc -l < code.err)" = 1 ] && grep -q -- "$says" code.err ||
    fail "$*: exit $rc (want $want): $(cat code.err)"
}
expect_code 2 "must not be the input file" "$ultron" extract-key keep.ult --segment 0 -o keep.ult
# --follow of a directory or a device: the one line the file path gives, not a failed read's three (QA).
mkdir -p adir
expect_code 2 "adir is not a regular file" "$ultron" decode --follow -i adir -o never
expect_code 2 "/dev/null is not a regular file" "$ultron" decode --follow -i /dev/null -o never --idle-timeout 1
# Dropping frames is for live inputs; files wait (QA: frames of a directory dropped, exit 0),
# stdin redirected from one too (review).
expect_code 2 "on-overflow drop is for live inputs" "$ultron" encode -q -i input -o never.ult --on-overflow drop
cat input/frame_00000.ply input/frame_00001.ply > two.plys
set +e; "$ultron" encode -q -i - -o never.ult --on-overflow drop < two.plys 2> drop.err; rc=$?; set -e
[ "$rc" = 2 ] && grep -q "on-overflow drop is for live inputs" drop.err || fail "drop with stdin from a file: exit $rc, $(cat drop.err)"
# A FIFO without a writer: refused at once, not waited on by open (QA: info, verify, cut, extract-key hung).
mkfifo a.fifo
expect_code 2 "a.fifo is not a regular file" "$ultron" info a.fifo
expect_code 2 "a.fifo is not a regular file" "$ultron" verify a.fifo
expect_code 2 "a.fifo is not a regular file" "$ultron" verify --repair a.fifo
expect_code 2 "^ultron: a.fifo is not a regular file$" "$ultron" cut a.fifo --segments 0 -o never.ult
expect_code 2 "a.fifo is not a regular file" "$ultron" extract-key a.fifo --segment 0 -o never.drc
expect_code 2 "adir: is a directory; -o names the .drc file to write" "$ultron" extract-key seq.ult --segment 0 -o adir
expect_code 2 "a.fifo: not a regular file" "$ultron" eval a.fifo a.fifo
# A directory named like a frame in an input directory is not a frame (QA: the encode stopped at it, exit 2).
mkdir -p withdir/zz.ply && cp input/frame_00000.ply input/frame_00001.ply withdir/
"$ultron" encode -q -i withdir -o withdir.ult || fail "a directory named zz.ply stopped the encode"
# Anything else named like a frame is read, and fails as such: a FIFO without waiting on it (review).
mkdir -p withfifo && cp input/frame_00000.ply withfifo/ && mkfifo withfifo/frame_00001.ply
expect_code 1 "withfifo/frame_00001.ply: not a regular file" "$ultron" encode -q -i withfifo -o withfifo.ult
[ "$("$ultron" info --json withdir.ult | python3 -c 'import json,sys; print(sum(s["frames"] for s in json.load(sys.stdin)["segments"]))')" = 2 ] ||
  fail "withdir.ult does not hold the two frames"
cmp -s seq.ult keep.ult || fail "extract-key -o its input changed it"
python3 -c "
b = bytearray(open('seq.ult', 'rb').read()); b[-200] ^= 1; open('late_damage.ult', 'wb').write(b)"
expect_code 1 "checksum mismatch" "$ultron" cut late_damage.ult --segments 0: -o keep.ult
cmp -s seq.ult keep.ult || fail "a failed cut changed the file it would have replaced"
ls keep.ult.cut-* > /dev/null 2>&1 && fail "a failed cut left its partial file"
chmod 600 keep.ult
"$ultron" cut seq.ult --segments 1: -o keep.ult 2> /dev/null
[ "$(stat -c %a keep.ult)" = 600 ] || fail "a cut onto a 0600 file made it $(stat -c %a keep.ult)"
"$ultron" verify keep.ult > /dev/null || fail "the cut onto keep.ult does not verify"
"$ultron" cut seq.ult --segments 1: -o /dev/null 2> /dev/null || fail "a cut to /dev/null failed"
[ -c /dev/null ] || fail "a cut replaced /dev/null"
cp seq.ult keep.ult
last_segment=$("$ultron" info seq.ult --json | python3 -c "import json,sys; print(json.load(sys.stdin)['segments'][-1]['offset'])")
python3 -c "
b = bytearray(open('seq.ult', 'rb').read()); b[$last_segment] ^= 1; open('bad_header.ult', 'wb').write(b)"
expect_code 1 "the index says a segment of" "$ultron" cut bad_header.ult --segments 0: -o bh.ult
[ ! -e bh.ult ] || fail "a damaged file was cut"
head -c 1500 seq.ult | expect_code 1 "the stream ends inside a chunk" "$ultron" decode -q -i - -o piped_follow --follow
"$ultron" decode -q -i seq.ult -o deep/er/dir
"$ultron" decode -q -i seq.ult -o 'deep2/er/f_%03d.obj'
[ "$(ls deep/er/dir | wc -l)" = 12 ] && [ "$(ls deep2/er | wc -l)" = 12 ] || fail "nested output directories: $(ls -R deep deep2)"
expect_code 2 "are the same file" "$ultron" encode -q -i input -o fresh.ult --log-decisions ./fresh.ult
expect_code 1 "https is not supported; use http://" "$ultron" decode -q -i https://127.0.0.1:1/x.ult -o never
[ ! -e fresh.ult ] || fail "a refused log made fresh.ult"
expect_code 2 "max-segment seconds must be at most 86400" "$ultron" encode -q -i input -o never.ult --max-segment 1e30s
expect_code 2 "from-segment: an integer from 0 to" "$ultron" decode -i seq.ult -o neg --from-segment -1
expect_code 2 "segment: an integer from 0 to" "$ultron" extract-key seq.ult --segment -1 -o neg.drc
expect_code 2 "samples-per-triangle: a number from 0 to 64, not nan" "$ultron" eval input out --samples-per-triangle nan
expect_code 1 "frame 0 not measured: test: mesh has no non-degenerate triangle" "$ultron" eval input/frame_00000.ply bad/degenerate.ply
# A frame the metric cannot take is left out, the others measured (QA: no table at all).
mkdir -p withflat && cp input/frame_00000.ply withflat/f0.ply && cp bad/degenerate.ply withflat/f1.ply &&
  cp input/frame_00002.ply withflat/f2.ply
set +e; "$ultron" eval withflat withflat > flat.out 2> flat.err; rc=$?; set -e
[ "$rc" = 1 ] && grep -q "^ultron: frame 1 not measured: reference: mesh has no non-degenerate triangle$" flat.err &&
  [ "$(awk '$1 ~ /^[0-9]+$/ {print $1}' flat.out | tr '\n' ' ')" = "0 2 " ] && grep -q "^summary: 2 frames" flat.out ||
  fail "eval with an unmeasurable frame: exit $rc, $(cat flat.err), $(cat flat.out)"

echo PASS
