#!/usr/bin/env bash
# ultron-server on loopback, driven by curl, raw sockets (http_probe.py) and
# `ultron decode -i http://...`: the whole file, ranges, HEAD, validators,
# splices, index.json, 404s for traversal, limits, slow and vanishing
# clients, keep-alive and pipelining, a live file that grows during the
# requests, and a graceful stop with a live response in flight.
set -euo pipefail
server=$1 ultron=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
probe="python3 $here/http_probe.py"
rm -rf "$work" && mkdir -p "$work" && cd "$work"
source "$here/server_test_lib.sh"

# ---- the files: x.ult (5 segments of 8 frames), a copy in a subdirectory, a damaged copy, a large
# file for the slow clients, and links in and out of the root.
"$ultron" synth --kind constant --frames 40 --detail 0.2 -o frames
mkdir -p root/sub
"$ultron" encode -i frames -o root/x.ult --max-segment 8 -q
cp root/x.ult root/sub/y.ult
# bad.ult: x.ult with a byte of segment 2 flipped.
seg2=$("$ultron" info root/x.ult --json | python3 -c 'import json, sys; print(json.load(sys.stdin)["segments"][2]["offset"])')
python3 - "$seg2" <<'PY'
import sys
b = bytearray(open("root/x.ult", "rb").read())
b[int(sys.argv[1]) + 40] ^= 0x10
open("root/bad.ult", "wb").write(b)
PY
head -c $((64 << 20)) /dev/zero > root/big.ult
echo secret > outside.ult
ln -s ../outside.ult root/escape.ult
ln -s x.ult root/alias.ult
echo notes > root/notes.txt
: > root/empty.ult
size=$(stat -c %s root/x.ult)
"$ultron" decode -i root/x.ult -o ref 2> /dev/null

# ---- a bad command line: one line, exit 2, as for ultron.
for args in "--root root --no-such-option" "--root root --idle-timeout -1" "--listen 127.0.0.1:0" \
  "--root root --listen 127.0.0.1:99999" "--root root --max-connections 0" "--root root --idle-timeout 0" \
  "--root root --header-timeout 0" "--root root --idle-timeout 0.0000001" "--root root --max-target 0" \
  "--root root --max-header-bytes 255" "--root root --max-connections 0x10" "--root root --idle-timeout 0x1p-4"; do
  rc=0
  # shellcheck disable=SC2086
  "$server" $args 2> bad.err || rc=$?
  [ "$rc" = 2 ] || fail "ultron-server $args: exit $rc, want 2: $(cat bad.err)"
  [ "$(wc -l < bad.err)" = 1 ] || fail "ultron-server $args: not one line: $(cat bad.err)"
  grep -q '^ultron-server: ' bad.err || fail "ultron-server $args: $(cat bad.err)"
done

start_server "$server" root --refresh-interval 0.2 --poll-interval 0.05 --header-timeout 2 --idle-timeout 2 --live-timeout 3 --max-connections 16
status() { "${curl[@]}" -o /dev/null -w '%{http_code}' "$@"; }
# Where it serves is said on stderr too, not only in the --log file.
grep -q "^ultron-server: serving .* on http://127.0.0.1:$port/$" server.err || fail "no start line on stderr: $(cat server.err)"
# A host name to listen on.
"$server" --root root --listen localhost:0 --log none 2> lh.err &
lh=$!
pids+=("$lh")
for _ in $(seq 200); do grep -q "on http://" lh.err && break; sleep 0.05; done
lh_url=$(sed -n 's|^ultron-server: serving .* on \(http://127.0.0.1:[0-9]*\)/$|\1|p' lh.err)
[ -n "$lh_url" ] && [ "$(status "$lh_url/x.ult")" = 200 ] || fail "--listen localhost:0: $(cat lh.err)"
kill "$lh"
header() { grep -i "^$1:" | head -1 | cut -d' ' -f2- | tr -d '\r'; }

