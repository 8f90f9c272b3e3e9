#!/usr/bin/env bash
# Crash safety: `ultron encode` of a live stream (a producer paced with
# --realtime) is killed with SIGKILL at random moments, many times. Every
# time, the file it leaves must hold every segment the encoder reported as
# written, every complete segment must decode, and `ultron verify --repair`
# must make it a valid file without losing one of them.
#   kill_encoder_test.sh ULTRON WORK_DIR [SHARED_DATA] [RUNS]
set -euo pipefail
ultron=$1 work=$2 runs=${4:-30}
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: run $run: $*" >&2; exit 1; }
RANDOM=20261213  # the same moments every time the test runs
start=$SECONDS
run=0

# The frames the producer sends, to check decoded frames against.
"$ultron" synth --kind constant --frames 120 --detail 0.05 -o - 2> /dev/null > all.ply

torn=0 clean=0
for run in $(seq 1 "$runs"); do
  rm -rf out out2 k.ult k.fifo enc.err
  mkfifo k.fifo
  # The stream stays open after the last frame, so that a kill late on a
  # loaded machine still finds the encoder running, not closed with a footer.
  { "$ultron" synth --kind constant --frames 120 --detail 0.05 -o - --realtime --fps 100 2> /dev/null; exec sleep 60; } > k.fifo &
  producer=$!
  # Segments of 4 frames: a few complete segments, and often one being written.
  "$ultron" encode -i - -o k.ult --max-segment 4 < k.fifo 2> enc.err &
  encoder=$!
  # The header is written before the first frame is read; kill after it, at a
  # random moment 0-700 ms later.
  for _ in $(seq 1 6000); do [ -s k.ult ] && break; sleep 0.005; done
  [ -s k.ult ] || fail "the encoder wrote no header in 30 s"
  sleep "0.$(printf '%03d' $((RANDOM % 700)))"
  kill -KILL "$encoder"
  wait "$encoder" 2> /dev/null || true
  kill "$producer" 2> /dev/null || true
  wait "$producer" 2> /dev/null || true

  # What the encoder said it had written and flushed before it died.
  reported=$(grep -c '^segment [0-9]*: frames' enc.err || true)
  "$ultron" info k.ult > info.txt || fail "info failed on the killed file"
  # Segments, frames, and where the last complete chunk ends (the stream
  # header's end, 8 + 16 + 38, when no segment is complete); every row must
  # be segment i numbered i with a good checksum. (awk, not python: this runs
  # many times and must stay fast.)
  read -r segments frames data_end bad < <(awk '
    $1 ~ /^[0-9]+$/ && NF >= 9 { n++; end = $3 + $4; f += $5; if ($1 != $2 || $1 != n - 1 || $NF != "ok") bad++ }
    END { print n + 0, f + 0, n ? end : 62, bad + 0 }' info.txt)
  [ "$bad" = 0 ] || fail "the segments found are not 0..n-1, all valid: $(cat info.txt)"
  grep -q "^total: $segments segments, $frames frames" info.txt || fail "info rows and total disagree: $(cat info.txt)"
  grep -q "not closed" info.txt && has_footer=False || has_footer=True
  [ "$has_footer" = False ] || fail "a killed encoder left a footer"
  [ "$segments" -ge "$reported" ] || fail "$reported segments reported written, $segments in the file"

  # Every complete segment decodes; exit 1 for the missing footer, which a
  # torn last chunk explains when there is one.
  rc=0
  "$ultron" decode -i k.ult -o out 2> dec.err || rc=$?
  decoded=$(ls out 2> /dev/null | wc -l)
  [ "$decoded" = "$frames" ] || fail "decoded $decoded frames of $frames: $(cat dec.err)"
  size=$(stat -c %s k.ult)
  [ "$rc" = 1 ] || fail "decode of a file without footer: exit $rc"
  if grep -q "k.ult: no footer: the stream was not closed" dec.err; then
    clean=$((clean + 1))
  else
    torn=$((torn + 1))
    grep -q "incomplete chunk\|the file ends at byte $size" dec.err || fail "decode of a torn file: $(cat dec.err)"
  fi

  # Repair keeps every complete segment; the repaired file verifies and decodes the same frames.
  "$ultron" verify --repair k.ult > repair.txt || fail "repair failed: $(cat repair.txt)"
  grep -q "^k.ult: repaired: $segments segments, $frames frames kept; $((size - data_end)) bytes cut after byte $data_end; index and footer added$" repair.txt ||
    fail "repair: $(cat repair.txt) (want $segments segments, $frames frames, cut after $data_end of $size)"
  "$ultron" verify k.ult > /dev/null || fail "the repaired file does not verify"
  "$ultron" decode -i k.ult -o out2 2> /dev/null || fail "the repaired file does not decode cleanly"
  [ "$(ls out2 | wc -l)" = "$frames" ] || fail "the repaired file decodes to $(ls out2 | wc -l) frames, want $frames"
  [ "$frames" = 0 ] || diff -r out out2 > /dev/null || fail "frames differ after repair"
done
elapsed=$((SECONDS - start))
# A segment chunk goes out in one write(), which SIGKILL does not split on a
# regular file: the file usually ends between chunks. (Torn chunks are made
# on purpose in tests/container/repair_test.cpp.)
echo "kill test: $runs runs in $elapsed s: $torn ended inside a chunk, $clean between chunks"
echo PASS
