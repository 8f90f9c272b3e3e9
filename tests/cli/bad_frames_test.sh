#!/usr/bin/env bash
# The encoder's bad-input matrix, as a user meets it: a bad frame in the
# middle of an encode (NaN/Inf, an index out of range, negative or huge
# counts, a face list that lies, an empty frame, ...) and streams on a pipe
# that go wrong (a producer that dies mid-frame, garbage between frames,
# zero-length writes, SIGTERM). Each case: the exact one-line message, exit
# 1, and a closed file holding every frame before the bad one.
#   bad_frames_test.sh ULTRON WORK_DIR
set -euo pipefail
ultron=$1 work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

# expect_file NAME FRAMES: NAME.ult must be a closed file (valid index and
# footer) of FRAMES frames that verifies. Its `ultron info --json` is kept;
# one python3 at the end checks them all (python starts slowly on some machines).
expect_file() {
  "$ultron" info "$1.ult" --json > "$1.json" || fail "$1: ultron info failed"
  "$ultron" verify "$1.ult" > /dev/null || fail "$1: the file does not verify"
  echo "$1 $2" >> expected_files.txt
}

# expect_failure NAME WANT_MESSAGE WANT_FRAMES CMD...: CMD (an encode to NAME.ult)
# exits 1 with exactly one stderr line, WANT_MESSAGE, and leaves a closed
# NAME.ult of WANT_FRAMES frames.
expect_failure() {
  local name=$1 want=$2 frames=$3
  shift 3
  local rc=0
  "$@" 2> "$name.err" || rc=$?
  [ "$rc" = 1 ] || fail "$name: exit $rc, want 1 ($(cat "$name.err"))"
  [ "$(wc -l < "$name.err")" = 1 ] || fail "$name: not one line: $(cat "$name.err")"
  [ "$(cat "$name.err")" = "$want" ] || fail "$name: message '$(cat "$name.err")', want '$want'"
  expect_file "$name" "$frames"
}

"$ultron" synth --kind constant --frames 6 --detail 0.05 --ascii -o good 2> /dev/null

# Bytes of the input quoted in a message are escaped (QA: a PLY starting with
# terminal escapes cleared the terminal and retitled it).
printf '\033[2J\033]0;pwned\007ok\n' > escapes.ply
rc=0; "$ultron" encode -i escapes.ply -o escapes.ult 2> escapes.err || rc=$?
[ "$rc" = 1 ] && [ "$(cat escapes.err)" = "ultron: escapes.ply: byte 17: expected the PLY magic 'ply', found '\x1b[2J\x1b]0;pwned\x07ok'" ] ||
  fail "escapes: exit $rc, $(cat -v escapes.err)"
# A closed stdin ends at once (QA: the stop signal's pipe took fd 0, and both
# waited on it for good).
for cmd in "encode -i - -o closed.ult" "decode -i - -o closed"; do
  rc=0
  # shellcheck disable=SC2086
  timeout 60 "$ultron" $cmd 0<&- 2> closed.err || rc=$?
  [ "$rc" = 1 ] && [ "$(wc -l < closed.err)" -le 2 ] || fail "$cmd with stdin closed: exit $rc, $(cat closed.err)"
done
header='ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n'

# A bad frame 4 (0-based) in a directory of frames: segments of 2, so frames
# 0-3 are two segments already written when frame 4 is read.
bad_frame() {  # bad_frame NAME CONTENT(printf format) MESSAGE_AFTER_NAME [EXTENSION]
  local name=$1 content=$2 message=$3 ext=${4:-ply}
  rm -rf "in_$name" && cp -r good "in_$name"
  rm "in_$name/frame_00004.ply"
  printf "$content" > "in_$name/frame_00004.$ext"
  expect_failure "$name" "ultron: in_$name/frame_00004.$ext: $message" 4 \
    "$ultron" encode -i "in_$name" -o "$name.ult" --max-segment 2 -q
}
bad_frame nan "${header}0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n" "byte 167: vertex 1 has a non-finite coordinate (NaN, infinite or past float's 3.4e38)"
bad_frame inf "${header}0 0 0\n1 0 -inf\n0 1 0\n3 0 1 2\n" "byte 168: vertex 1 has a non-finite coordinate (NaN, infinite or past float's 3.4e38)"
bad_frame float_overflow "${header}0 0 0\n1 1e39 0\n0 1 0\n3 0 1 2\n" "byte 168: vertex 1 has a non-finite coordinate (NaN, infinite or past float's 3.4e38)"
bad_frame index_out_of_range "${header}0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n" "byte 179: face 0 index 3 out of range (3 vertices)"
bad_frame negative_index "${header}0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n" "byte 180: face 0 index -1 out of range (3 vertices)"
bad_frame negative_count "ply\nformat ascii 1.0\nelement vertex -3\nproperty float x\n" \
  "byte 39: negative count for element 'vertex'"
