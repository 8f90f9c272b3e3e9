#!/usr/bin/env bash
# Regenerates the seed inputs of every fuzz target, corpus/<target>/seed-*,
# from the built-in sample (`ultron synth ... --detail 0.05`) and small
# hand-made files. Other files in corpus/ (regression inputs named after the
# bug they reproduce, inputs kept by `-merge=1`) are left alone.
#   usage: fuzz/make_corpus.sh [ULTRON_BINARY]    (default: build/bin/ultron)
# Deterministic: the same binary gives the same bytes. Every file is at most
# 64 KiB.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
ultron=${1:-$here/../build/bin/ultron}
[ -x "$ultron" ] || { echo "make_corpus: no ultron binary at $ultron (build first)" >&2; exit 1; }
ultron=$(cd "$(dirname "$ultron")" && pwd)/$(basename "$ultron")
corpus=$here/corpus
targets="ply ply_stream obj container_reader demuxer segment_decoder ult_decode roundtrip http_request"
for t in $targets; do
  mkdir -p "$corpus/$t"
  rm -f "$corpus/$t"/seed-*
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

# The built-in sample: one connectivity (constant) and re-meshed every frame (varying).
"$ultron" synth --kind constant --frames 4 --detail 0.05 -o const 2> /dev/null
"$ultron" synth --kind varying --frames 3 --detail 0.05 -o var 2> /dev/null
"$ultron" synth --kind constant --frames 1 --detail 0.05 --ascii -o asc 2> /dev/null
"$ultron" synth --kind varying --frames 1 --detail 0.05 -o 'obj_%d.obj' 2> /dev/null
"$ultron" synth --kind constant --frames 2 --detail 0.02 -o - > stream_binary.ply 2> /dev/null
"$ultron" synth --kind constant --frames 2 --detail 0.02 --ascii -o - > stream_ascii.ply 2> /dev/null

# Hand-made meshes: every PLY encoding and attribute kind, OBJ corner forms,
# and a short sequence with per-frame normals and colours for the codec.
python3 - << 'PY'
import math, struct

def ply_header(fmt, nv, nf, props, extra=""):
    h = "ply\nformat %s 1.0\ncomment time 0.5\n%selement vertex %d\n" % (fmt, extra, nv)
    h += "".join("property %s %s\n" % p for p in props)
    h += "element face %d\nproperty list uchar int vertex_indices\nend_header\n" % nf
    return h.encode()

def grid(w, h, frame=0):
    v, f = [], []
    for y in range(h + 1):
        for x in range(w + 1):
            z = 0.1 * math.sin(x + frame * 0.3) * math.cos(y)
            v.append((x / w, y / h, z))
    for y in range(h):
        for x in range(w):
            a = y * (w + 1) + x
            f += [(a, a + 1, a + w + 2), (a, a + w + 2, a + w + 1)]
    return v, f

v, f = grid(3, 3)
n = len(v)
xyz = [("float", c) for c in "xyz"]
# ascii with normals, uv and rgba
body = "".join("%g %g %g 0 0 1 %g %g %d %d %d 255\n" % (p[0], p[1], p[2], p[0], p[1], i * 7 % 256, i * 13 % 256, i * 29 % 256) for i, p in enumerate(v))
body += "".join("3 %d %d %d\n" % t for t in f)
props = xyz + [("float", "nx"), ("float", "ny"), ("float", "nz"), ("float", "u"), ("float", "v"),
               ("uchar", "red"), ("uchar", "green"), ("uchar", "blue"), ("uchar", "alpha")]
open("attr_ascii.ply", "wb").write(ply_header("ascii", n, len(f), props) + body.encode())
# binary little endian, double coordinates, float colours
props = [("double", c) for c in "xyz"] + [("float", "red"), ("float", "green"), ("float", "blue")]
b = b"".join(struct.pack("<dddfff", *p, 0.5, 0.25, 1.0) for p in v)
b += b"".join(struct.pack("<Biii", 3, *t) for t in f)
open("double_le.ply", "wb").write(ply_header("binary_little_endian", n, len(f), props) + b)
# binary big endian, short coordinates, ushort list counts and an unknown element
h = ("ply\nformat binary_big_endian 1.0\nelement vertex %d\nproperty short x\nproperty short y\nproperty short z\n"
     "element material 2\nproperty uchar ambient\nproperty list uchar float extra\n"
     "element face %d\nproperty list ushort uint vertex_indices\nproperty uchar flags\nend_header\n" % (n, len(f))).encode()
