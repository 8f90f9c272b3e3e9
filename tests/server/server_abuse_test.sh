#!/usr/bin/env bash
# ultron-server against abusive clients on loopback (issue 8, the server's
# bad-input matrix): malformed request lines and headers (400, the connection
# closed, the server up), header floods (431, 414), a slowloris client that
# keeps sending a byte every 0.5 s (dropped by the header timeout while
# another client is served), thousands of connect/close cycles (memory and
# descriptors measured before and after), and clients that reset in the
# middle of a large file.
#   usage: server_abuse_test.sh ULTRON_SERVER WORK_DIR CYCLES RSS_GROWTH_KB
# The bound and why: tests/server/CMakeLists.txt (sanitizer builds pass a
# looser one).
set -euo pipefail
server=$1 work=$2 cycles=$3 rss_growth_kb=$4
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work" && cd "$work"
source "$here/server_test_lib.sh"

# The files need not be containers: a file that is not one is served as bytes.
mkdir root
head -c 50000 /dev/urandom > root/x.ult
head -c $((64 << 20)) /dev/zero > root/big.ult
header_timeout=3
# ASan keeps freed memory in quarantine (256 MB by default), which would hide
# or fake any growth; a small one keeps RSS meaningful (other builds ignore it).
export ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}quarantine_size_mb=8
start_server "$server" root --header-timeout $header_timeout --idle-timeout 5 --refresh-interval 0

# The socket clients: one python3 run per step.
cat > abuse.py << 'PY'
import re, socket, sys, threading, time

PORT = int(sys.argv[2])
X = open("root/x.ult", "rb").read()

def connect(timeout=10.0):
    return socket.create_connection(("127.0.0.1", PORT), timeout=timeout)

def read_all(s, limit=1 << 24):
    """Reads to the close (or a reset, or the timeout): (bytes, how it ended)."""
    data = b""
    while len(data) < limit:
        try:
            b = s.recv(65536)
        except ConnectionResetError:
            return data, "reset"
        except socket.timeout:
            return data, "timeout"
        if not b:
            return data, "closed"
        data += b
    return data, "limit"

def status_of(data):
    m = re.match(rb"HTTP/1\.[01] (\d{3}) ", data)
    return int(m.group(1)) if m else None

def check(cond, what):
    if not cond:
        sys.exit("FAIL: " + what)

def get_x(timeout=10.0):
    """One full GET of x.ult: the bytes must be the file's."""
    s = connect(timeout)
    s.sendall(b"GET /x.ult HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n")
    data, how = read_all(s)
    s.close()
    head, _, body = data.partition(b"\r\n\r\n")
    check(status_of(data) == 200 and body == X, "GET /x.ult: %r (%s, %d body bytes)" % (head[:60], how, len(body)))

def refused(request, want, what):
    """Sends `request`; the answer must be `want` with Connection: close, then the close."""
    s = connect()
    s.sendall(request)
    data, how = read_all(s)
    s.close()
    head = data.partition(b"\r\n\r\n")[0]
    check(status_of(data) == want, "%s: want %d, got %r (%s)" % (what, want, head[:80], how))
    check(b"\r\nConnection: close\r\n" in head + b"\r\n", "%s: no Connection: close in %r" % (what, head))
    check(how == "closed", "%s: the server did not close the connection (%s)" % (what, how))

