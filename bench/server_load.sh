#!/usr/bin/env bash
# Load benchmark of ultron-server on loopback (not a ctest test): N concurrent
# clients (default 1000) streaming a file, then a live file as it is written
# (every byte from the start), then a live splice (?from_segment=latest),
# each client checking every byte against the source. Reports throughput,
# time to first segment, segment delivery delay after append, server RSS.
# The live file gets one segment every 0.2 s (10 frames: 50 fps, 1000 x 5 MB/s).
# usage: bench/server_load.sh [BUILD_DIR] [CLIENTS]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
clients=${2:-1000}
bin=$build/bin
for exe in ultron ultron-server ultron-server-load; do
  [ -x "$bin/$exe" ] || { echo "server_load: $bin/$exe missing (build first)" >&2; exit 1; }
done

# Each side holds one descriptor per client (and the server a few more).
need=$((clients + 256))
if [ "$(ulimit -n)" != unlimited ] && [ "$(ulimit -n)" -lt "$need" ]; then
  ulimit -n "$need" 2> /dev/null || ulimit -n "$(ulimit -Hn)"
  [ "$(ulimit -n)" -ge "$need" ] || { echo "server_load: ulimit -n is $(ulimit -n), need $need" >&2; exit 1; }
fi
echo "ulimit -n: $(ulimit -n)"

work=$(mktemp -d "${TMPDIR:-/tmp}/ultron_load.XXXXXX")
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
cd "$work"
mkdir root

# 300 frames of the sample at full detail, 30 segments of 10 frames.
"$bin/ultron" synth --kind constant --frames 300 -o frames > /dev/null 2>&1
"$bin/ultron" encode -i frames -o src.ult --max-segment 10 -q
cp src.ult root/x.ult
echo "file: $(stat -c %s src.ult) bytes, $("$bin/ultron" info src.ult --json | python3 -c 'import json,sys; print(len(json.load(sys.stdin)["segments"]))') segments"

"$bin/ultron-server" --root root --listen 127.0.0.1:0 --log none --max-connections $((clients + 64)) \
  --refresh-interval 0.1 --poll-interval 0.02 --live-timeout 5 ${ULTRON_SERVER_OPTS:-} 2> server.err &
server=$!
pids+=("$server")
for _ in $(seq 200); do grep -q "on http://" server.err 2> /dev/null && break; sleep 0.05; done
port=$(sed -n 's|.*on http://127.0.0.1:\([0-9]*\)/$|\1|p' server.err)
[ -n "$port" ] || { cat server.err >&2; exit 1; }
rss() { awk '/VmRSS/ {printf "%.1f MB", $2 / 1024}' "/proc/$server/status"; }
cpu() { awk -v hz="$(getconf CLK_TCK)" '{printf "%.2f s", ($14 + $15) / hz}' "/proc/$server/stat"; }
echo "server RSS idle: $(rss)"

status=0
load() {
  "$bin/ultron-server-load" --port "$port" --clients "$clients" --server-pid "$server" --timeout 60 "$@" || status=1
  echo "server CPU so far: $(cpu)"
}

load --label file --path /x.ult --expect src.ult

live() {  # name, load options...: replays src.ult into root/NAME, one segment every 0.2 s
  local name=$1
  shift
  python3 "$root/bench/ult_replay.py" src.ult "root/$name" "$name.times" 0.2 &
  pids+=($!)
  for _ in $(seq 400); do
    curl -sS --max-time 5 "http://127.0.0.1:$port/$name/index.json" 2> /dev/null | grep -q '"number":' && break
    sleep 0.02
  done
  load --segment-times "$name.times" --expect src.ult "$@"
  wait "${pids[-1]}"
  cmp -s src.ult "root/$name" || { echo "the replay of $name is not the source" >&2; status=1; }
}
live live.ult --label live --path /live.ult
live live2.ult --label live-latest --path '/live2.ult?from_segment=latest' --mode splice
echo "server RSS after: $(rss); peak over the run: $(awk '/VmHWM/ {printf "%.1f MB", $2 / 1024}' "/proc/$server/status")"
kill -TERM "$server"
wait "$server" || status=1
exit $status