bad_frame huge_vertex_count "ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty float x\n" \
  "byte 48: vertex count 99999999999 exceeds the limit 67108864"
bad_frame huge_face_count "ply\nformat ascii 1.0\nelement vertex 3\nelement face 4000000000\n" \
  "byte 62: face count 4000000000 exceeds the limit 134217728"
bad_frame face_count_lies "${header/face 1/face 5}0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n" \
  "byte 188: stream ended inside face data"
bad_frame corner_count_lies "${header}0 0 0\n1 0 0\n0 1 0\n200 0 1 2\n" "byte 182: stream ended inside face data"
bad_frame huge_corner_count "${header/uchar/ushort}0 0 0\n1 0 0\n0 1 0\n5000 0 1 2\n" "byte 177: face 0 has 5000 corners (limit 4096)"
bad_frame corner_count_not_uchar "${header}0 0 0\n1 0 0\n0 1 0\n5000 0 1 2\n" \
  "byte 172: number 5000 in face data does not fit its type"
empty=${header/vertex 3/vertex 0}
bad_frame empty_frame "${empty/face 1/face 0}" "byte 154: PLY has no vertices"
bad_frame no_faces "${header/face 1/face 0}0 0 0\n1 0 0\n0 1 0\n" "byte 171: PLY has no triangles"
bad_frame zero_bytes "" "empty file"
bad_frame nan_normal "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0 nan 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n" \
  "frame 4: vertex 0 has a non-finite normal"
bad_frame obj_index "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n" "line 4: position index 4 out of range (3 defined)" obj
bad_frame obj_nan "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n" "line 2: non-finite coordinate (NaN, infinite or past float's 3.4e38)" obj
# A binary frame whose face list lies: 1000 faces announced, one present.
python3 - << 'PY'
import struct
h = (b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
     b"element face 1000\nproperty list uchar int vertex_indices\nend_header\n")
