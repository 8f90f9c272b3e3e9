#!/usr/bin/env bash
# Live streaming as a user runs it: PLY frames over pipes and TCP (random
# writes, pauses, a producer that dies), a consumer that stalls, dropping,
# SIGTERM on a silent producer, SIGKILL mid-stream, decode --follow of a file
# being written, and frames coming out of a pipeline while it still runs.
# The TCP peers are tests/cli/live_peer.cpp (Python starts slowly on a loaded
# machine; it only parses the PLY stream of the last step).
set -euo pipefail
ultron=$1 work=$2 peer=$3
# The encoder's memory bound during a stall, in kB (sanitizer builds pass more:
# shadow memory and ASan's quarantine of freed blocks).
rss_bound_kb=${4:-65536}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
producer="$peer send"
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
# Background processes: killed on the way out, so none outlives the test.
pids=()
# The files some steps' helpers wait for are made too, so that none waits on.
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2> /dev/null || true; done
  touch go release 2> /dev/null || true
}
trap cleanup EXIT
t0=$(date +%s%N)
step() { echo "[$((($(date +%s%N) - t0) / 1000000)) ms] $*"; }

# wait_for SECONDS COMMAND...: polls COMMAND until it succeeds; false after SECONDS.
wait_for() {
  local deadline=$(($(date +%s%N) + $1 * 1000000000))
  shift
  until "$@"; do
    [ "$(date +%s%N)" -lt "$deadline" ] || return 1
    sleep 0.05
  done
}
alive() { kill -0 "$1" 2> /dev/null; }
gone() { ! kill -0 "$1" 2> /dev/null; }
# The port an encoder listening on tcp://127.0.0.1:0 announced on stderr.
port_in() { sed -n 's/^ultron encode: listening on tcp:\/\/127.0.0.1:\([0-9]*\)$/\1/p' "$1"; }
has_port() { [ -n "$(port_in "$1")" ]; }
lines_in() { [ -e "$1" ] && [ "$(wc -l < "$1")" -ge "$2" ]; }  # FILE has at least N lines
# same_frames DIR_A DIR_B: the same files, byte for byte.
same_frames() { diff -rq "$1" "$2" > /dev/null || fail "$2 differs from $1: $(diff -rq "$1" "$2" | head -3)"; }
# closed_with FILE FRAMES: index and footer valid, FRAMES frames.
closed_with() {
  "$ultron" info "$1" > "$1.info" || fail "info $1: $(cat "$1.info")"
  grep -q "^$1: .*, closed (index and footer valid)$" "$1.info" || fail "$1 is not closed: $(head -1 "$1.info")"
  grep -q "^total: [0-9]* segments, $2 frames," "$1.info" || fail "$1: want $2 frames: $(grep '^total' "$1.info")"
}

