#!/usr/bin/env python3
"""Reads a binary little-endian PLY stream (what `ultron decode -o -` writes) on
stdin and prints, for each frame as soon as its last byte has arrived, one line:
`<frame number> <time.time()> <comment time or ->`. With --save DIR it also
writes each frame to DIR/frame_%05d.ply. For the live tests and the latency
benchmark: it shows when frames come out of a pipeline, not just that they do.
"""
import os
import struct
import sys
import time

SIZES = {"char": 1, "int8": 1, "uchar": 1, "uint8": 1, "short": 2, "int16": 2, "ushort": 2, "uint16": 2,
         "int": 4, "int32": 4, "uint": 4, "uint32": 4, "float": 4, "float32": 4, "double": 8, "float64": 8}
COUNT = {1: "<B", 2: "<H", 4: "<I"}


class Reader:
    """Buffered reads from a file descriptor; `pos` is the next unread byte."""

    def __init__(self, f):
        self.fd, self.buf, self.pos = f.fileno(), bytearray(), 0

    def need(self, n):
        """At least n unread bytes, unless the stream ends first."""
        while len(self.buf) - self.pos < n:
            if self.pos > (1 << 20):
                del self.buf[:self.pos]
                self.pos = 0
            chunk = os.read(self.fd, 1 << 16)
            if not chunk:
                return False
            self.buf += chunk
        return True

    def take(self, n):
        out = bytes(self.buf[self.pos:self.pos + n])
        self.pos += n
        return out

    def line(self):
        while True:
            i = self.buf.find(b"\n", self.pos)
            if i >= 0:
                return self.take(i + 1 - self.pos)
            if not self.need(len(self.buf) - self.pos + 1):
                return None


def truncated():
    raise SystemExit("ply_stream_times: stream ended inside a frame")


def read_list_element(r, count, props):
    """Records with list properties: their counts decide their sizes."""
    if len(props) == 1 and SIZES[props[0][1].decode()] == 1:
        # Triangles, the usual case: every count byte is 3, checked in one slice.
        es = SIZES[props[0][2].decode()]
        stride = 1 + 3 * es
        if r.need(count * stride) and r.buf[r.pos:r.pos + count * stride:stride] == b"\x03" * count:
            return r.take(count * stride)
    out = bytearray()
    for _ in range(count):
        for p in props:
            if p[0] == b"list":
                cs, es = SIZES[p[1].decode()], SIZES[p[2].decode()]
                if not r.need(cs):
                    truncated()
                c = r.take(cs)
                k = struct.unpack(COUNT[cs], c)[0]
                if not r.need(k * es):
                    truncated()
                out += c + r.take(k * es)
            else:
                size = SIZES[p[0].decode()]
                if not r.need(size):
                    truncated()
                out += r.take(size)
    return bytes(out)


def read_frame(r):
    """The bytes of one frame and its comment time, or None at the end."""
    raw, elements, when = bytearray(), [], "-"
    first = r.line()
    if first is None:
        return None
    raw += first
    while True:
        line = r.line()
        if line is None:
            raise SystemExit("ply_stream_times: stream ended inside a header")
        raw += line
        w = line.split()
        if w[:2] == [b"comment", b"time"]:
            when = w[2].decode()
        elif w[:1] == [b"element"]:
            elements.append((int(w[2]), []))
        elif w[:1] == [b"property"]:
            elements[-1][1].append(w[1:])
        elif w[:1] == [b"end_header"]:
            break
    for count, props in elements:
        if any(p[0] == b"list" for p in props):
            raw += read_list_element(r, count, props)
            continue
        n = count * sum(SIZES[p[0].decode()] for p in props)
        if not r.need(n):
            truncated()
        raw += r.take(n)
    return bytes(raw), when


def main():
    save = sys.argv[sys.argv.index("--save") + 1] if "--save" in sys.argv else None
    if save:
        os.makedirs(save, exist_ok=True)
    r = Reader(sys.stdin.buffer)
    k = 0
    while True:
        got = read_frame(r)
        if got is None:
            break
        raw, when = got
        print(k, "%.6f" % time.time(), when, flush=True)
        if save:
            with open(os.path.join(save, "frame_%05d.ply" % k), "wb") as f:
                f.write(raw)
        k += 1


if __name__ == "__main__":
    main()
