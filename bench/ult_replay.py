#!/usr/bin/env python3
"""Writes a copy of a .ult as a live writer would: the prefix, then one chunk
at a time with a pause after each segment, flushed, and the index and footer
last. Logs "segment_number monotonic_ns" after each segment reaches the file,
so a load client can measure how long the server took to deliver it.

usage: ult_replay.py SOURCE.ult DEST.ult TIMES.txt SECONDS_PER_SEGMENT"""
import os
import struct
import sys
import time

src, dst, times, pause = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
data = open(src, "rb").read()
tmp = dst + ".part"  # hidden from the catalogue until the prefix is there
out = open(tmp, "wb")
log = open(times, "w")
at, first = 8, True
out.write(data[:8])
while at + 16 <= len(data):
    length, kind = struct.unpack_from("<I4s", data, at)
    end = at + 16 + length
    if kind == b"sidx":  # index and footer: the rest, at close
        break
    out.write(data[at:end])
    out.flush()
    if first:
        os.rename(tmp, dst)
        first = False
    if kind == b"SEGM":
        log.write("%d %d\n" % (struct.unpack_from("<Q", data, at + 8)[0], time.monotonic_ns()))
        log.flush()
        time.sleep(pause)
    at = end
out.write(data[at:])
out.close()