step "the reference: the file path"
"$ultron" synth --kind constant --frames 24 --detail 0.2 -o input 2> /dev/null
cat input/*.ply > stream.ply  # a PLY stream is the frame files end to end
"$ultron" encode -i input -o ref.ult --max-segment 5 -q
"$ultron" decode -i ref.ult -o ref 2> /dev/null

step "pipes end to end give the file path's frames"
"$ultron" synth --kind constant --frames 24 --detail 0.2 -o - | "$ultron" encode -i - -o - --max-segment 5 -q |
  "$ultron" decode -i - -o piped 2> /dev/null
same_frames ref piped

step "TCP, the encoder listening: random-sized writes with random pauses"
"$ultron" encode -i tcp://127.0.0.1:0 -o listen.ult --max-segment 5 2> listen.err & enc=$!; pids+=($enc)
wait_for 10 has_port listen.err || fail "no listening line: $(cat listen.err)"
$producer stream.ply --connect "127.0.0.1:$(port_in listen.err)" --seed 7 --max-write 3000 --max-pause-us 2000
wait "$enc" || fail "encode -i tcp:// failed: $(cat listen.err)"
"$ultron" decode -i listen.ult -o listen 2> /dev/null
same_frames ref listen

step "TCP, the producer listening (tcp-connect://)"
$producer stream.ply --listen port.txt --seed 8 --max-write 50000 --max-pause-us 3000 & prod=$!; pids+=($prod)
wait_for 10 test -s port.txt || fail "the producer did not listen"
"$ultron" encode -i "tcp-connect://127.0.0.1:$(cat port.txt)" -o connect.ult --max-segment 5 -q
wait "$prod"
"$ultron" decode -i connect.ult -o connect 2> /dev/null
same_frames ref connect

# An encoder listening for a producer that stops inside a frame ($2: how, as
# live_peer options): it exits non-zero with one line that matches $3, and
# $1.ult is closed with the frames before the one the line names, exactly
# those of the same files encoded from disk. Sets `kept` to how many.
ends_inside_a_frame() {
  local name=$1 how=$2 pattern=$3
  "$ultron" encode -i tcp://127.0.0.1:0 -o "$name.ult" --max-segment 5 -q 2> "$name.err" & enc=$!; pids+=($enc)
  wait_for 10 has_port "$name.err" || fail "$name: no listening line: $(cat "$name.err")"
  # shellcheck disable=SC2086
  $producer stream.ply --connect "127.0.0.1:$(port_in "$name.err")" $how --max-write 4000 || true
  if wait "$enc"; then fail "$name: encode exited 0 after the producer stopped inside a frame"; fi
  grep -v '^ultron encode: listening' "$name.err" > "$name.msg" || true
  [ "$(wc -l < "$name.msg")" = 1 ] || fail "$name: not one line: $(cat "$name.msg")"
  grep -q "$pattern" "$name.msg" || fail "$name: message: $(cat "$name.msg")"
  local k
  kept=$(sed 's/^.* frame \([0-9]*\): .*$/\1/' "$name.msg")
  if [ "$kept" -gt 0 ]; then
    closed_with "$name.ult" "$kept"
    mkdir "${name}_input" && for ((k = 0; k < kept; ++k)); do cp "$(printf 'input/frame_%05d.ply' "$k")" "${name}_input/"; done
    "$ultron" encode -i "${name}_input" -o "${name}_ref.ult" --max-segment 5 -q
    "$ultron" decode -i "${name}_ref.ult" -o "${name}_ref" 2> /dev/null
    "$ultron" decode -i "$name.ult" -o "${name}_out" 2> /dev/null
    same_frames "${name}_ref" "${name}_out"
  fi
}

step "a producer that dies inside frame 7: frames 0-6 kept and indexed, one line, exit 1"
ends_inside_a_frame died "--die-in-frame 7" "^ultron: tcp://127.0.0.1:[0-9]* frame 7: byte [0-9]*: stream ended inside"
[ "$kept" = 7 ] || fail "died: $kept frames kept, want 7"

step "a producer that resets the connection inside frame 4: the frames that arrived kept and indexed, one line, exit 1"
# A reset makes the kernel drop what it had received and the encoder had not
# read yet, so the stream ends in frame 4 or earlier, maybe between two frames:
# still an error, as the encoder cannot tell what was lost.
ends_inside_a_frame reset "--reset-in-frame 4" "^ultron: tcp://127.0.0.1:[0-9]* frame [0-4]: read failed: connection reset by peer$"
echo "  $kept frames kept: $(cat reset.msg)"

step "--from-segment on a stream starts at segment 2 (frame 10)"
"$ultron" decode -i - -o from2 --from-segment 2 < ref.ult 2> /dev/null
[ "$(ls from2 | head -1)" = frame_00010.ply ] && [ "$(ls from2 | wc -l)" = 14 ] || fail "from-segment 2: $(ls from2)"

step "-o tcp:// pushes the file path's bytes to a listener"
$peer receive sink_port.txt pushed.ult & sink=$!; pids+=($sink)
wait_for 10 test -s sink_port.txt || fail "the listener did not start"
"$ultron" encode -i input -o "tcp://127.0.0.1:$(cat sink_port.txt)" --max-segment 5 -q
wait "$sink"
cmp -s ref.ult pushed.ult || fail "-o tcp:// bytes differ from the file's"

step "a consumer that stalls 2 s: the producer is held back, memory bounded, nothing lost"
# 80 frames of 370 kB: 30 MB of PLY, far more than the pipes and the queue hold.
mkfifo frames.fifo ult.fifo
"$ultron" synth --kind constant --frames 80 -o - > frames.fifo & synth=$!; pids+=($synth)
"$ultron" encode -i - -o - --max-segment 10 -q < frames.fifo > ult.fifo & enc=$!; pids+=($enc)
# The reader starts once the checks are done (the file `go`), not after a
# fixed time that a loaded machine could spend before the checks.
{ wait_for 600 test -e go; exec cat; } < ult.fifo > stalled.ult & reader=$!; pids+=($reader)
max_rss=0
for _ in $(seq 15); do
  sleep 0.1
  rss=$(awk '/^VmRSS/ {print $2}' "/proc/$enc/status" 2> /dev/null || echo 0)
  [ "${rss:-0}" -gt "$max_rss" ] && max_rss=$rss
done
alive "$synth" || fail "the producer finished during the stall: no back-pressure"
[ "$max_rss" -lt "$rss_bound_kb" ] || fail "encoder RSS ${max_rss} kB during the stall (bound ${rss_bound_kb} kB)"
touch go
wait "$enc" || fail "encode failed after the stall"
wait "$reader"
closed_with stalled.ult 80
echo "  encoder RSS during the stall: at most ${max_rss} kB"

step "--on-overflow drop: a producer faster than the encoder, a queue of 2"
# Made beforehand and read from the page cache: a producer many times faster
# than the encoder whatever the scheduler does.
"$ultron" synth --kind constant --frames 60 -o - > drop_in.ply
cat drop_in.ply |
  "$ultron" encode -i - -o dropped.ult --queue 2 --on-overflow drop --max-segment 10 2> dropped.err
grep -q "^ultron encode: warning: 1 frame(s) dropped so far" dropped.err || fail "no drop warning: $(cat dropped.err)"
n=$(sed -n 's/.*, \([0-9]*\) of 60 frames dropped (queue full).*/\1/p' dropped.err)
[ -n "$n" ] && [ "$n" -gt 0 ] || fail "no drop count in the summary: $(cat dropped.err)"
"$ultron" verify dropped.ult > /dev/null || fail "dropped.ult does not verify"
closed_with dropped.ult $((60 - n))
echo "  $n of 60 frames dropped"