def malformed():
    cases = [
        (b"\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03" + bytes(range(64)), "a TLS client hello"),
        (bytes((i * 151 + 7) % 256 for i in range(300)), "binary garbage"),
        (b"hello\r\n\r\n", "a word"),
        (b"GET /x.ult\r\n\r\n", "no version (HTTP/0.9)"),
        (b"GET /x.ult HTTP/0.9\r\n\r\n", "HTTP/0.9"),
        (b"GET /x.ult HTTP/1.7\r\nHost: h\r\n\r\n", "HTTP/1.7"),
        (b"GET /x.ult HTTP/2.0\r\nHost: h\r\n\r\n", "HTTP/2.0"),
        (b"GET /x.ult HTTP/1.1 extra\r\nHost: h\r\n\r\n", "bytes after the version"),
        (b"GET /x.ult HTTX/1.1\r\nHost: h\r\n\r\n", "not HTTP"),
        (b"get /x.ult HTTP/1.1\r\nHost: h\r\n\r\n", "a lowercase method"),
        (b"G\x00T /x.ult HTTP/1.1\r\nHost: h\r\n\r\n", "NUL in the method"),
        (b"GET /x\x00.ult HTTP/1.1\r\nHost: h\r\n\r\n", "NUL in the target"),
        (b"GET /x.ult HTTP/1.1\r\nHost: a\x00b\r\n\r\n", "NUL in a header value"),
        (b"GET /x.ult HTTP/1.1\r\nHo\x00st: h\r\n\r\n", "NUL in a header name"),
        (b"GET /x.ult HTTP/1.1\nHost: h\n\n", "bare LF line ends"),
        (b"GET /x.ult HTTP/1.1\r\nHost: h\n\n", "bare LF after a header"),
        (b"GET /x.ult HTTP/1.1\rHost: h\r\n\r\n", "a bare CR"),
        (b"GET /x.ult HTTP/1.1\r\nNo colon\r\n\r\n", "a header line without a colon"),
        (b"GET /x.ult HTTP/1.1\r\nRange : bytes=0-9\r\n\r\n", "a space before the colon"),
        (b"GET /x.ult HTTP/1.1\r\n: v\r\n\r\n", "an empty header name"),
        (b"GET /x.ult HTTP/1.1\r\nContent-Length: x\r\n\r\n", "a bad Content-Length"),
        (b"GET /x.ult HTTP/1.1\r\nContent-Length: 1\r\nContent-Length: 2\r\n\r\n", "two Content-Lengths"),
        (b"GET x.ult HTTP/1.1\r\nHost: h\r\n\r\n", "a target without the slash"),
        (b"GET /x.ult HTTP/1.1\r\n\r\n", "HTTP/1.1 without Host"),
        (b"GET /x.ult HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n", "two Host lines"),
    ]
    for i, (request, what) in enumerate(cases):
        refused(request, 400, what)
        if i % 8 == 7:
            get_x()
    # After a good request on the same connection: its answer, then the 400, then the close.
    s = connect()
    s.sendall(b"GET /x.ult HTTP/1.1\r\nHost: h\r\n\r\nGET /x.ult HTTP/1.1\r\nHost: \x01\r\n\r\n")
    data, how = read_all(s)
    statuses = re.findall(rb"HTTP/1\.1 (\d{3}) ", data)
    check(statuses[:1] == [b"200"] and statuses[-1:] == [b"400"] and how == "closed",
          "pipelined good then bad: %r (%s)" % (statuses, how))
    # Well-formed HTTP with a target the server cannot use: 400, and the connection goes on;
    # the absolute form names the same file as the origin form (RFC 9112 §3.2.2).
    s = connect()
    s.sendall(b"GET * HTTP/1.1\r\nHost: h\r\n\r\nGET http://h/x.ult HTTP/1.1\r\nHost: h\r\n\r\n"
              b"GET /x.ult HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n")
    data, how = read_all(s)
    statuses = re.findall(rb"HTTP/1\.1 (\d{3}) ", data)
    check(statuses == [b"400", b"200", b"200"] and data.endswith(X) and how == "closed",
          "bad targets on a kept-alive connection: %r (%s)" % (statuses, how))
    get_x()
    print("malformed: %d requests answered 400 and closed; 2 unusable targets answered 400 on a kept connection"
          % len(cases))

