#!/usr/bin/env bash
# The .ult bad-input matrix at the command line: what `ultron decode`, `info`
# and `verify` say and do on a damaged file made by the real encoder. The
# library-level matrix (every truncation, every flipped byte, lying lengths
# and counts, splices, repair) is in tests/container/; this pins what a user
# sees: the exact message, the exit code, and that decode writes every frame
# the damage did not touch, identical to the frames of the intact file.
#   bad_ult_test.sh ULTRON ULT_CHECKSUM WORK_DIR
# ULT_CHECKSUM (tests/cli/ult_checksum.cpp) rewrites a chunk's checksum, so a
# forged field reaches the check behind the checksum.
set -euo pipefail
ultron=$1 checksum=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"

"$ultron" synth --kind constant --frames 8 --detail 0.05 -o input 2> /dev/null
"$ultron" encode -i input -o a.ult --max-segment 3 -q --metadata '{"k":1}'
"$ultron" decode -i a.ult -o intact 2> /dev/null

python3 - "$ultron" "$checksum" << 'PY'
import os, shutil, struct, subprocess, sys

ultron, checksum = sys.argv[1], sys.argv[2]
a = open("a.ult", "rb").read()
failures = []

def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what, file=sys.stderr)

# The chunk layout: (offset, total size, type).
chunks, at = [], 8
while at + 8 <= len(a):
    length = int.from_bytes(a[at:at + 4], "little")
    chunks.append((at, 16 + length, a[at + 4:at + 8].decode()))
    at += 16 + length
kinds = [k for _, _, k in chunks]
assert kinds == ["SHDR", "meta", "SEGM", "SEGM", "SEGM", "sidx", "foot"], kinds
segs = [(o, s) for o, s, k in chunks if k == "SEGM"]
seg_frames = [3, 3, 2]
first_frame = [0, 3, 6]
shdr, meta, sidx, foot = chunks[0], chunks[1], chunks[5], chunks[6]

def run(*args, stdin=None):
    r = subprocess.run([ultron, *args], stdin=stdin, capture_output=True, text=True)
    return r.returncode, r.stdout.splitlines(), r.stderr.splitlines()

def decode(name, via_stdin=False):
    """exit code, stderr lines, frames written (all checked against the intact decode)."""
    shutil.rmtree("out", ignore_errors=True)
    if via_stdin:
        with open(name, "rb") as f:
            rc, _, err = run("decode", "-i", "-", "-o", "out", stdin=f)
    else:
        rc, _, err = run("decode", "-i", name, "-o", "out")
    written = sorted(os.listdir("out")) if os.path.isdir("out") else []
    for f in written:
        check(open("out/" + f, "rb").read() == open("intact/" + f, "rb").read(), f"{name}: decoded {f} differs from the intact file's")
    return rc, err, written

def frames(*segments):
    return ["frame_%05d.ply" % (first_frame[s] + i) for s in segments for i in range(seg_frames[s])]

def expect(name, rc, err, want_rc, want_err, what):
    check(rc == want_rc, f"{name} {what}: exit {rc}, want {want_rc} ({err})")
    check(err == want_err, f"{name} {what}: stderr {err}, want {want_err}")

def write(name, data, rechecksum=()):
    open(name, "wb").write(data)
    if rechecksum:
        subprocess.run([checksum, name, *map(str, rechecksum)], check=True)

# 1. Truncations: at and around every chunk boundary and field, and every 23rd byte.
cuts = set(range(0, len(a) + 1, 23))
for o, s, _ in chunks:
    for d in (-1, 0, 1, 7, 8, 15, 16, 17, 40):
        if 0 <= o + d <= len(a):
            cuts.add(o + d)
