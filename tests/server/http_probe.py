#!/usr/bin/env python3
"""Raw-socket clients for server_http_test.sh: what curl cannot do on purpose
(send headers slowly, stop reading, hang up mid-body, pipeline, hold many
connections). Each prints one line and exits 0 when the server behaved."""
import re
import socket
import sys
import time


def connect(port, timeout=10.0):
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    return s


def read_until_close(s, limit=1 << 26):
    data = b""
    while len(data) < limit:
        try:
            b = s.recv(65536)
        except (ConnectionResetError, socket.timeout):
            break
        if not b:
            break
        data += b
    return data


def mark(path):
    """Tells the test script that the request is out (python starts slowly on a loaded machine)."""
    open(path, "w").close()


def slow_headers(port, timeout, marker):
    """Starts a request and never finishes its headers: 408, then the close, after about `timeout` s."""
    s = connect(port)
    start = time.time()
    s.sendall(b"GET /x.ult HTTP/1.1\r\nHost: h\r\n")
    mark(marker)
    data = read_until_close(s)
    took = time.time() - start
    assert data.startswith(b"HTTP/1.1 408 "), data[:80]
    assert timeout * 0.8 <= took <= timeout + 6, took
    print("slow headers: 408 after %.1f s" % took)


def slow_reader(port, path, marker):
    """Asks for a large file and never reads: the server must drop it (the script watches its log)."""
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # before connect, so the window stays small
    s.connect(("127.0.0.1", port))
    s.sendall(b"GET " + path.encode() + b" HTTP/1.1\r\nHost: h\r\n\r\n")
    mark(marker)
    time.sleep(60)  # killed by the script


def disconnect(port, path, after):
    """Reads `after` bytes of a body and hangs up."""
    s = connect(port)
    s.sendall(b"GET " + path.encode() + b" HTTP/1.1\r\nHost: h\r\n\r\n")
    got = b""
    while len(got) < after:
        b = s.recv(65536)
        assert b, "the server closed first"
        got += b
    s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\x00\x00\x00\x00\x00\x00\x00")  # reset
    s.close()
    print("disconnected after %d bytes" % len(got))


def pipeline(port):
    """Three requests in one write on one connection: three responses in order, then the close."""
    s = connect(port)
    s.sendall(b"GET /x.ult/index.json HTTP/1.1\r\nHost: h\r\n\r\n"
              b"HEAD /x.ult HTTP/1.1\r\nHost: h\r\n\r\n"
              b"GET /missing.ult HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n")
    data = read_until_close(s)
    statuses = re.findall(rb"HTTP/1\.1 (\d{3}) ", data)
    assert statuses == [b"200", b"200", b"404"], statuses
    print("pipelined: " + " ".join(x.decode() for x in statuses))


def half_close(port, path, size):
    """Two pipelined requests, then the client shuts its sending side (as `nc -N` does): both are
    answered in full before the server closes."""
    s = connect(port)
    s.sendall(b"GET " + path.encode() + b" HTTP/1.1\r\nHost: h\r\n\r\n"
              b"GET " + path.encode() + b"/index.json HTTP/1.1\r\nHost: h\r\n\r\n")
    s.shutdown(socket.SHUT_WR)
    data = read_until_close(s)
    statuses = re.findall(rb"HTTP/1\.1 (\d{3}) ", data)
    assert statuses == [b"200", b"200"], (statuses, data[:200])
    body = data.split(b"\r\n\r\n", 1)[1]
    assert len(body) > size and body[size:size + 9] == b"HTTP/1.1 ", len(body)
    print("half-closed client: both responses, %d bytes" % len(data))


def hold(port, n):
    """Holds `n` idle connections; one more is answered 503; once they go, a new one is served."""
    held = [connect(port) for _ in range(n)]
    time.sleep(0.3)
    extra = connect(port)
    extra.sendall(b"GET /x.ult/index.json HTTP/1.1\r\nHost: h\r\n\r\n")
    data = read_until_close(extra)
    assert data.startswith(b"HTTP/1.1 503 "), data[:80]
    for h in held:
        h.close()
    for _ in range(50):
        time.sleep(0.1)
        s = connect(port)
        s.sendall(b"GET /x.ult/index.json HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n")
        if read_until_close(s).startswith(b"HTTP/1.1 200 "):
            print("limit: 503 over %d connections, served again after" % n)
            return
    raise AssertionError("not served again after the held connections closed")


if __name__ == "__main__":
    cmd, port = sys.argv[1], int(sys.argv[2])
    args = sys.argv[3:]
    if cmd == "slow-headers":
        slow_headers(port, float(args[0]), args[1])
    elif cmd == "slow-reader":
        slow_reader(port, args[0], args[1])
    elif cmd == "disconnect":
        disconnect(port, args[0], int(args[1]))
    elif cmd == "pipeline-and-hold":
        pipeline(port)
        half_close(port, "/x.ult", int(args[1]))
        hold(port, int(args[0]))
    else:
        sys.exit("unknown probe " + cmd)
