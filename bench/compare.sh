#!/usr/bin/env bash
# Side-by-side report: per-frame draco_encoder -qp Q -cl 7 against
# ultron encode --qp Q on the same frames in the same run.
#   bench/compare.sh [--qp Q] [--ultron-args "..."] DATA_DIR[=TRUTH_DIR]...
# Each DATA_DIR is a directory of frames (e.g. ../shared/data/vlasic-samba).
# With =TRUTH_DIR (frames of the true surface, same numbering, e.g.
# vlasic-samba-remeshed=vlasic-samba) both codecs are also measured against it.
# Prints one markdown table; errors are ultron eval's (point-to-surface both
# ways against the input frames; max = Hausdorff).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
ultron=${ULTRON:-$root/build/bin/ultron}
qp=10
extra=()
dirs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --qp) qp=$2; shift 2 ;;
    --ultron-args) read -r -a extra <<< "$2"; shift 2 ;;
    *) dirs+=("$1"); shift ;;
  esac
done
[ ${#dirs[@]} -gt 0 ] || { echo "usage: $0 [--qp Q] [--ultron-args ARGS] DATA_DIR..." >&2; exit 2; }
command -v draco_encoder > /dev/null || { echo "compare.sh: draco_encoder not found (scripts/setup installs it)" >&2; exit 1; }
[ -x "$ultron" ] || { echo "compare.sh: $ultron not built (scripts/build)" >&2; exit 1; }

work=$(mktemp -d "${TMPDIR:-/tmp}/ultron-compare.XXXXXX")
trap 'rm -rf "$work"' EXIT
now() { date +%s.%N; }
rows=()
truth_rows=()
for spec in "${dirs[@]}"; do
  dir=${spec%%=*}
  truth=""
  [ "$spec" != "$dir" ] && truth=$(cd "${spec#*=}" && pwd)  # absolute: the links below live in $work
  name=$(basename "$dir")
  w="$work/$name"
  mkdir -p "$w/drc" "$w/draco_dec" "$w/ult_dec"
  frames=("$dir"/*.ply)
  # Per-frame Draco: encode every frame, then decode every frame.
  t0=$(now)
  for f in "${frames[@]}"; do draco_encoder -i "$f" -o "$w/drc/$(basename "$f" .ply).drc" -qp "$qp" -cl 7 > /dev/null; done
  t1=$(now)
  for f in "$w"/drc/*.drc; do draco_decoder -i "$f" -o "$w/draco_dec/$(basename "$f" .drc).ply" > /dev/null; done
  t2=$(now)
  draco_bytes=$(cat "$w"/drc/*.drc | wc -c)
  # Ultron on the same frames.
  t3=$(now)
  "$ultron" encode -i "$dir" -o "$w/seq.ult" --qp "$qp" -q --log-decisions "$w/decisions.tsv" "${extra[@]}"
  t4=$(now)
  "$ultron" decode -i "$w/seq.ult" -o "$w/ult_dec" 2> /dev/null
  t5=$(now)
  ult_bytes=$(wc -c < "$w/seq.ult")
  "$ultron" eval "$dir" "$w/draco_dec" --json > "$w/draco_eval.json"
  "$ultron" eval "$dir" "$w/ult_dec" --json > "$w/ult_eval.json"
  "$ultron" info "$w/seq.ult" --json > "$w/info.json"
  if [ -n "$truth" ]; then
    mkdir -p "$w/truth"
    for f in "${frames[@]}"; do ln -s "$truth/$(basename "$f")" "$w/truth/"; done
    "$ultron" eval "$w/truth" "$w/draco_dec" --json > "$w/draco_truth.json"
    "$ultron" eval "$w/truth" "$w/ult_dec" --json > "$w/ult_truth.json"
    "$ultron" eval "$w/truth" "$dir" --json > "$w/input_truth.json"
    truth_rows+=("$(python3 - "$name" "$w/input_truth.json" "$w/draco_truth.json" "$w/ult_truth.json" <<'PY'
import json, sys
i, d, u = (json.load(open(p))["summary"] for p in sys.argv[2:5])
print(f"| {sys.argv[1]} | {i['psnr_db_mean']:.2f} / {i['rms']:.3g} | {d['psnr_db_mean']:.2f} / {d['rms']:.3g} | {u['psnr_db_mean']:.2f} / {u['rms']:.3g} |")
PY
)")
  fi
  vertices=0
  for f in "${frames[@]}"; do
    vertices=$((vertices + $(head -c 400 "$f" | grep -a -m1 "element vertex" | awk '{print $3}')))
  done
  rows+=("$(python3 - "$name" "${#frames[@]}" "$vertices" "$draco_bytes" "$ult_bytes" "$t0" "$t1" "$t2" "$t3" "$t4" "$t5" \
            "$w/draco_eval.json" "$w/ult_eval.json" "$w/info.json" <<'PY'
import json, sys
name, n, verts, db, ub = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
t = [float(x) for x in sys.argv[6:12]]
de, ue, info = (json.load(open(p)) for p in sys.argv[12:15])
segs = info["segments"]
ds, us = de["summary"], ue["summary"]
print(f"| {name} | {n} | {db} | {8*db/verts:.2f} | {ub} | {8*ub/verts:.2f} | **{db/ub:.2f}x** "
      f"| {ds['hausdorff_max']:.3g} / {us['hausdorff_max']:.3g} | {ds['rms']:.3g} / {us['rms']:.3g} "
      f"| {ds['psnr_db_mean']:.2f} / {us['psnr_db_mean']:.2f} | {len(segs)} | {n/len(segs):.1f} "
      f"| {(t[1]-t[0])*1e3/n:.1f} / {(t[4]-t[3])*1e3/n:.1f} | {(t[2]-t[1])*1e3/n:.1f} / {(t[5]-t[4])*1e3/n:.1f} |")
PY
)")
done
echo "qp $qp; each cell 'draco / ultron' where two values are given; times are wall-clock ms per frame of the CLIs (file I/O included)"
echo
echo "| sequence | frames | draco bytes | draco bpvf | ultron bytes | ultron bpvf | ratio | max error | RMS error | PSNR dB | key frames | mean segment | encode ms/frame | decode ms/frame |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for r in "${rows[@]}"; do echo "$r"; done
if [ ${#truth_rows[@]} -gt 0 ]; then
  echo
  echo "Against the true surface (PSNR dB / RMS):"
  echo
  echo "| sequence | input frames | draco | ultron |"
  echo "|---|---|---|---|"
  for r in "${truth_rows[@]}"; do echo "$r"; done
fi