# ---- the whole file, HEAD, validators.
"${curl[@]}" -D full.h -o full.ult "$url/x.ult"
cmp -s full.ult root/x.ult || fail "GET /x.ult differs from the file"
grep -q "^HTTP/1.1 200 " full.h || fail "status: $(head -1 full.h)"
[ "$(header content-length < full.h)" = "$size" ] || fail "Content-Length: $(cat full.h)"
[ "$(header accept-ranges < full.h)" = bytes ] || fail "no Accept-Ranges"
etag=$(header etag < full.h)
[ -n "$etag" ] && [ -n "$(header last-modified < full.h)" ] || fail "no ETag or Last-Modified: $(cat full.h)"
"${curl[@]}" -I "$url/x.ult" > head.h
grep -q "^HTTP/1.1 200 " head.h && [ "$(header content-length < head.h)" = "$size" ] || fail "HEAD: $(cat head.h)"
[ "$(header etag < head.h)" = "$etag" ] || fail "HEAD ETag differs"
[ "$(status -H "If-None-Match: $etag" "$url/x.ult")" = 304 ] || fail "If-None-Match did not give 304"
"${curl[@]}" -o alias.ult "$url/alias.ult" && cmp -s alias.ult root/x.ult || fail "a link inside the root"
"${curl[@]}" -o y.ult "$url/sub/y.ult" && cmp -s y.ult root/x.ult || fail "a file in a subdirectory"

# ---- ranges: first bytes, suffix, middle, open-ended, unsatisfiable, several, If-Range.
check_range() {  # range, first, length
  "${curl[@]}" -D r.h -o r.bin -H "Range: bytes=$1" "$url/x.ult"
  grep -q "^HTTP/1.1 206 " r.h || fail "Range $1: $(head -1 r.h)"
  [ "$(header content-range < r.h)" = "bytes $2-$(($2 + $3 - 1))/$size" ] || fail "Range $1: $(header content-range < r.h)"
  cmp -s <(tail -c +$(($2 + 1)) root/x.ult | head -c "$3") r.bin || fail "Range $1: wrong bytes"
}
check_range 0-99 0 100
check_range -32 $((size - 32)) 32
check_range 1000-1999 1000 1000
check_range 40000- 40000 $((size - 40000))
check_range 0-999999 0 "$size"
"${curl[@]}" -D r.h -o r.bin -H "Range: bytes=$size-" "$url/x.ult"
grep -q "^HTTP/1.1 416 " r.h && [ "$(header content-range < r.h)" = "bytes */$size" ] || fail "416: $(cat r.h)"
[ "$(status -H 'Range: bytes=0-1,5-6' "$url/x.ult")" = 200 ] || fail "several ranges should give the whole file"
[ "$(status -H 'Range: bytes=0-9' -H 'If-Range: "other"' "$url/x.ult")" = 200 ] || fail "If-Range mismatch"
[ "$(status -H 'Range: bytes=0-9' -H "If-Range: $etag" "$url/x.ult")" = 206 ] || fail "If-Range match"