step "SIGTERM while the producer on stdin is silent: closed and finalized at once"
mkfifo term.fifo
{ cat input/frame_0000[0-6].ply; exec sleep 60; } > term.fifo & prod=$!; pids+=($prod)
"$ultron" encode -i - -o term.ult --max-segment 5 --log-decisions term.log < term.fifo 2> term.err & enc=$!; pids+=($enc)
# The decision log has a line per frame the encoder took: all 7 (frames 5-6 in the open segment).
wait_for 20 lines_in term.log 8 || fail "the 7 frames were not all read: $(cat term.err)"
kill -TERM "$enc"
wait_for 5 gone "$enc" || fail "encode still running 5 s after SIGTERM"
wait "$enc" || fail "encode exited non-zero after SIGTERM: $(cat term.err)"
kill "$prod"
grep -q "(stopped by signal)" term.err || fail "summary: $(cat term.err)"
closed_with term.ult 7

step "SIGTERM twice at once, as a supervisor relays it to its group: one stop; later, the second ends it"
# GNU timeout sends the signal it gets to the encoder and then to its whole
# group: two signals microseconds apart, which are one request (QA: they
# counted as the second Ctrl-C that ends the process at once, and the open
# segment was lost). The encoder writes to a consumer that reads only once
# `go` exists, so that its stop takes as long as the test needs; the signals
# are 20 ms apart, so that they cannot merge into one.
# The process is asleep in a write to a full pipe (wchan: pipe_write, or
# anon_pipe_write on newer kernels), not merely starved of CPU (review).
blocked_on_pipe() { grep -q "pipe_write" "/proc/$1/wchan" 2> /dev/null; }
relayed_stop() {  # SECONDS between the two signals; leaves the encoder's exit code in rc
  rm -f blocked.fifo go
  mkfifo blocked.fifo
  { wait_for 600 test -e go; cat; } < blocked.fifo > relayed.ult & reader=$!; pids+=($reader)
  "$ultron" encode -i relay_in -o - --max-segment 5 > blocked.fifo 2> relayed.err & enc=$!; pids+=($enc)
  # Once the pipe is full the encoder blocks: its stop then waits on the consumer.
  wait_for 20 grep -q "^segment 3:" relayed.err || fail "no segments written: $(cat relayed.err)"
  wait_for 20 blocked_on_pipe "$enc" || fail "the encoder never blocked: $(cat relayed.err)"
  grep -q "^segment 17:" relayed.err && fail "the pipe took every segment: $(cat relayed.err)"
  kill -TERM "$enc"
  sleep "$1"
  kill -TERM "$enc" 2> /dev/null || true
  sleep 0.3
  touch go
  wait_for 10 gone "$enc" || fail "encode still running after two SIGTERMs $1 s apart"
  wait "$enc" && rc=0 || rc=$?
  wait "$reader" || true
}
"$ultron" synth --kind constant --frames 90 --detail 0.2 -o relay_in 2> /dev/null  # more than a pipe holds
relayed_stop 0.02
[ "$rc" = 0 ] || fail "two SIGTERMs 20 ms apart: exit $rc, want 0: $(cat relayed.err)"
grep -q "(stopped by signal)" relayed.err || fail "summary: $(cat relayed.err)"
"$ultron" info relayed.ult | grep -q "closed (index and footer valid)" || fail "relayed.ult is not closed"
relayed_stop 1.5
[ "$rc" = 143 ] || fail "a second SIGTERM 1.5 s after the first: exit $rc, want 143 (ended by the signal)"

