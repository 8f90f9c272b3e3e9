#!/usr/bin/env bash
# Interop: seek-by-segment playback against Debian's nginx serving the same
# directory statically (footer and index by range requests, then the prefix
# and the segments' bytes) gives the frames ultron-server gives. Skips when
# nginx is not installed.
set -euo pipefail
server=$1 ultron=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
nginx=$(command -v nginx || echo /usr/sbin/nginx)
if [ ! -x "$nginx" ]; then
  echo "SKIP: nginx is not installed"
  exit 0
fi
rm -rf "$work" && mkdir -p "$work" && cd "$work"
work=$(pwd)
source "$here/server_test_lib.sh"
failed_nginx() { [ -f ng/logs/error.log ] && tail -n 5 ng/logs/error.log >&2; fail "$@"; }

"$ultron" synth --kind constant --frames 40 --detail 0.2 -o frames
mkdir -p root
"$ultron" encode -i frames -o root/x.ult --max-segment 8 -q
# A file whose writer never closed it: four segments, no index (nginx cannot seek in it).
python3 -c "
import json, subprocess, sys
d = json.loads(subprocess.check_output([sys.argv[1], 'info', 'root/x.ult', '--json']))
s = d['segments'][3]
open('root/open.ult', 'wb').write(open('root/x.ult', 'rb').read()[: s['offset'] + s['size']])" "$ultron"

start_server "$server" root
ours=$url

# nginx as the current user, everything inside the work directory, on a free port.
mkdir -p ng/logs ng/tmp
user_line=
[ "$(id -u)" = 0 ] && user_line="user $(id -un) $(id -gn);"
started=
for _ in 1 2 3; do
  port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  cat > ng/nginx.conf <<CONF
$user_line
worker_processes 1;
pid $work/ng/nginx.pid;
error_log $work/ng/logs/error.log;
events { worker_connections 64; }
http {
  access_log $work/ng/logs/access.log;
  client_body_temp_path $work/ng/tmp/body;
  proxy_temp_path $work/ng/tmp/proxy;
  fastcgi_temp_path $work/ng/tmp/fastcgi;
  uwsgi_temp_path $work/ng/tmp/uwsgi;
  scgi_temp_path $work/ng/tmp/scgi;
  server {
    listen 127.0.0.1:$port;
    root $work/root;
  }
}
CONF
  "$nginx" -p "$work/ng" -c "$work/ng/nginx.conf" -g 'daemon off;' 2> ng/stderr &
  ngpid=$!
  pids+=("$ngpid")
  for _ in $(seq 100); do
    "${curl[@]}" -o /dev/null "http://127.0.0.1:$port/x.ult" 2> /dev/null && started=1 && break
    kill -0 "$ngpid" 2> /dev/null || break
    sleep 0.05
  done
  [ -n "$started" ] && break
  kill "$ngpid" 2> /dev/null || true
done
[ -n "$started" ] || failed_nginx "nginx did not start: $(cat ng/stderr)"
static=http://127.0.0.1:$port

# The same seek against both servers.
"$ultron" decode -i "$static/x.ult" --from-segment 2 -o from_nginx 2> nginx.err || fail "decode from nginx: $(cat nginx.err)"
grep -q "footer and index by range requests" nginx.err || fail "not seeking with ranges: $(cat nginx.err)"
"$ultron" decode -i "$ours/x.ult" --from-segment 2 -o from_ours 2> /dev/null
[ "$(ls from_nginx | wc -l)" = 24 ] && [ "$(ls from_nginx | head -1)" = frame_00016.ply ] || fail "frames from nginx"
diff -r from_nginx from_ours > /dev/null || fail "nginx and ultron-server frames differ"
"$ultron" decode -i root/x.ult --from-segment 2 -o from_file 2> /dev/null
diff -r from_nginx from_file > /dev/null || fail "frames over nginx differ from the local decode"
grep -q '"GET /x.ult HTTP/1.1" 206 32 ' ng/logs/access.log || fail "no footer range request in nginx's log"
[ "$(grep -c '"GET /x.ult HTTP/1.1" 206 ' ng/logs/access.log)" = 4 ] || fail "want 4 range requests: $(cat ng/logs/access.log)"

"$ultron" decode -i "$static/x.ult" --segments 1:3 -o seg_nginx 2> /dev/null
"$ultron" decode -i "$ours/x.ult" --segments 1:3 -o seg_ours 2> /dev/null
[ "$(ls seg_nginx | wc -l)" = 24 ] && diff -r seg_nginx seg_ours > /dev/null || fail "--segments 1:3"
"$ultron" decode -i "$static/x.ult" -o all_nginx 2> /dev/null
"$ultron" decode -i root/x.ult -o all_file 2> /dev/null
diff -r all_nginx all_file > /dev/null || fail "the whole file over nginx"

# No footer: the whole file, the decoder skips what is before the segment.
# It decodes to its end, and says the footer is missing (exit 1).
rc=0
"$ultron" decode -i "$static/open.ult" --from-segment 2 -o open_nginx 2> open.err || rc=$?
[ "$rc" = 1 ] && grep -q "open.ult: no footer: the stream was not closed" open.err || fail "open file: exit $rc, $(cat open.err)"
grep -q "the whole file" open.err || fail "no fallback for a file without footer: $(cat open.err)"
[ "$(ls open_nginx | wc -l)" = 16 ] && [ "$(ls open_nginx | head -1)" = frame_00016.ply ] || fail "open file frames"
echo PASS