b = b"".join(struct.pack(">hhh", int(p[0] * 100), int(p[1] * 100), int(p[2] * 100)) for p in v)
b += struct.pack(">BB", 1, 0) + struct.pack(">BBf", 2, 1, 2.5)
b += b"".join(struct.pack(">HIIIB", 3, *t, 0) for t in f)
open("short_be.ply", "wb").write(h + b)
# polygons, a 2-corner face, an edge element, obj_info, CRLF line ends
h = ("ply\r\nformat ascii 1.0\r\nobj_info made by hand\r\nelement vertex 5\r\nproperty float x\r\nproperty float y\r\n"
     "property float z\r\nelement edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\nelement face 3\r\n"
     "property list uchar int vertex_index\r\nend_header\r\n")
body = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 1.5 0\n0 1\n4 0 1 2 3\n3 3 2 4\n2 0 4\n"
open("polygons.ply", "wb").write((h + body).encode())
# the smallest mesh
open("tiny.ply", "wb").write(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                             b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
# OBJ: every corner form, negative indices, colours, groups and comments
obj = ["# hand-made", "o quad", "v 0 0 0 1 0 0", "v 1 0 0 0 1 0", "v 1 1 0 0 0 1", "v 0 1 0 1 1 1",
       "vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1", "vn 0 0 1", "g front", "s off", "usemtl none",
       "f 1/1/1 2/2/1 3/3/1", "f -4/-4/-1 -2/-2/-1 -1/-1/-1", "f 1//1 3//1 4//1", "f 1/1 2/2 3/3 4/4", "f 1 2 3",
       "l 1 2", "p 3"]
open("corners.obj", "w").write("\r\n".join(obj) + "\r\n")
open("plain.obj", "w").write("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
# a sequence whose normals and colours change every frame (per-frame attribute streams)
for frame in range(3):
    v, f = grid(4, 4, frame)
    props = xyz + [("float", "nx"), ("float", "ny"), ("float", "nz"), ("uchar", "red"), ("uchar", "green"), ("uchar", "blue")]
    body = ""
    for i, p in enumerate(v):
        a = 0.3 * frame + i
        body += "%g %g %g %g %g %g %d %d %d\n" % (p[0], p[1], p[2], math.sin(a) * 0.6, math.cos(a) * 0.6, 0.529,
                                                   (i * 9 + frame * 40) % 256, (i * 3) % 256, frame * 60)
    body += "".join("3 %d %d %d\n" % t for t in f)
    open("seq_attr_%d.ply" % frame, "wb").write(ply_header("ascii", len(v), len(f), props) + body.encode())
PY
mkdir -p seq_attr && mv seq_attr_*.ply seq_attr/

# .ult files: segments of one and several frames, per-frame attributes,
# metadata, a cut, a torn tail, concatenated files, the golden files.
"$ultron" encode -i const -o const.ult --max-segment 2 -q --metadata '{"source":"fuzz"}'
"$ultron" encode -i var -o var.ult -q
"$ultron" encode -i seq_attr -o attr.ult -q --qn 10
"$ultron" encode -i const -o segbox.ult -q --grid segment --qp 8 --cl 0
"$ultron" cut const.ult --segments 1: -o cut.ult 2> /dev/null
size=$(stat -c %s const.ult)
head -c $((size - 700)) const.ult > torn.ult
cat var.ult cut.ult > chained.ult
cp "$here/../tests/container/golden/v1_basic.ult" "$here/../tests/container/golden/v1_cut_1_2.ult" .

put() {  # put TARGET NAME FILE [PREFIX_HEX]: a seed, with optional leading bytes the target reads first
  local dst="$corpus/$1/seed-$2"
  if [ -n "${4:-}" ]; then
    printf "$(echo "$4" | sed 's/../\\x&/g')" > "$dst"
    cat "$3" >> "$dst"
  else
    cp "$3" "$dst"
  fi
  [ "$(stat -c %s "$dst")" -le 65536 ] || { echo "make_corpus: $dst is over 64 KiB" >&2; exit 1; }
}

put ply const const/frame_00000.ply
put ply varying var/frame_00001.ply
put ply ascii asc/frame_00000.ply
for m in attr_ascii double_le short_be polygons tiny; do put ply "$m" "$m.ply"; done
# ply_stream and demuxer read 3 bytes first: the largest piece, then a 16-bit seed of the piece sizes.
put ply_stream binary stream_binary.ply 090101
put ply_stream binary-bytewise stream_binary.ply 002a00
put ply_stream ascii stream_ascii.ply 040700
cat tiny.ply polygons.ply short_be.ply attr_ascii.ply > mixed.ply
put ply_stream mixed mixed.ply 020300
printf '\n\n  ' >> tiny.ply && cat tiny.ply tiny.ply > tiny2.ply
put ply_stream whitespace tiny2.ply 010500
put obj varying obj_0.obj
put obj corners corners.obj
put obj plain plain.obj
for u in const var attr segbox cut torn chained v1_basic v1_cut_1_2; do
  put container_reader "$u" "$u.ult"
  put ult_decode "$u" "$u.ult"
done
put demuxer const const.ult 070900
put demuxer const-bytewise const.ult 000100
put demuxer var var.ult 031100
put demuxer attr attr.ult 050200
put demuxer torn torn.ult 020400
put demuxer chained chained.ult 080800
put demuxer golden v1_basic.ult 010000

# Segment payloads: the codec bytes of each SEGM chunk (format-spec/ult.md §6),
# after one byte the target reads first (0: claim the payload's own frame count).
python3 - "$corpus/segment_decoder" const.ult var.ult attr.ult segbox.ult << 'PY'
import os, sys
out = sys.argv[1]
def varint(b, i):
    v = s = 0
    while True:
        c = b[i]; i += 1
        v |= (c & 0x7f) << s; s += 7
        if c < 0x80: return v, i
for path in sys.argv[2:]:
    b = open(path, "rb").read()
    i, k = 8, 0
    while i + 8 <= len(b):
        length = int.from_bytes(b[i:i + 4], "little")
        kind = b[i + 4:i + 8]
        payload = b[i + 8:i + 8 + length]
        i += 16 + length
        if kind != b"SEGM": continue
        frames = int.from_bytes(payload[16:20], "little")
        j = 32
        for _ in range(frames - 1): _, j = varint(payload, j)
        name = "seed-%s-%d" % (os.path.splitext(os.path.basename(path))[0], k)
        open(os.path.join(out, name), "wb").write(b"\0" + payload[j:])
        k += 1
PY

# Round trip: its input is a recipe (format in fuzz_roundtrip.cpp); random
# recipes of several lengths, fixed seeds.
python3 - "$corpus/roundtrip" << 'PY'
import os, random, sys
for k, n in enumerate([16, 64, 200, 600, 1500, 4000]):
    r = random.Random(k)
    open(os.path.join(sys.argv[1], "seed-random-%d" % k), "wb").write(bytes(r.randrange(256) for _ in range(n)))
PY
# HTTP requests to ultron-server: as curl 7.88 and `ultron decode -i http://...`
# sent them (recorded), pipelined and kept alive, and the bad ones the server
# must refuse. Three bytes first (the largest piece, a 16-bit seed of the piece
# sizes); the names are those of fuzz_http_request's catalogue.
python3 - "$corpus/http_request" << 'PY'
import os, sys
out = sys.argv[1]
def seed(name, prefix, *requests):
    data = bytes(prefix) + b"".join(r if isinstance(r, bytes) else r.encode() for r in requests)
    assert len(data) <= 65536, name
    open(os.path.join(out, "seed-" + name), "wb").write(data)
curl = "Host: 127.0.0.1:8080\r\nUser-Agent: curl/7.88.1\r\nAccept: */*\r\n"
ultron = "Host: 127.0.0.1:8080\r\nUser-Agent: ultron\r\nConnection: close\r\n"
seed("curl-get", [9, 0, 0], "GET /a.ult HTTP/1.1\r\n" + curl + "\r\n")
seed("curl-head", [0, 7, 0], "HEAD /sub/b.ult HTTP/1.1\r\n" + curl + "\r\n")
seed("curl-range", [2, 3, 0], "GET /a.ult HTTP/1.1\r\n" + curl + "Range: bytes=0-99\r\n\r\n")
seed("curl-http10-from-segment", [4, 1, 1], "GET /a.ult?from_segment=1 HTTP/1.0\r\n" + curl + "\r\n")
seed("decoder-index", [8, 0, 0], "GET /a.ult/index.json HTTP/1.1\r\n" + ultron + "\r\n")
seed("decoder-footer", [1, 9, 0], "GET /sub/deep/c.ult HTTP/1.1\r\n" + ultron + "Range: bytes=-32\r\n\r\n")
seed("ranges-kept-alive", [5, 2, 0],
     "GET /a.ult HTTP/1.1\r\nHost: h\r\nRange: bytes=100-\r\n\r\n",
     "GET /a.ult HTTP/1.1\r\nHost: h\r\nRange: bytes=99999-\r\n\r\n",
     "GET /a.ult HTTP/1.1\r\nHost: h\r\nRange: bytes=0-1,5-6\r\n\r\n",
     "GET /empty.ult HTTP/1.1\r\nHost: h\r\nRange: bytes=0-0\r\n\r\n",
     "GET /a.ult HTTP/1.1\r\nHost: h\r\nRange: bytes=0-9\r\nIf-Range: \"other\"\r\n\r\n",
     "HEAD /raw.ult HTTP/1.1\r\nHost: h\r\nRange: bytes=10-20\r\nConnection: close\r\n\r\n")
seed("pipelined", [3, 5, 0],
     "GET /a.ult/index.json HTTP/1.1\r\nHost: h\r\n\r\n"
     "HEAD /a.ult HTTP/1.1\r\nHost: h\r\n\r\n"
     "GET /missing.ult HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n")
seed("keep-alive-http10", [6, 0, 1],
     "GET /alias.ult HTTP/1.0\r\nConnection: keep-alive\r\n\r\n", "GET /open.ult/index.json HTTP/1.0\r\n\r\n")
seed("splices", [7, 4, 0],
     "GET /a.ult?from_segment=latest HTTP/1.1\r\nHost: h\r\n\r\n",
     "GET /sub/deep/c.ult?segments=1:2&x=1 HTTP/1.1\r\nHost: h\r\n\r\n",
     "GET /open.ult?segments=1: HTTP/1.1\r\nHost: h\r\n\r\n",
     "GET /a.ult?from_segment=9 HTTP/1.1\r\nHost: h\r\n\r\n",
     "GET /a.ult?from_segment=x HTTP/1.1\r\nHost: h\r\n\r\n",
     "GET /raw.ult/index.json HTTP/1.1\r\nHost: h\r\nIf-None-Match: *\r\n\r\n")
seed("traversal", [2, 8, 0], *["GET %s HTTP/1.1\r\nHost: h\r\n\r\n" % t for t in [
     "/../outside/secret.ult", "/%2e%2e/outside/secret.ult", "/%2E%2E/outside/secret.ult", "/sub/../a.ult",
     "/sub/%2e%2e/a.ult", "//a.ult", "/..%2foutside/secret.ult", "/..%5coutside/secret.ult", "/sub\\..\\a.ult",
     "/a.ult%00", "/a.ult%00.txt", "/escape.ult", "/linked/secret.ult", "/notes.txt", "/.hidden.ult",
     "/%252e%252e/outside/secret.ult", "/sub", "/", "/a.ul", "/A.ULT", "http://h/a.ult", "*"]])
seed("oversized-header", [9, 1, 0], "GET /a.ult HTTP/1.1\r\nHost: h\r\nX-Big: " + "a" * 20000 + "\r\n\r\n")
seed("oversized-target", [8, 2, 0], "GET /" + "a" * 9000 + ".ult HTTP/1.1\r\nHost: h\r\n\r\n")
seed("header-flood", [6, 6, 0],
     "GET /a.ult HTTP/1.1\r\n" + "".join("X-H%d: v\r\n" % i for i in range(120)) + "\r\n")
seed("bodies", [1, 1, 0], "GET /a.ult HTTP/1.1\r\nHost: h\r\nTransfer-Encoding: chunked\r\n\r\n5\r\nhello\r\n0\r\n\r\n")
seed("post", [2, 2, 0], "POST /a.ult HTTP/1.1\r\nHost: h\r\nContent-Length: 5\r\n\r\nhello")
seed("bad-request-lines", [0, 3, 0], "GET /a.ult\r\n\r\n")
seed("bad-version", [3, 0, 0], "GET /a.ult HTTP/9.9\r\nHost: h\r\n\r\n")
seed("bare-lf", [4, 4, 0], "GET /a.ult HTTP/1.1\nHost: h\n\n")
seed("nul-in-target", [5, 5, 0], b"GET /a\x00.ult HTTP/1.1\r\nHost: h\r\n\r\n")
seed("tls-hello", [9, 9, 0], b"\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03" + bytes(range(32)))
seed("partial", [0, 0, 0], "GET /a.ult HTTP/1.1\r\nHost: h\r\nRan")
PY
for t in $targets; do
  echo "make_corpus: $t: $(ls "$corpus/$t" | wc -l) files, $(du -sk "$corpus/$t" | cut -f1) KiB"
done