step "SIGTERM while the producer on TCP is silent"
"$ultron" encode -i tcp://127.0.0.1:0 -o term_tcp.ult --max-segment 5 --log-decisions term_tcp.log 2> term_tcp.err &
enc=$!; pids+=($enc)
wait_for 10 has_port term_tcp.err || fail "no listening line"
$producer stream.ply --connect "127.0.0.1:$(port_in term_tcp.err)" --quiet-after 60 & prod=$!; pids+=($prod)
wait_for 20 lines_in term_tcp.log 25 || fail "the 24 frames were not all read: $(cat term_tcp.err)"
kill -TERM "$enc"
wait_for 5 gone "$enc" || fail "encode -i tcp:// still running 5 s after SIGTERM"
wait "$enc" || fail "encode -i tcp:// exited non-zero after SIGTERM: $(cat term_tcp.err)"
kill "$prod"
closed_with term_tcp.ult 24

step "--max-segment 3s on arrival times: a quiet producer's segment is written when its time is up"
# Frames without `comment time` get their arrival time. 3 s, so that a loaded
# machine's pause between frames 0 and 2 does not split them; the producer
# stays quiet for 60 s, so the segment is closed by its time, not the end.
mkfifo quiet.fifo
$producer stream.ply --stdout --untimed --count 3 --quiet-after 60 > quiet.fifo & prod=$!; pids+=($prod)
"$ultron" encode -i - -o quiet.ult --max-segment 3s < quiet.fifo 2> quiet.err & enc=$!; pids+=($enc)
wait_for 30 grep -q "^segment 0: frames 0-2" quiet.err || fail "the quiet producer's segment stayed open: $(cat quiet.err)"
kill -TERM "$enc"
wait "$enc" || fail "encode after SIGTERM: $(cat quiet.err)"
kill "$prod"