cuts |= {0, 1, 7, len(a) - 1, len(a)}
boundaries = {o for o, _, _ in chunks} | {len(a)}
labels = {"meta": "metadata", "sidx": "index", "foot": "footer"}
for cut in sorted(cuts):
    name = "cut_%05d.ult" % cut
    write(name, a[:cut])
    rc, err, written = decode(name)
    complete = [i for i, (o, s) in enumerate(segs) if o + s <= cut]
    check(written == frames(*complete), f"{name}: wrote {len(written)} frames, want those of segments {complete}")
    if cut < 8:
        want = (1, [f"ultron: {name}: the file has {cut} bytes, fewer than the 8-byte .ult signature"])
    elif cut < 16:
        want = (1, [f"ultron: {name}: stream header at byte 8: incomplete (the file ends at byte {cut})"])
    elif cut < shdr[0] + shdr[1]:
        want = (1, [f"ultron: {name}: stream header at byte 8: incomplete ({cut - 8} of {shdr[1]} bytes)"])
    elif cut == len(a):
        want = (0, [f"ultron decode: wrote {len(written)} frames to out"])
    elif cut in boundaries:
        # Cut between chunks: every complete segment, and the missing footer said.
        want = (1, [f"ultron: {name}: no footer: the stream was not closed (its writer crashed, stopped or is still "
                    "writing, or it was cut between chunks); the frames of its complete segments were written",
                    f"ultron decode: wrote {len(written)} frames to out"])
    else:
        o, s, k = next(c for c in chunks if c[0] < cut < c[0] + c[1])
        if cut - o < 8:
            what = f"chunk at byte {o}: incomplete chunk header ({cut - o} bytes)"
        else:
            label = labels.get(k) or (f"segment {segs.index((o, s))} at byte {o}" if cut - o >= 16 else f"segment at byte {o}")
            if k in labels:
                label += f" at byte {o}"
            what = f"{label}: incomplete chunk ({cut - o} of {s} bytes)"
        want = (1, [f"ultron: {name}: {what}; the file ends at byte {cut}",
                    f"ultron decode: wrote {len(written)} frames to out"])
    expect(name, rc, err, *want, "decode")
    if cut in boundaries or cut - 1 in boundaries:
        # verify: every truncation is a problem (no footer); info reads what there is.
        rc, out, err = run("verify", name)
        check(rc == (0 if cut == len(a) else 1), f"{name}: verify exit {rc}")
        rc, out, err = run("info", name)
        check(rc == (0 if cut >= shdr[0] + shdr[1] else 1), f"{name}: info exit {rc}: {err}")
    os.remove(name)

# 2. A flipped bit in each chunk type.
def flipped(chunk, delta):
    b = bytearray(a)
    b[chunk[0] + 8 + delta] ^= 0x04
    return bytes(b)
s1 = segs[1][0]
cases = {
    "flip_shdr": (flipped(shdr, 10), (1, ["ultron: flip_shdr.ult: stream header at byte 8: checksum mismatch"]), [],
                  (1, [], ["ultron: flip_shdr.ult: stream header at byte 8: checksum mismatch"])),
    "flip_meta": (flipped(meta, 2),
                  (1, [f"ultron: flip_meta.ult: metadata at byte {meta[0]}: checksum mismatch; "
                       f"bytes {meta[0]}-{meta[0] + meta[1] - 1} skipped", "ultron decode: wrote 8 frames to out"]),
                  frames(0, 1, 2),
                  (1, [f"flip_meta.ult: metadata at byte {meta[0]}: checksum mismatch; bytes {meta[0]}-{meta[0] + meta[1] - 1} skipped"], [])),
    "flip_segm": (flipped(segs[1], 100),
                  (1, [f"ultron: flip_segm.ult: segment 1 at byte {s1}: checksum mismatch", "ultron decode: wrote 5 frames to out"]),
                  frames(0, 2),
                  (1, [f"flip_segm.ult: segment 1 at byte {s1}: checksum mismatch; bytes {s1}-{s1 + segs[1][1] - 1} skipped"], [])),
    "flip_sidx": (flipped(sidx, 20),
                  (1, [f"ultron: flip_sidx.ult: index at byte {sidx[0]}: checksum mismatch; bytes {sidx[0]}-{foot[0] - 1} skipped",
                       f"ultron: flip_sidx.ult: footer at byte {foot[0]}: points to byte {sidx[0]}, which is not an index chunk just before it",
                       "ultron decode: wrote 8 frames to out"]),
                  frames(0, 1, 2),
                  (1, [f"flip_sidx.ult: index at byte {sidx[0]}: checksum mismatch; bytes {sidx[0]}-{foot[0] - 1} skipped",
                       f"flip_sidx.ult: footer at byte {foot[0]}: points to byte {sidx[0]}, which is not an index chunk just before it",
                       "flip_sidx.ult: no valid index and footer at its end (not closed by its writer, damaged, or followed by more bytes); --repair adds them"], [])),
    "flip_foot": (flipped(foot, 3),
                  (1, [f"ultron: flip_foot.ult: footer at byte {foot[0]}: checksum mismatch; the file ends at byte {len(a)}",
                       "ultron decode: wrote 8 frames to out"]),
                  frames(0, 1, 2),
                  (1, [f"flip_foot.ult: footer at byte {foot[0]}: checksum mismatch; the file ends at byte {len(a)}",
                       "flip_foot.ult: no valid index and footer at its end (not closed by its writer, damaged, or followed by more bytes); --repair adds them"], [])),
}

