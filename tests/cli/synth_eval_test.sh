#!/usr/bin/env bash
# ultron synth + ultron eval driven like a user does.
set -euo pipefail
ultron=$1 work=$2 data=${3:-}
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$ultron" synth --kind constant --frames 4 -o const
[ "$(ls const | wc -l)" = 4 ] || fail "synth wrote $(ls const | wc -l) files"
"$ultron" synth --kind constant --frames 4 -o - > stream.ply
# A detail too coarse for any triangle is an error, not empty frames (QA).
rc=0; "$ultron" synth --kind varying --detail 0.001 --frames 3 -o coarse 2> coarse.err || rc=$?
[ "$rc" = 2 ] && grep -q "too coarse: frame 0 of the varying sample has no triangle" coarse.err ||
  fail "synth --detail 0.001: exit $rc: $(cat coarse.err)"
[ -z "$(ls coarse 2> /dev/null)" ] || fail "synth --detail 0.001 wrote $(ls coarse)"
"$ultron" synth --kind varying --frames 3 --detail 0.3 -o var

# Identical sequences: capped PSNR, zero error.
"$ultron" eval const const --json > same.json
python3 - <<'PY'
import json
d = json.load(open("same.json"))
s = d["summary"]
assert s["frames"] == 4, s
assert s["psnr_db_mean"] == d["psnr_cap_db"] == 999, s
assert s["hausdorff_max"] == 0 and s["rms"] == 0, s
assert s["kg_error"] == 0, s
assert [f["frame"] for f in d["frames"]] == [0, 1, 2, 3]
PY

# Different connectivity: finite PSNR, no vertex error.
"$ultron" eval const var 2>/dev/null | tail -2 | grep -q "summary: 3 frames" && fail "frame count mismatch must not pass silently" || true
if "$ultron" eval const var > /dev/null 2> mismatch.err; then fail "eval accepted sequences of different length"; fi
grep -q "ultron: TEST ends after 3 frames" mismatch.err || fail "unexpected message: $(cat mismatch.err)"

# Bad input: one line, non-zero exit.
printf 'ply\nformat ascii 1.0\nelement vertex 3\nend_header\n' > const/frame_00009.ply
if "$ultron" eval const const > /dev/null 2> bad.err; then fail "eval accepted a malformed PLY"; fi
[ "$(wc -l < bad.err)" = 1 ] || fail "error is not one line: $(cat bad.err)"
grep -q "frame_00009.ply" bad.err || fail "error does not name the file: $(cat bad.err)"
if "$ultron" eval missing_dir const 2> missing.err; then fail "eval accepted a missing input"; fi

# Real data, when present: Draco-decoded frames give a finite PSNR per frame.
if [ -n "$data" ] && [ -d "$data/vlasic-samba" ] && command -v draco_encoder > /dev/null; then
  mkdir -p samba drc dec
  for i in 00000 00001 00002; do
    ln -sf "$data/vlasic-samba/frame_$i.ply" samba/
    draco_encoder -i "samba/frame_$i.ply" -o "drc/frame_$i.drc" -qp 10 -cl 7 > /dev/null
    draco_decoder -i "drc/frame_$i.drc" -o "dec/frame_$i.ply" > /dev/null
  done
  "$ultron" eval samba dec --json > samba.json
  python3 - <<'PY'
import json, math
d = json.load(open("samba.json"))
assert len(d["frames"]) == 3
for f in d["frames"]:
    assert math.isfinite(f["psnr_db"]) and 50 < f["psnr_db"] < 120, f
PY
else
  echo "skipping the vlasic-samba check: no ../shared/data or no draco_encoder"
fi
echo PASS