# ---- splices and index.json: byte for byte what `ultron cut` writes.
"$ultron" cut root/x.ult --segments 2: -o cut2.ult 2> /dev/null
"${curl[@]}" -D s.h -o from2.ult "$url/x.ult?from_segment=2"
cmp -s from2.ult cut2.ult || fail "?from_segment=2 differs from ultron cut --segments 2:"
splice_etag=$(header etag < s.h)
[ "$(status -H "If-None-Match: $splice_etag" "$url/x.ult?from_segment=2")" = 304 ] || fail "a splice's own ETag did not give 304"
[ "$(status -H "If-None-Match: $splice_etag" "$url/x.ult?from_segment=1")" = 200 ] || fail "another splice's ETag gave $(status -H "If-None-Match: $splice_etag" "$url/x.ult?from_segment=1")"
[ "$(status -H "If-None-Match: $etag" "$url/x.ult?from_segment=2")" = 200 ] || fail "the file's ETag matched a splice"
[ "$(header content-length < s.h)" = "$(stat -c %s cut2.ult)" ] || fail "splice Content-Length"
"$ultron" verify from2.ult > /dev/null || fail "the splice does not verify"
"$ultron" cut root/x.ult --segments 1:2 -o cut12.ult 2> /dev/null
"${curl[@]}" -o s12.ult "$url/x.ult?segments=1:2" && cmp -s s12.ult cut12.ult || fail "?segments=1:2"
"${curl[@]}" -o latest.ult "$url/x.ult?from_segment=latest"
"$ultron" info latest.ult --json | python3 -c "
import json, sys
d = json.load(sys.stdin)
assert d['has_footer'] and [s['number'] for s in d['segments']] == [4], d" || fail "?from_segment=latest"
[ "$(status "$url/x.ult?from_segment=9")" = 404 ] || fail "a segment the file lacks"
[ "$(status "$url/x.ult?from_segment=x")" = 400 ] || fail "a bad query"
"${curl[@]}" -D i.h -o index.json "$url/x.ult/index.json"
[ "$(header content-type < i.h)" = application/json ] || fail "index.json type"
"$ultron" info root/x.ult --json > info.json
python3 - <<'PY' || fail "index.json does not match ultron info"
import json
i, f = json.load(open("index.json")), json.load(open("info.json"))
assert i["closed"] and not i["live"] and i["bytes"] == f["bytes"] and i["frames"] == f["frames"], i
assert i["prefix_size"] == f["segments"][0]["offset"], i
keys = ["number", "offset", "size", "first_frame", "frames", "first_timestamp"]
assert [[s[k] for k in keys] for s in i["segments"]] == [[s[k] for k in keys] for s in f["segments"]], i
# Seeking with plain ranges: the prefix and segments 3.. make a valid stream.
b = open("root/x.ult", "rb").read()
s3 = i["segments"][3]
open("seek3.ult", "wb").write(b[: i["prefix_size"]] + b[s3["offset"] : i["segments"][-1]["offset"] + i["segments"][-1]["size"]])
PY
# (No footer: decode says so and exits 1, after every frame.)
rc=0
"$ultron" decode -i - -o seek3 < seek3.ult 2> seek3.err || rc=$?
[ "$rc" = 1 ] && grep -q "^ultron: stdin: no footer: the stream was not closed" seek3.err || fail "seek3.ult: exit $rc, $(cat seek3.err)"
[ "$(ls seek3 | head -1)" = frame_00024.ply ] && [ "$(ls seek3 | wc -l)" = 16 ] || fail "seeking with index.json ranges"

# ---- 404 for everything that is not a catalogue name.
for path in /../outside.ult /%2e%2e/outside.ult /%2E%2E/outside.ult /sub/../x.ult /sub/%2e%2e/x.ult //x.ult \
  /..%2foutside.ult /..%5coutside.ult '/sub\..\x.ult' /x.ult%00 /x.ult%00.txt /escape.ult /notes.txt /sub \
  /sub/ / /.x.ult /%252e%252e/outside.ult /missing.ult "/$(pwd)/outside.ult" /x.ul /X.ULT; do
  [ "$(status --path-as-is "$url$path")" = 404 ] || fail "$path was not 404"
done

# ---- methods and limits.
"${curl[@]}" -D m.h -o /dev/null -X POST -d body "$url/x.ult"
grep -q "^HTTP/1.1 405 " m.h && [ "$(header allow < m.h)" = "GET, HEAD" ] || fail "POST: $(cat m.h)"
for m in PUT DELETE OPTIONS PATCH; do [ "$(status -X $m "$url/x.ult")" = 405 ] || fail "$m was not 405"; done
[ "$(status -H "X-Big: $(head -c 20000 /dev/zero | tr '\0' a)" "$url/x.ult")" = 431 ] || fail "oversized headers"
[ "$(status "$url/$(head -c 10000 /dev/zero | tr '\0' a).ult")" = 414 ] || fail "an oversized target"
[ "$(status "$url/x.ult")" = 200 ] || fail "served after the limits"

# ---- keep-alive, pipelining, the connection limit.
[ "$("${curl[@]}" -o /dev/null -o /dev/null -w '%{num_connects} ' "$url/x.ult" "$url/x.ult/index.json")" = "1 0 " ] ||
  fail "the second request did not reuse the connection"
$probe pipeline-and-hold "$port" 16 "$size" > /dev/null || fail "pipelining, a half-closed client or the connection limit"

# ---- slow and vanishing clients, while others are served.
$probe slow-headers "$port" 2 slow1.on > /dev/null &
slow1=$!
$probe slow-reader "$port" /big.ult slow2.on > /dev/null &
slow2=$!
pids+=("$slow2")
$probe disconnect "$port" /big.ult 200000 > /dev/null &
gone=$!
for _ in $(seq 400); do [ -f slow1.on ] && [ -f slow2.on ] && break; sleep 0.05; done
# curl's own clock, not the shell's: a loaded machine's fork and exec are not
# the server's doing. A server the slow clients blocked would take their 2 s.
for _ in 1 2 3; do
  took=$("${curl[@]}" -o got.ult -w '%{time_total}' "$url/x.ult") && cmp -s got.ult root/x.ult ||
    fail "served while slow clients hang"
  awk -v t="$took" 'BEGIN {exit !(t < 1.5)}' || fail "a slow client blocked another (${took} s)"