open("binary_lies.ply", "wb").write(h + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<B3i", 3, 0, 1, 2))
PY
rm -rf in_binary_lies && cp -r good in_binary_lies && cp binary_lies.ply in_binary_lies/frame_00004.ply
expect_failure binary_lies "ultron: in_binary_lies/frame_00004.ply: byte 221: stream ended inside face data" 4 \
  "$ultron" encode -i in_binary_lies -o binary_lies.ult --max-segment 2 -q

# The same bad frame in a stream on stdin: the message names the frame and its byte in the stream.
size4=$(cat good/frame_0000[0-3].ply | wc -c)
(cat good/frame_0000[0-3].ply; printf "${header}0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n") > bad_stream.ply
expect_failure stdin_nan "ultron: stdin frame 4: byte $((size4 + 167)): vertex 1 has a non-finite coordinate (NaN, infinite or past float's 3.4e38)" 4 \
  bash -c "'$ultron' encode -i - -o stdin_nan.ult --max-segment 2 -q < bad_stream.ply"

# Streams on a pipe.
"$ultron" synth --kind constant --frames 5 --detail 0.05 -o frames 2> /dev/null
cat frames/*.ply > stream.ply
size3=$(cat frames/frame_0000[0-2].ply | wc -c)
size2=$(cat frames/frame_0000[0-1].ply | wc -c)
# A producer that dies (SIGKILL) in the middle of frame 3, two bytes into the
# float after 100 vertices: frames 0-2 are kept, and the message names the
# byte where that float starts.
body3=$(python3 -c "print(open('frames/frame_00003.ply', 'rb').read().index(b'end_header\\n') + 11)")
at=$((size3 + body3 + 1200))
cut=$((at + 2))
expect_failure died_mid_frame "ultron: stdin frame 3: byte $at: stream ended inside vertex data" 3 \
  bash -c "python3 -c \"
import os, signal
data = open('stream.ply', 'rb').read()
os.write(1, data[:$cut])
os.kill(os.getpid(), signal.SIGKILL)
\" | '$ultron' encode -i - -o died_mid_frame.ult --max-segment 2 -q"
# Garbage between frames 1 and 2: frames 0-1 are kept; the message names the
# end of the line that should have been the magic.
(cat frames/frame_0000[0-1].ply; printf 'garbage!'; cat frames/frame_0000[2-4].ply) > garbage.ply
expect_failure garbage "ultron: stdin frame 2: byte $((size2 + 12)): expected the PLY magic 'ply', found 'garbage!ply'" 2 \
  bash -c "'$ultron' encode -i - -o garbage.ult --max-segment 2 -q < garbage.ply"
# An empty stream: no frames, still a closed (empty) file (a live input's
# output is replaced at once, for viewers following it).
expect_failure empty_stream "ultron: no frames in the input" 0 bash -c "'$ultron' encode -i - -o empty_stream.ult -q < /dev/null"

# Zero-length and tiny writes, with pauses, and whitespace between ascii
# frames: every frame, exactly the frames of the same files encoded from disk.
"$ultron" encode -i frames -o from_files.ult --max-segment 2 -q
"$ultron" decode -i from_files.ult -o from_files_out 2> /dev/null
python3 -c "
import os, random, time
data = open('stream.ply', 'rb').read()
r = random.Random(7)
i = 0
while i < len(data):
    os.write(1, b'')
    n = r.choice([0, 1, 1, 2, 7, 100, 4096])
    os.write(1, data[i:i + n])
    i += n
    if r.random() < 0.005:
        time.sleep(0.002)
" | "$ultron" encode -i - -o trickle.ult --max-segment 2 -q || fail "trickled stream: exit $?"
expect_file trickle 5
"$ultron" decode -i trickle.ult -o trickle_out 2> /dev/null
for f in from_files_out/*.ply; do cmp -s "$f" "trickle_out/$(basename "$f")" || fail "trickled frame $(basename "$f") differs"; done
"$ultron" synth --kind constant --frames 3 --detail 0.05 --ascii -o ascii_frames 2> /dev/null
(for f in ascii_frames/*.ply; do cat "$f"; printf '\n \t\r\n'; done) | "$ultron" encode -i - -o spaced.ult -q ||
  fail "whitespace between frames: exit $?"
expect_file spaced 3
# A producer that dies between frames: a clean end, exit 0, every frame.
set +e
python3 -c "
import os, signal
os.write(1, open('stream.ply', 'rb').read()[:$size3])
os.kill(os.getpid(), signal.SIGKILL)
" | "$ultron" encode -i - -o died_between.ult --max-segment 2 -q
status=("${PIPESTATUS[@]}")
set -e
[ "${status[0]}" = 137 ] || fail "the producer was not killed: ${status[*]}"
[ "${status[1]}" = 0 ] || fail "producer dead between frames: encoder exit ${status[1]}"
expect_file died_between 3

# SIGTERM to the encoder of a live stream: it closes the open segment and the
# index; every frame it read is in the file.
mkfifo live.fifo
"$ultron" synth --kind constant --frames 600 --detail 0.05 -o - --realtime --fps 50 > live.fifo 2> /dev/null &
producer=$!
"$ultron" encode -i - -o live.ult --max-segment 10 --log-decisions live.tsv < live.fifo 2> live.err &
encoder=$!
# Signalled once 20 frames are in (the log's header and 20 lines), however
# slowly a loaded machine gets there.
for _ in $(seq 1200); do [ "$(cat live.tsv 2> /dev/null | wc -l)" -ge 21 ] && break; sleep 0.05; done
kill -TERM "$encoder"
rc=0
wait "$encoder" || rc=$?
kill "$producer" 2> /dev/null || true
wait "$producer" 2> /dev/null || true
[ "$rc" = 0 ] || fail "SIGTERM: encoder exit $rc: $(cat live.err)"
grep -q "(stopped by signal)$" live.err || fail "SIGTERM: $(cat live.err)"
read_frames=$(($(wc -l < live.tsv) - 1))
[ "$read_frames" -ge 20 ] || fail "SIGTERM: only $read_frames frames read in 60 s"
expect_file live "$read_frames"

python3 - << 'PY' || fail "a file does not hold what it should"
import json
bad = 0
for line in open("expected_files.txt"):
    name, frames = line.split()
    d = json.load(open(name + ".json"))
    if d["frames"] != int(frames) or not d["has_footer"] or d["problems"]:
        print("FAIL: %s.ult holds %d frames (footer %s, problems %s), want %s frames, closed" %
              (name, d["frames"], d["has_footer"], d["problems"], frames))
        bad += 1
    # Frames follow on from 0 in segments of at most 2 (10 for the live stream).
    first = 0
    for s in d["segments"]:
        bad += s["first_frame"] != first or not s["ok"]
        first += s["frames"]
print("%d files checked" % sum(1 for _ in open("expected_files.txt")))
raise SystemExit(1 if bad else 0)
PY
echo PASS
