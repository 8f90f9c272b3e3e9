#!/usr/bin/env bash
# Meshes that are legal but hard, which must encode and decode (not fail):
# a frame of very many tiny components, and a sequence with degenerate,
# duplicate and non-manifold faces, coincident and unused vertices. Memory
# and time are measured and bounded.
#   hard_meshes_test.sh ULTRON WORK_DIR [SHARED_DATA] [COMPONENTS] [SLOWDOWN]
# COMPONENTS (default 1000000) is smaller in sanitizer builds, and SLOWDOWN
# (default 1) multiplies the time bound there.
set -euo pipefail
ultron=$1 work=$2 components=${4:-1000000} slowdown=${5:-1}
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

# Runs a command; prints "<exit code> <seconds> <peak RSS in MB>" of it.
measure() {
  python3 - "$@" << 'PY'
import resource, subprocess, sys, time
t = time.monotonic()
rc = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode
print(rc, "%.1f" % (time.monotonic() - t), resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss // 1024)
PY
}

# 1. One frame of $components separate tiny triangles (3 vertices each), on a
# lattice whose step is close to the grid step, so that vertices of
# neighbouring components share grid cells.
python3 - "$components" << 'PY'
import struct, sys
n = int(sys.argv[1]); side = 1000
h = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
     "element face %d\nproperty list uchar int vertex_indices\nend_header\n" % (3 * n, n)).encode()
with open("components.ply", "wb") as f:
    f.write(h)
    for i in range(n):
        x, y = (i % side) * 0.001, (i // side) * 0.001
        f.write(struct.pack("<9f", x, y, 0, x + 0.0005, y, 0, x, y + 0.0005, 0))
    f.write(b"".join(struct.pack("<B3i", 3, 3 * i, 3 * i + 1, 3 * i + 2) for i in range(n)))
PY
read -r rc seconds mb < <(measure "$ultron" encode -i components.ply -o components.ult -q)
echo "encode of $components components: exit $rc, $seconds s, $mb MB"
[ "$rc" = 0 ] || fail "encode of $components components exited $rc"
# Measured on the 2-core machine (release): 1M components 11 s, 1.2 GB. The
# bounds leave room for a loaded machine; a return of the quadratic point
# map (70 s for 1M, 12 s for 100k) fails the time bound of the release build.
max_seconds=$(( (components / 25000 + 10) * slowdown )) max_mb=$(( components * 2 / 1000 + 300 ))
python3 -c "import sys; sys.exit(0 if $seconds <= $max_seconds else 1)" || fail "encode took $seconds s (bound $max_seconds s)"
[ "$mb" -le "$max_mb" ] || fail "encode used $mb MB (bound $max_mb MB)"
"$ultron" info components.ult --json > components.json
python3 - "$components" << 'PY'
import json, sys
n = int(sys.argv[1])
d = json.load(open("components.json"))
s = d["segments"]
assert d["frames"] == 1 and len(s) == 1, d
assert s[0]["key_vertices"] == 3 * n and s[0]["key_faces"] == n, s[0]
PY
read -r rc seconds mb < <(measure "$ultron" decode -i components.ult -o components_out)
echo "decode: exit $rc, $seconds s, $mb MB"
[ "$rc" = 0 ] || fail "decode of $components components exited $rc"
head -c 300 components_out/frame_00000.ply | grep -q "^element face $components$" || fail "decoded face count"

# 2. A moving sequence with every face the codec must keep or drop on its own:
# a fin (three faces on one edge: non-manifold), a duplicate face and its
# reverse, a face that repeats a vertex, a zero-area face of coincident
# vertices, a collinear face and coincident vertices that move apart.
# (Unused vertices are covered by tests/codec: ultron eval samples every
# vertex, and Draco drops unused ones.)
python3 << 'PY'
import math
n = 6
for f in range(5):
    v, faces = [], []
    for y in range(n + 1):
        for x in range(n + 1):
            v.append([x / n, y / n, 0.1 * math.sin(x + 0.4 * f) * math.cos(y)])
    for y in range(n):
        for x in range(n):
            a = y * (n + 1) + x
            faces += [(a, a + 1, a + n + 2), (a, a + n + 2, a + n + 1)]
    base = len(v)
    v.append([0.1, 0.0, 0.3 + 0.01 * f])                 # fin apex: edge 0-1 has three faces
    v.append([0.5, 0.5, 0.0])                           # coincident with vertex 24 in the first frame...
    v[-1][0] += 0.02 * f                                # ...then moving apart
    v += [[0.3, 0.3, 0.5]] * 3                          # three coincident corners
    faces += [(0, 1, base), (1, 0, base),                # fin faces on edge 0-1 (both sides)
              (8, 9, 16), (8, 9, 16), (16, 9, 8),        # duplicate and reversed duplicate of a grid face
              (10, 10, 11),                             # repeats a vertex: always degenerate
              (0, 1, 2),                                # collinear: zero area
              (base + 1, 25, 32),                       # uses the vertex that moves apart
              (base + 2, base + 3, base + 4)]           # zero area, coincident corners
    with open("frame_%02d.ply" % f, "w") as out:
        out.write("ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face %d\nproperty list uchar int vertex_indices\nend_header\n" % (len(v), len(faces)))
        out.writelines("%.6f %.6f %.6f\n" % tuple(p) for p in v)
        out.writelines("3 %d %d %d\n" % t for t in faces)
PY
mkdir -p hard && mv frame_*.ply hard/
"$ultron" encode -i hard -o hard.ult -q --max-segment 5 || fail "encode of degenerate/non-manifold frames failed"
"$ultron" info hard.ult --json > hard.json
python3 -c "
import json; d = json.load(open('hard.json')); s = d['segments']
assert d['frames'] == 5 and len(s) == 1, d               # one connectivity: one segment
assert s[0]['key_faces'] == 80, s[0]                      # 72 grid + 9 extra faces, minus the one that repeats a vertex
" || fail "hard.ult: $(cat hard.json)"
"$ultron" decode -i hard.ult -o hard_out 2> /dev/null || fail "decode of degenerate/non-manifold frames failed"
[ "$(ls hard_out | wc -l)" = 5 ] || fail "decoded $(ls hard_out | wc -l) frames"
# Decoded geometry within the quantization error of the input (qp 10 over a
# box of about 1 unit: step 0.001, at most 0.0009 off; Hausdorff over the surfaces).
"$ultron" eval hard hard_out --json > hard_eval.json
python3 -c "
import json; s = json.load(open('hard_eval.json'))['summary']
assert s['frames'] == 5 and s['hausdorff_max'] < 0.002, s
" || fail "decoded frames are off: $(cat hard_eval.json)"
echo PASS