def floods():
    refused(b"GET /x.ult HTTP/1.1\r\n" + b"".join(b"X-Flood-%d: v\r\n" % i for i in range(200)) + b"\r\n", 431,
            "200 header lines")
    refused(b"GET /x.ult HTTP/1.1\r\nHost: h\r\nX-Big: " + b"a" * 20000 + b"\r\n\r\n", 431, "a 20000-byte header")
    refused(b"GET /x.ult HTTP/1.1\r\nHost: h\r\n" + b"X-A: " + b"b" * 9000 + b"\r\nX-B: " + b"c" * 9000 + b"\r\n\r\n",
            431, "two 9000-byte headers")
    refused(b"GET /" + b"t" * 10000 + b".ult HTTP/1.1\r\nHost: h\r\n\r\n", 414, "a 10000-byte target")
    # Header lines without end: the 431 comes when the limit is crossed, not when the client stops.
    s = connect()
    sent = [0, None]  # bytes sent, bytes sent when the answer came
    def pour():
        try:
            s.sendall(b"GET /x.ult HTTP/1.1\r\n")
            line = b"X-Flood: " + b"f" * 1000 + b"\r\n"
            while sent[0] < (64 << 20) and sent[1] is None:
                s.sendall(line)
                sent[0] += len(line)
        except OSError:
            pass
    t = threading.Thread(target=pour)
    t.start()
    first = s.recv(65536)
    sent[1] = sent[0]
    data, how = read_all(s)
    t.join()
    check(status_of(first + data) == 431, "endless headers: %r" % (first + data)[:80])
    check(sent[1] < (16 << 20), "endless headers: answered only after %d bytes" % sent[1])
    get_x()
    print("floods: 431 for 200 lines and for 20000 bytes, 414 for the target, endless headers answered 431 after "
          "%d KiB" % (sent[1] // 1024))

def slowloris(timeout):
    """One client sends a request a byte every 0.5 s; another is served meanwhile."""
    request = b"GET /x.ult HTTP/1.1\r\nHost: h\r\nUser-Agent: slow\r\n" + b"X-Slow: " + b"s" * 100 + b"\r\n\r\n"
    result = {}
    def slow():
        s = connect(timeout + 10)
        start = time.time()
        sent = 0
        s.settimeout(0.5)
        data = b""
        while sent < len(request) and time.time() - start < timeout + 6:
            try:
                s.send(request[sent:sent + 1])
                sent += 1
            except OSError:
                break
            try:
                b = s.recv(65536)  # waits the 0.5 s between bytes
                if not b:
                    break
                data += b
            except socket.timeout:
                pass
        s.settimeout(5)
        more, _ = read_all(s)
        result.update(data=data + more, took=time.time() - start, sent=sent)
    t = threading.Thread(target=slow)
    t.start()
    served, slowest = 0, 0.0
    while t.is_alive():
        start = time.time()
        get_x(5)
        slowest = max(slowest, time.time() - start)
        served += 1
        time.sleep(0.2)
    t.join()
    check(status_of(result["data"]) == 408, "slowloris: %r" % result["data"][:80])
    check(timeout * 0.8 <= result["took"] <= timeout + 5, "slowloris: dropped after %.1f s" % result["took"])
    check(result["sent"] < len(request), "slowloris: the whole request went through")
    # A server that waited on the slow client would hold the others for the
    # whole header timeout; 2 s leaves room for a loaded machine.
    check(served >= 3 and slowest < 2.0, "slowloris: the other client got %d answers, slowest %.2f s" % (served, slowest))
    print("slowloris: 408 and closed after %.1f s (%d bytes sent); %d requests served meanwhile, slowest %.0f ms"
          % (result["took"], result["sent"], served, slowest * 1000))

def rst(s):
    s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\x00\x00\x00\x00\x00\x00\x00")
    s.close()

def cycles(n):
    """Connect/close n times: right after connecting, after part of a request, or
    reset mid-response of big.ult."""
    partial = b"GET /x.ult HTTP/1.1\r\nHost: h\r\nRange: bytes=0-99\r\n\r\n"
    kinds = [0, 0, 0]
    for i in range(n):
        s = connect()
        kind = i % 3
        if kind == 1:
            s.sendall(partial[: 1 + (i * 7) % (len(partial) - 2)])
        elif kind == 2:
            s.sendall(b"GET /big.ult HTTP/1.1\r\nHost: h\r\n\r\n")
            check(s.recv(65536)[:12] == b"HTTP/1.1 200", "cycle %d: no answer" % i)
            rst(s)
            kinds[kind] += 1
            continue
        s.close()
        kinds[kind] += 1
    get_x()
    print("cycles: %d closed after connect, %d after a partial request, %d reset mid-response" % tuple(kinds))

def resets():
    """Resets mid-response of big.ult: after 1 MiB, and before reading anything."""
    for after in (1 << 20, 0):
        s = connect()
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 65536)
        s.sendall(b"GET /big.ult HTTP/1.1\r\nHost: h\r\n\r\n")
        got = 0
        while got < after:
            b = s.recv(65536)
            check(b, "the server closed first")
            got += len(b)
        if after == 0:
            time.sleep(0.3)  # the server fills the socket buffers and waits
        rst(s)
    get_x()
    print("resets: mid-response after 1 MiB and before reading")

if __name__ == "__main__":
    step = sys.argv[1]
    if step == "malformed": malformed()
    elif step == "floods": floods()
    elif step == "slowloris": slowloris(float(sys.argv[3]))
    elif step == "cycles": cycles(int(sys.argv[3]))
    elif step == "resets": resets()
    else: sys.exit("unknown step " + step)
PY
abuse() { python3 abuse.py "$1" "$port" "${@:2}" || fail "$1"; }
alive() { kill -0 "$server_pid" 2> /dev/null || fail "the server died ($1): $(tail -5 server.err)"; }
rss_kb() {
  local kb
  kb=$(awk '$1 == "VmRSS:" { print $2 }' "/proc/$server_pid/status")
  [ -n "$kb" ] || fail "no VmRSS in /proc/$server_pid/status"
  echo "$kb"
}
fds() { ls "/proc/$server_pid/fd" | wc -l; }
# Descriptors come back when the connections are gone (lingering ones within 2 s).
wait_fds() {  # wait_fds N WHAT
  for _ in $(seq 100); do [ "$(fds)" -le "$1" ] && return; sleep 0.1; done
  fail "$2: $(fds) descriptors open, $1 before"
}

# ---- malformed requests: 400, closed, the server up and serving.
abuse malformed
alive malformed
grep -q " 400 .* HPE_INVALID_VERSION: " server.log || fail "no 400 for a bad version in the log"

# ---- header floods: 431 (and 414 for the target).
abuse floods
alive floods
[ "$(grep -c ' 431 ' server.log)" -ge 4 ] || fail "the log has $(grep -c ' 431 ' server.log) 431 lines, want 4"

# ---- slowloris: dropped by the header timeout however it keeps sending.
abuse slowloris "$header_timeout"
alive slowloris
grep -q " 408 .* header timeout" server.log || fail "no header timeout in the log"

# ---- connect/close cycles: memory and descriptors before and after. A warm-up
# first: the thread pool, malloc's arenas and the read buffers are there once.
abuse cycles 300
fd0=$(fds)
wait_fds "$fd0" "after the warm-up"
fd0=$(fds)
rss0=$(rss_kb)
start=$(date +%s%N)
abuse cycles "$cycles"
took_ms=$((($(date +%s%N) - start) / 1000000))
wait_fds "$fd0" "after $cycles cycles"
rss1=$(rss_kb)
alive cycles
growth=$((rss1 - rss0))
echo "cycles: $cycles in $took_ms ms; VmRSS $rss0 kB before, $rss1 kB after (growth $growth kB, bound $rss_growth_kb kB); $fd0 descriptors before and after"
[ "$growth" -le "$rss_growth_kb" ] || fail "VmRSS grew by $growth kB over $cycles connect/close cycles (bound $rss_growth_kb kB)"
aborted=$(grep -c "GET /big.ult 200 .* aborted" server.log || true)
[ "$aborted" -ge $((cycles / 3)) ] || fail "$aborted aborted responses logged, want $((cycles / 3)) at least"

# ---- resets mid-response of a large file.
before=$aborted
abuse resets
wait_fds "$fd0" "after the resets"
alive resets
aborted=$(grep -c "GET /big.ult 200 .* aborted" server.log || true)
[ "$aborted" -eq $((before + 2)) ] || fail "$((aborted - before)) aborted responses logged for 2 resets"
# What a reset response sent is short of the file.
tail -n 2 < <(grep "GET /big.ult 200 .* aborted" server.log) | while read -r _ _ _ _ _ bytes _; do
  [ "$bytes" -lt $((64 << 20)) ] || fail "a reset response logged $bytes bytes sent"
done

# ---- a clean stop: every connection closed (ASan's leak check runs at exit).
kill -TERM "$server_pid"
wait "$server_pid" || fail "the server exited $? after SIGTERM: $(tail -5 server.err)"
echo PASS
