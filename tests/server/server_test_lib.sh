# Shared by the server shell tests (sourced): failure reports, cleanup of the
# processes they start, and starting ultron-server on a free port.
fail() {
  echo "FAIL: $*" >&2
  [ -f server.log ] && tail -n 20 server.log >&2
  exit 1
}
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done; }
trap cleanup EXIT
curl=(curl -sS --max-time 20)

# start_server BINARY ROOT [OPTIONS...]: on 127.0.0.1, a port the kernel
# picks (read back from the log); sets server_pid, port and url.
start_server() {
  local binary=$1 root=$2
  shift 2
  rm -f server.log
  "$binary" --root "$root" --listen 127.0.0.1:0 --log server.log "$@" 2> server.err &
  server_pid=$!
  pids+=("$server_pid")
  port=
  for _ in $(seq 200); do
    port=$(sed -n 's|.*on http://127.0.0.1:\([0-9]*\)/$|\1|p' server.log 2> /dev/null || true)
    [ -n "$port" ] && break
    kill -0 "$server_pid" 2> /dev/null || fail "the server exited: $(cat server.err)"
    sleep 0.05
  done
  [ -n "$port" ] || fail "the server did not start"
  url=http://127.0.0.1:$port
}