# 3. A wrong length, huge counts and sizes (checksums forged so the check behind them is reached),
# an unknown critical chunk, a footer pointing outside the file, two files concatenated.
def forged(edits, rechecksum):
    b = bytearray(a)
    for off, val in edits:
        b[off:off + len(val)] = val
    return bytes(b), rechecksum
u32 = lambda v: struct.pack("<I", v)
u64 = lambda v: struct.pack("<Q", v)
b = bytearray(a)
b[s1:s1 + 4] = u32(segs[1][1] - 16 + 5)
cases["wrong_length"] = (bytes(b),
    (1, [f"ultron: wrong_length.ult: segment 1 at byte {s1}: the chunk there is 'SEGM' of {segs[1][1] + 5} bytes, the index says a segment of {segs[1][1]}",
         "ultron decode: wrote 5 frames to out"]), frames(0, 2),
    (1, [f"wrong_length.ult: segment 1 at byte {s1}: checksum mismatch; bytes {s1}-{s1 + segs[1][1] - 1} skipped"], []))
huge = {
    "huge_frame_count": (forged([(s1 + 8 + 16, u32(0xFFFFFFFF))], [s1]),
        (1, [f"ultron: huge_frame_count.ult: segment 1 at byte {s1}: frame count 4294967295 exceeds the limit 1048576",
             "ultron decode: wrote 5 frames to out"]), frames(0, 2),
        (1, [f"huge_frame_count.ult: segment 1 at byte {s1}: frame count 4294967295 exceeds the limit 1048576 (segment skipped)"], [])),
    "huge_config_size": (forged([(8 + 8 + 28, u32(0xFFFFFFFF))], [8]),
        (1, ["ultron: huge_config_size.ult: stream header at byte 8: codec config size 4294967295 exceeds the limit 16777216"]), [],
        (1, [], ["ultron: huge_config_size.ult: stream header at byte 8: codec config size 4294967295 exceeds the limit 16777216"])),
    "huge_index_count": (forged([(sidx[0] + 8, b"\xff\xff\xff\xff\x0f")], [sidx[0]]),
        (1, [f"ultron: huge_index_count.ult: index at byte {sidx[0]}: entry count 68719476735 exceeds the limit 4294967296",
             f"ultron: huge_index_count.ult: footer at byte {foot[0]}: points to byte {sidx[0]}, which is not an index chunk just before it",
             "ultron decode: wrote 8 frames to out"]), frames(0, 1, 2),
        (1, [f"huge_index_count.ult: index at byte {sidx[0]}: entry count 68719476735 exceeds the limit 4294967296",
             f"huge_index_count.ult: footer at byte {foot[0]}: points to byte {sidx[0]}, which is not an index chunk just before it",
             "huge_index_count.ult: no valid index and footer at its end (not closed by its writer, damaged, or followed by more bytes); --repair adds them"], [])),
    "footer_outside": (forged([(foot[0] + 8, u64(10**12))], [foot[0]]),
        (1, [f"ultron: footer_outside.ult: footer at byte {foot[0]}: points to byte 1000000000000, which is not an index chunk just before it",
             "ultron decode: wrote 8 frames to out"]), frames(0, 1, 2),
        (1, [f"footer_outside.ult: footer at byte {foot[0]}: points to byte 1000000000000, which is not an index chunk just before it",
             "footer_outside.ult: no valid index and footer at its end (not closed by its writer, damaged, or followed by more bytes); --repair adds them"], [])),
}
# The codec payload of segment 1 claims another frame count: the container is fine (verify passes), decode is not.
payload = s1 + 8 + 32  # after the fixed fields, then the frame_count - 1 = 2 timestamp deltas (varints)
for _ in range(2):
    while a[payload] & 0x80:
        payload += 1
    payload += 1