step "SIGKILL mid-stream: the file reads up to its last complete segment; verify --repair completes it"
"$ultron" synth --kind constant --frames 90 --detail 0.2 --realtime --fps 30 -o - 2> /dev/null |
  "$ultron" encode -i - -o killed.ult --max-segment 5 2> killed.err & enc=$!; pids+=($enc)
wait_for 20 grep -q "^segment 2:" killed.err || fail "segment 2 never written: $(cat killed.err)"
kill -KILL "$enc"
wait "$enc" 2> /dev/null || true
if "$ultron" verify killed.ult > killed.verify 2>&1; then fail "a killed writer's file verified without repair"; fi
"$ultron" decode -i killed.ult -o killed 2> /dev/null || true
k=$(ls killed | wc -l)
[ "$k" -ge 15 ] && [ $((k % 5)) = 0 ] || fail "killed.ult decodes to $k frames"
"$ultron" verify --repair killed.ult > /dev/null || fail "repair failed"
"$ultron" verify killed.ult > /dev/null || fail "the repaired file does not verify"
closed_with killed.ult "$k"

step "decode --follow of a file being written: frames out before the writer ends, stops at the footer"
# The producer's end waits for the file `release`, so that the writer is
# still running when the follower is checked, however slow the follower was.
{ "$ultron" synth --kind constant --frames 60 --detail 0.2 --realtime --fps 30 -o - 2> /dev/null; wait_for 600 test -e release; } |
  "$ultron" encode -i - -o live.ult --max-segment 10 -q & writer=$!; pids+=($writer)
wait_for 10 test -s live.ult || fail "live.ult not created"
"$ultron" decode --follow -i live.ult -o followed --idle-timeout 20 2> /dev/null & follower=$!; pids+=($follower)
wait_for 20 test -e followed/frame_00009.ply || fail "no frame followed"
alive "$writer" || fail "the writer had finished before the first segment was followed"
touch release
wait "$writer"
wait_for 10 gone "$follower" || fail "decode --follow did not stop at the footer"
wait "$follower" || fail "decode --follow failed"
"$ultron" decode -i live.ult -o final 2> /dev/null
same_frames final followed

step "decode --follow of a file a restarted encode rewrites: the new stream follows the old one's frames"
# A writer that died mid-segment, then restarted on the same path: the file is
# truncated in place and grows again with another stream. The follower must
# decode it from its start, as a pipe gives a restarted stream (QA: it read on
# from its old offset, splicing the two or waiting forever).
"$ultron" synth --kind constant --frames 12 --detail 0.1 -o restart_in 2> /dev/null
"$ultron" encode -i restart_in -o restart.ult --max-segment 4 -q
head -c "$(($(stat -c %s ref.ult) / 2))" ref.ult > died.ult
cp died.ult rewritten.ult
"$ultron" decode --follow -i rewritten.ult -o rewritten --idle-timeout 20 2> rewritten.err & follower=$!; pids+=($follower)
wait_for 20 test -e rewritten/frame_00004.ply || fail "the first segment was not followed: $(cat rewritten.err)"
: > rewritten.ult
wait_for 20 grep -q "^ultron decode: rewritten.ult was rewritten after [0-9]* bytes" rewritten.err ||
  fail "the rewrite was not noticed: $(cat rewritten.err)"
