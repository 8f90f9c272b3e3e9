#!/usr/bin/env python3
"""A live PLY producer for the tests and the latency benchmark.

Sends PLY frames (a file of concatenated frames, or a directory) over TCP (or stdout) the way a
reconstruction process would: in random-sized writes with random pauses,
optionally paced at a frame rate, optionally dying in the middle of a frame.

  ply_producer.py FRAMES --connect HOST:PORT     # to `encode -i tcp://HOST:PORT`
  ply_producer.py FRAMES --listen PORT_FILE      # for `encode -i tcp-connect://...`;
                                                     # writes the chosen port to PORT_FILE
  ply_producer.py FRAMES --stdout                # to `encode -i -`
Options: --seed N, --max-write BYTES, --max-pause SECONDS, --fps F (one frame
per 1/F s), --count N (the first N frames only), --untimed (hide `comment time`, so
the encoder stamps arrival times), --die-in-frame K (send half of frame K, then
exit abruptly),
--quiet-after SECONDS (keep the connection open, silent, before closing),
--sent-log FILE (one line per frame: index and the time.time() its last byte went out).
"""
import argparse
import os
import random
import socket
import sys
import time


def frame_starts(data):
    """Byte offsets of each frame: where a PLY header starts ('ply' then 'format')."""
    starts, at = [], 0
    while True:
        i = data.find(b"ply\nformat ", at)
        if i < 0:
            return starts
        starts.append(i)
        at = i + 4


def load_frames(path):
    """A stream file of concatenated frames, or a directory of .ply files (sorted by name)."""
    if os.path.isdir(path):
        names = sorted(n for n in os.listdir(path) if n.endswith(".ply"))
        parts = [open(os.path.join(path, n), "rb").read() for n in names]
        data, starts = b"".join(parts), []
        at = 0
        for part in parts:
            starts.append(at)
            at += len(part)
        return data, starts
    data = open(path, "rb").read()
    return data, frame_starts(data)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("frames")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--connect")
    g.add_argument("--listen")
    g.add_argument("--stdout", action="store_true")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--max-write", type=int, default=20000)
    p.add_argument("--max-pause", type=float, default=0.0)
    p.add_argument("--fps", type=float, default=0.0)
    p.add_argument("--die-in-frame", type=int, default=-1)
    p.add_argument("--count", type=int, default=-1)
    p.add_argument("--untimed", action="store_true")
    p.add_argument("--quiet-after", type=float, default=0.0)
    p.add_argument("--sent-log")
    a = p.parse_args()

    data, starts = load_frames(a.frames)
    if a.untimed:  # same length, so the offsets stay right; frames then get their arrival time
        data = data.replace(b"\ncomment time ", b"\ncomment xxxx ")
    ends = starts[1:] + [len(data)]
    if a.count >= 0:
        starts, ends = starts[:a.count], ends[:a.count]
    rng = random.Random(a.seed)

    if a.connect:
        host, port = a.connect.rsplit(":", 1)
        out = socket.create_connection((host, int(port)))
        send = out.sendall
    elif a.listen:
        server = socket.socket()
        server.bind(("127.0.0.1", 0))
        server.listen(1)
        tmp = a.listen + ".tmp"
        with open(tmp, "w") as f:
            f.write(str(server.getsockname()[1]))
        os.rename(tmp, a.listen)  # the port file appears whole
        out, _ = server.accept()
        server.close()
        send = out.sendall
    else:
        out = None
        fd = sys.stdout.buffer.fileno()

        def send(b):
            view = memoryview(b)
            while view:
                n = os.write(fd, view)
                view = view[n:]

    log = open(a.sent_log, "w") if a.sent_log else None
    t0 = time.time()
    for k, (s, e) in enumerate(zip(starts, ends)):
        if a.fps > 0:
            time.sleep(max(0.0, t0 + k / a.fps - time.time()))
        if k == a.die_in_frame:
            e = s + (e - s) // 2
        at = s
        while at < e:
            n = min(e - at, rng.randint(1, a.max_write))
            send(data[at:at + n])
            at += n
            if a.max_pause > 0 and rng.random() < 0.25:
                time.sleep(rng.uniform(0, a.max_pause))
        if log:
            log.write("%d %.6f\n" % (k, time.time()))
            log.flush()
        if k == a.die_in_frame:
            os._exit(3)  # dies: no clean shutdown, the kernel closes the socket
    if a.quiet_after > 0:
        time.sleep(a.quiet_after)
    if out:
        out.close()


if __name__ == "__main__":
    main()