assert a[payload] == 4 and a[payload + 21] == 3, "codec payload version and frame count"
huge["codec_frame_count"] = (forged([(payload + 21, b"\x7f")], [s1]),
    (1, ["ultron: codec_frame_count.ult: segment 1: segment payload holds 127 frames, the container says 3",
         "ultron decode: wrote 5 frames to out"]), frames(0, 2),
    (0, ["codec_frame_count.ult: ok: 3 segments, 8 frames, %d bytes, every checksum and the index valid" % len(a)], []))
for name, ((data, sums), want_decode, want_frames, want_verify) in huge.items():
    cases[name] = (data, want_decode, want_frames, want_verify, sums)
critical = u32(5) + b"XBAD" + b"hello" + bytes(8)
cases["unknown_critical"] = (a[:s1] + critical + a[s1:],
    (1, [f"ultron: unknown_critical.ult: chunk 'XBAD' at byte {s1}: unknown critical chunk (a later version of the format; it cannot be skipped)"]), [],
    (1, [], [f"ultron: unknown_critical.ult: chunk 'XBAD' at byte {s1}: unknown critical chunk (a later version of the format; it cannot be skipped)"]),
    [s1])
cases["concatenated"] = (a + a,
    (1, [f"ultron: concatenated.ult: footer at byte {2 * len(a) - 32}: points to byte {sidx[0]}, where no index chunk ends at the footer; the segments were found by scanning",
         f"ultron: concatenated.ult: another stream begins at byte {len(a)} (concatenated files): only the first is read",
         "ultron decode: wrote 8 frames to out"]), frames(0, 1, 2),
    (1, [f"concatenated.ult: another stream begins at byte {len(a)} (concatenated files): only the first is read",
         f"concatenated.ult: more than one stream; verify and --repair take one: split the file at byte {len(a)} (head -c {len(a)}, tail -c +{len(a) + 1})"], []))

for name, case in cases.items():
    data, want_decode, want_frames, want_verify = case[:4]
    sums = case[4] if len(case) > 4 else ()
    f = name + ".ult"
    write(f, data, sums)
    rc, err, written = decode(f)
    expect(f, rc, err, *want_decode, "decode")
    check(written == want_frames, f"{f}: decode wrote {written}, want {want_frames}")
    rc, out, err = run("verify", f)
    check((rc, out, err) == want_verify, f"{f}: verify gave {(rc, out, err)}, want {want_verify}")
    # info lists what it can read (exit 0) unless the file cannot be opened at all,
    # which is when verify says nothing on stdout.
    fatal = not want_verify[1]
    rc, out, err = run("info", f)
    check(rc == (1 if fatal else 0), f"{f}: info exit {rc}: {err}")
    if fatal:
        check(err == want_verify[2], f"{f}: info said {err}")

# Repair of concatenated streams would cut every later one off (QA): refused, nothing touched.
rc, out, err = run("verify", "--repair", "concatenated.ult")
check((rc, out, err) == (1, [], [f"ultron: cannot repair concatenated.ult: another stream begins at byte {len(a)} (concatenated files), which repair would cut off; split the file there first (head -c {len(a)}, tail -c +{len(a) + 1})"]),
      f"concatenated.ult: verify --repair gave {(rc, out, err)}")
check(open("concatenated.ult", "rb").read() == a + a, "concatenated.ult: verify --repair changed the file")

# From a pipe, the segments before an unknown critical chunk are played, and the error is one line.
rc, err, written = decode("unknown_critical.ult", via_stdin=True)
expect("unknown_critical.ult (stdin)", rc, err, 1,
       [f"ultron: stdin: chunk 'XBAD' at byte {s1}: unknown critical chunk (a later version of the format; it cannot be skipped)",
        "ultron decode: wrote 3 frames to out"], "decode")