done
wait $slow1 || fail "the slow-header client was not answered 408 in time"
wait $gone || fail "the disconnecting client"
for _ in $(seq 200); do grep -q "GET /big.ult 200 .* no write progress" server.log && break; sleep 0.05; done
grep -q "GET /big.ult 200 .* aborted: no write progress .* (slow client dropped)" server.log || fail "the slow reader was not dropped"
kill "$slow2"
grep "GET /big.ult 200 .* aborted: " server.log | grep -qv "no write progress" || fail "no log line for the vanished client"
[ "$(status "$url/x.ult")" = 200 ] || fail "served after the vanished client"

# ---- the decoder over HTTP.
"$ultron" decode -i "$url/x.ult" -o d_all 2> d.err || fail "decode over http: $(cat d.err)"
diff -rq ref d_all > /dev/null || fail "decode over http differs from the local decode"
"$ultron" decode -i "$url/x.ult" --from-segment 2 -o d_from2 2> d.err || fail "decode --from-segment: $(cat d.err)"
grep -q "index.json, then range requests" d.err || fail "--from-segment did not seek with index.json: $(cat d.err)"
[ "$(ls d_from2 | wc -l)" = 24 ] && [ "$(ls d_from2 | head -1)" = frame_00016.ply ] || fail "--from-segment 2 frames"
for f in d_from2/*; do cmp -s "$f" "ref/$(basename "$f")" || fail "frame $f differs"; done
"$ultron" decode -i "$url/x.ult" --segments 1:2 -o d_12 2> /dev/null
[ "$(ls d_12 | wc -l)" = 16 ] || fail "--segments 1:2 over http"
# A URL naming a splice is read as the server sends it, the selection taken
# from it (QA: the file's index.json, then 200 to a range request, exit 1).
"$ultron" decode -i "$url/x.ult?from_segment=1" --from-segment 2 -o d_splice_from2 2> d.err ||
  fail "--from-segment 2 of ?from_segment=1: $(cat d.err)"
diff -rq d_from2 d_splice_from2 > /dev/null || fail "--from-segment 2 of ?from_segment=1 differs from --from-segment 2"
"$ultron" decode -i "$url/x.ult?segments=1:3" --segments 2:2 -o d_splice_2 2> d.err || fail "--segments 2:2 of ?segments=1:3: $(cat d.err)"
[ "$(ls d_splice_2 | tr '\n' ' ')" = "$(ls d_from2 | head -8 | tr '\n' ' ')" ] || fail "--segments 2:2 of ?segments=1:3: $(ls d_splice_2)"
# An empty file is a clean error, whole or seeked (QA: UBSan on the copy of
# an empty body).
for args in "" "--from-segment 1"; do
  rc=0
  # shellcheck disable=SC2086
  "$ultron" decode -i "$url/empty.ult" $args -o d_empty 2> d.err || rc=$?
  [ "$rc" = 1 ] && grep -q "ends inside the signature at byte 0" d.err || fail "decode of an empty file $args: exit $rc, $(cat d.err)"
done
# A damaged segment fetched by range requests is named at its offset in the
# file (bad.ult), not at its offset in the bytes fetched (the prefix, then segments 2..).
if "$ultron" decode -i "$url/bad.ult" --from-segment 2 -o d_bad 2> d.err; then fail "decode of a damaged segment exited 0"; fi
grep -q "bad.ult: segment 2 at byte $seg2: checksum mismatch" d.err || fail "the damaged segment's offset over http: $(cat d.err)"
[ "$(ls d_bad | wc -l)" = 16 ] || fail "the segments after the damaged one over http"
# A server that drops the connection in the middle of segment 2 (a one-shot
# fake): one line for it, not a second for the chunk it cut (QA), and the
# frames of segments 0 and 1; a fragment in the URL is not sent.
cut_at=$((seg2 + 100))
python3 - "$cut_at" > fake.port <<'PY' & fake=$!; pids+=("$fake")
import socket, sys
body = open("root/x.ult", "rb").read()
s = socket.socket(); s.bind(("127.0.0.1", 0)); s.listen(1)
print(s.getsockname()[1], flush=True)
c, _ = s.accept()
request = c.recv(65536).decode()
target = request.split(" ")[1]
c.sendall(b"HTTP/1.1 200 OK\r\nContent-Length: %d\r\nX-Target: %s\r\n\r\n" % (len(body), target.encode()))
c.sendall(body[:int(sys.argv[1])])
c.close()
assert target == "/x.ult", target
PY
for _ in $(seq 600); do [ -s fake.port ] && break; sleep 0.05; done
[ -s fake.port ] || fail "the fake server did not start in 30 s"
rc=0; "$ultron" decode -q -i "http://127.0.0.1:$(cat fake.port)/x.ult#frag" -o d_cut 2> d.err || rc=$?
wait "$fake" || fail "the fake server was asked for another target than /x.ult"
[ "$rc" = 1 ] && [ "$(wc -l < d.err)" = 1 ] && grep -q "closed before the end of the response body" d.err ||
  fail "a connection cut mid-segment: exit $rc, $(cat d.err)"
[ "$(ls d_cut | wc -l)" = 16 ] || fail "the frames before the cut: $(ls d_cut | wc -l)"
if "$ultron" decode -i "$url/missing.ult" -o d_missing 2> d.err; then fail "decode of a missing URL succeeded"; fi
grep -q "HTTP status 404$" d.err || fail "decode of a missing URL: $(cat d.err)"

# ---- live: a file that grows during the requests. The clients start as soon
# as the first segment is there (60 frames at 20 fps: 3 s, 12 segments).
"$ultron" synth --kind constant --frames 60 --detail 0.2 -o - --realtime --fps 20 |
  "$ultron" encode -i - -o root/live.ult --max-segment 5 -q &
writer=$!
pids+=("$writer")
for _ in $(seq 400); do
  "${curl[@]}" "$url/live.ult/index.json" 2> /dev/null | grep -q '"number":' && break
  sleep 0.05
done
"${curl[@]}" -o live_index.json "$url/live.ult/index.json"
"${curl[@]}" -D live.h -o live_raw.ult "$url/live.ult" &
c1=$!
"${curl[@]}" -D latest.h -o live_latest.ult "$url/live.ult?from_segment=latest" &
c2=$!
"${curl[@]}" --http1.0 -D live10.h -o live_http10.ult "$url/live.ult" &
c3=$!
"$ultron" decode -i "$url/live.ult" -o live_all 2> /dev/null &
c4=$!
"$ultron" decode -i "$url/live.ult" --from-segment 1 -o live_from1 2> live_from1.err &
c5=$!
for c in $c1 $c2 $c3 $c4 $c5; do wait "$c" || fail "a live request failed"; done
wait "$writer" || fail "the live writer failed"
"$ultron" info live_latest.ult --json > live_latest.json
python3 - <<'PY' || fail "live.ult was not caught live, or ?from_segment=latest did not join at the newest segment and follow the file to its end"
import json
d = json.load(open("live_index.json"))
assert d["live"] and not d["closed"] and 1 <= len(d["segments"]) < 12, d
joined = d["segments"][-1]["number"]
l = json.load(open("live_latest.json"))
n = [s["number"] for s in l["segments"]]
assert l["has_footer"] and n[0] >= joined and n == list(range(n[0], 12)), (joined, n)
PY
for h in live.h latest.h; do grep -qi "^transfer-encoding: chunked" $h || fail "not sent as live (chunked): $(cat $h)"; done
grep -q "^HTTP/1.0 200 " live10.h && ! grep -qi "^transfer-encoding\|^content-length" live10.h ||
  fail "HTTP/1.0 live response: $(cat live10.h)"
cmp -s live_raw.ult root/live.ult || fail "the live response is not the final file"
cmp -s live_http10.ult root/live.ult || fail "the HTTP/1.0 live response (to the close) is not the final file"
"$ultron" verify live_latest.ult > /dev/null || fail "the live splice does not verify"
"$ultron" decode -i root/live.ult -o live_ref 2> /dev/null
diff -rq live_ref live_all > /dev/null || fail "the decoder over http of the live file"
grep -q "the server's splice of a live file" live_from1.err || fail "--from-segment on a live file: $(cat live_from1.err)"
[ "$(ls live_from1 | wc -l)" = 55 ] || fail "--from-segment 1 on the live file gave $(ls live_from1 | wc -l) frames"

# live_writer NAME: a paced stream (200 frames at 20 fps) encoded into
# root/NAME in the background; sets `writer` and returns once the server
# lists the file. get_both A B URL1 URL2: two requests in the background
# (pids r1 r2), returning once both have received bytes.
live_writer() {
  "$ultron" synth --kind constant --frames 200 --detail 0.2 -o - --realtime --fps 20 2> /dev/null |
    "$ultron" encode -i - -o "root/$1" --max-segment 5 -q &
  writer=$!
  pids+=("$writer")
  for _ in $(seq 200); do [ "$(status "$url/$1/index.json")" = 200 ] && break; sleep 0.05; done
}
get_both() {
  "${curl[@]}" -o "$1" "$3" &
  r1=$!
  "${curl[@]}" -o "$2" "$4" &
  r2=$!
  for _ in $(seq 400); do [ -s "$1" ] && [ -s "$2" ] && break; sleep 0.05; done
  [ -s "$1" ] && [ -s "$2" ] || fail "the live responses never started"
}

# ---- a live file overwritten in place (cp over it, the same inode): its
# responses are cut, never made of the two files' bytes; later ones get the new file.
live_writer rw.ult
get_both rw_raw.ult rw_splice.ult "$url/rw.ult" "$url/rw.ult?from_segment=0"
kill -KILL "$writer"
wait "$writer" 2> /dev/null || true
cp root/x.ult root/rw.ult
if wait "$r1"; then fail "the response of a file rewritten in place ended as if complete"; fi
if wait "$r2"; then fail "the splice of a file rewritten in place ended as if complete"; fi
[ "$(grep -c "GET /rw.ult.* aborted: rw.ult \(was rewritten\|shrank\|changed\) while it was being sent" server.log)" = 2 ] ||
  fail "rewritten in place: $(grep 'rw.ult' server.log)"
"${curl[@]}" -o rw_after.ult "$url/rw.ult" && cmp -s rw_after.ult root/x.ult || fail "the rewritten file as it is now"

# ---- graceful stop: a live response in flight ends cleanly, the server exits 0.
# Stopped once the responses are in flight (their first bytes are out).
live_writer live2.ult
get_both stopped.ult stopped_raw.ult "$url/live2.ult?from_segment=0" "$url/live2.ult"
"${curl[@]}" --http1.0 -o stopped10.ult "$url/live2.ult" &
r3=$!
# A client that half-closed after asking for a segment far ahead: let go
# after --idle-timeout (2 s) without a byte, rather than held until then.
python3 - "$port" << 'PY' || fail "a half-closed client waiting on a live file was not let go"
import socket, sys, time
s = socket.create_connection(("127.0.0.1", int(sys.argv[1])), timeout=30)
s.sendall(b"GET /live2.ult?from_segment=100000 HTTP/1.1\r\nHost: h\r\n\r\n")
s.shutdown(socket.SHUT_WR)
start = time.time()
while s.recv(65536):
    pass
assert time.time() - start < 15, time.time() - start
PY
grep -q "GET /live2.ult?from_segment=100000 200 .* aborted: the client closed its side and nothing was sent for 2 s" server.log ||
  fail "the half-closed wait: $(grep 'from_segment=100000' server.log)"
for _ in $(seq 400); do [ -s stopped10.ult ] && break; sleep 0.05; done
kill -TERM "$server_pid"
wait "$r1" || fail "the live response in flight at SIGTERM did not end cleanly"
# The file itself is not finished: its response must not look complete.
if wait "$r2"; then fail "the live file's own response ended as complete at SIGTERM"; fi
# HTTP/1.0: the body ends at the close, so the cut one is reset, not closed.
if wait "$r3"; then fail "the HTTP/1.0 live response ended as complete at SIGTERM"; fi
wait "$server_pid" || fail "the server did not exit 0 after SIGTERM"
"$ultron" verify stopped.ult > /dev/null || fail "the response cut by the shutdown is not a valid .ult"
grep -q "stopped" server.log || fail "no stop message"
grep -q "GET /live2.ult 200 .* aborted: the server stopped before the writer closed live2.ult$" server.log ||
  fail "the cut live response: $(grep 'GET /live2.ult ' server.log)"
kill "$writer" 2> /dev/null || true
echo PASS