cat restart.ult >> rewritten.ult
wait_for 20 gone "$follower" || fail "decode --follow did not stop at the new stream's footer"
wait "$follower" && rc=0 || rc=$?
cat died.ult restart.ult | "$ultron" decode -i - -o chained 2> /dev/null && want=0 || want=$?
[ "$rc" = "$want" ] || fail "exit $rc after the rewrite, $want for the same bytes on a pipe: $(cat rewritten.err)"
same_frames chained rewritten
# The new stream shorter than what the old torn chunk still lacked: the old
# stream ends where it was cut, it does not wait for bytes of the new one
# (review); then the new stream grows past the old length between two polls,
# which only the last bytes read, no longer there, tell.
seg2=$("$ultron" info ref.ult --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["segments"][2]["offset"])')
"$ultron" synth --kind constant --frames 3 --detail 0.05 -o tiny_in 2> /dev/null
"$ultron" encode -i tiny_in -o tiny.ult -q
head -c "$((seg2 + 100))" ref.ult > rewritten2.ult
"$ultron" decode --follow -i rewritten2.ult -o rewritten2 --idle-timeout 20 2> rewritten2.err & follower=$!; pids+=($follower)
wait_for 20 test -e rewritten2/frame_00009.ply || fail "the first two segments were not followed: $(cat rewritten2.err)"
: > rewritten2.ult
wait_for 20 grep -q "was rewritten after" rewritten2.err || fail "the rewrite was not noticed: $(cat rewritten2.err)"
cat tiny.ult >> rewritten2.ult
wait_for 20 gone "$follower" || fail "decode --follow waited for the torn chunk: $(cat rewritten2.err)"
wait "$follower" && rc=0 || rc=$?
[ "$rc" = 1 ] && [ "$(ls rewritten2 | wc -l)" = 13 ] || fail "after a short rewrite: exit $rc, $(ls rewritten2 | wc -l) frames: $(cat rewritten2.err)"
tiny_end=$("$ultron" info tiny.ult --json | python3 -c 'import json,sys; s=json.load(sys.stdin)["segments"][-1]; print(s["offset"] + s["size"])')
head -c "$tiny_end" tiny.ult > rewritten3.ult  # its segment, no footer: still being written
"$ultron" decode --follow -i rewritten3.ult -o rewritten3 --idle-timeout 20 2> rewritten3.err & follower=$!; pids+=($follower)
wait_for 20 test -e rewritten3/frame_00002.ply || fail "tiny.ult was not followed: $(cat rewritten3.err)"
sleep 0.2
cp ref.ult rewritten3.ult  # in place, at once, longer than tiny.ult: no shorter moment to see
wait_for 20 gone "$follower" || fail "decode --follow did not stop at ref.ult's footer: $(cat rewritten3.err)"
# tiny.ult had no footer: said, exit 1, as for the same file alone (QA: exit 0).
wait "$follower" && rc=0 || rc=$?
[ "$rc" = 1 ] && grep -q "rewritten3.ult (before it was rewritten): no footer: the stream was not closed" rewritten3.err || fail "the unclosed stream before the rewrite: exit $rc, $(cat rewritten3.err)"
grep -q "was rewritten after" rewritten3.err || fail "a rewrite that grew past the old length was not noticed: $(cat rewritten3.err)"
[ "$(ls rewritten3 | wc -l)" = 27 ] || fail "tiny.ult then ref.ult: $(ls rewritten3 | wc -l) frames, want 3 + 24"

step "a PLY stream out of a live pipeline: frames come out while it still runs"
# The producer sends the first segment's frames (0-4) and the rest only once
# those five are out of the decoder: proof by order, not by a clock.
"$ultron" synth --kind constant --frames 60 --detail 0.2 -o pipeline_in 2> /dev/null
{
  cat pipeline_in/frame_0000[0-4].ply
  wait_for 120 lines_in out_times.txt 5 || exit 0
  ls pipeline_in/*.ply | tail -n +6 | xargs cat
} | "$ultron" encode -i - -o - --max-segment 5 -q | "$ultron" decode -i - -o - |
  python3 "$here/ply_stream_times.py" > out_times.txt
[ "$(wc -l < out_times.txt)" = 60 ] ||
  fail "$(wc -l < out_times.txt) frames out of the pipeline (5 before the producer went on, then the rest)"
step PASS