check(written == frames(0), f"unknown_critical.ult (stdin): wrote {written}")
# A damaged segment read from a pipe: the others are played.
rc, err, written = decode("huge_frame_count.ult", via_stdin=True)
expect("huge_frame_count.ult (stdin)", rc, err, 1,
       [f"ultron: stdin: segment 1 at byte {s1}: frame count 4294967295 exceeds the limit 1048576 (segment skipped)",
        "ultron decode: wrote 5 frames to out"], "decode")
# Two streams on a pipe (format-spec/ult.md §14, chained streams): every frame
# of both, the second stream's numbered after the first's, not over them.
shutil.rmtree("out", ignore_errors=True)
with open("concatenated.ult", "rb") as f:
    rc, _, err = run("decode", "-i", "-", "-o", "out", stdin=f)
n = len(os.listdir("intact"))
expect("concatenated.ult (stdin)", rc, err, 0,
       [f"ultron decode: another stream begins (chained streams): its frame 0 is frame {n} here",
        f"ultron decode: wrote {2 * n} frames to out"], "decode")
written = sorted(os.listdir("out"))
check(written == ["frame_%05d.ply" % i for i in range(2 * n)], f"concatenated.ult (stdin): wrote {written}")
for i in range(min(len(written), 2 * n)):
    check(open("out/" + written[i], "rb").read() == open("intact/frame_%05d.ply" % (i % n), "rb").read(),
          f"concatenated.ult (stdin): {written[i]} is not intact frame {i % n}")
# A frame selection counts the numbers written: across the boundary.
shutil.rmtree("out", ignore_errors=True)
with open("concatenated.ult", "rb") as f:
    rc, _, err = run("decode", "-i", "-", "-o", "out", "--frames", f"{n - 1}:{n}", stdin=f)
check(rc == 0 and sorted(os.listdir("out")) == ["frame_%05d.ply" % (n - 1), "frame_%05d.ply" % n],
      f"concatenated.ult (stdin, --frames {n - 1}:{n}): exit {rc}, wrote {sorted(os.listdir('out'))}")
check(open("out/frame_%05d.ply" % n, "rb").read() == open("intact/frame_00000.ply", "rb").read(),
      "concatenated.ult (stdin, --frames): the second stream's first frame is not written as frame n")
# The second stream arriving in a later read than the first one's footer (a
# live source that restarted; the pipe split inside the second signature):
# decode used to stop at the first footer and exit 0 with half the frames.
import time
for split in (0, 4):
    shutil.rmtree("out", ignore_errors=True)
    p = subprocess.Popen([ultron, "decode", "-i", "-", "-o", "out"], stdin=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=False)
    p.stdin.write(a + a[:split]); p.stdin.flush()
    time.sleep(0.5)
    p.stdin.write(a[split:]); p.stdin.close()
    err = p.stderr.read().decode().splitlines(); rc = p.wait()
    expect(f"two streams, the second {split} bytes into a later write (stdin)", rc, err, 0,
           [f"ultron decode: another stream begins (chained streams): its frame 0 is frame {n} here",
            f"ultron decode: wrote {2 * n} frames to out"], "decode")

# Metadata that is not UTF-8 (and would drive a terminal), behind a valid
# checksum: info --json aborted on it (QA), info printed it raw.
at = a.index(b'{"k":1}')
write("meta_bytes.ult", a[:at] + b'"\xff\x1b[2J"' + a[at + 7:], rechecksum=[meta[0]])
r = subprocess.run([ultron, "info", "--json", "meta_bytes.ult"], capture_output=True)
check(r.returncode == 0, f"info --json of metadata that is not UTF-8: exit {r.returncode} ({r.stderr[-200:]})")
if r.returncode == 0:
    import json
    shown = json.loads(r.stdout)["metadata"][0]
    check(shown == '"\ufffd\x1b[2J"' and b"\x1b" not in r.stdout, f"info --json shows the metadata as {shown!r}")
r = subprocess.run([ultron, "info", "meta_bytes.ult"], capture_output=True)
check(r.returncode == 0 and b"\x1b" not in r.stdout and b'metadata: "\\xff\\x1b[2J"' in r.stdout,
      f"info of metadata that is not UTF-8: exit {r.returncode}, {r.stdout[:300]!r}")

print("%d truncations and %d damaged files checked" % (len(cuts), len(cases)))
sys.exit(1 if failures else 0)
PY
echo PASS
