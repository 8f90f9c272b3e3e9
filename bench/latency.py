#!/usr/bin/env python3
"""End-to-end latency and throughput of a live stream.

    bench/latency.py [--ultron build/bin/ultron] [--fps 30] [--max-segment 5 ...] [DATA_DIR...]

For the built-in sample (90 frames of `ultron synth --kind constant`) and each
DATA_DIR (default ../shared/data/vlasic-samba, skipped when absent) it runs

    producer --TCP--> ultron encode -i tcp://127.0.0.1:0 -o - --max-segment S
                      | ultron decode -i - -o - --> consumer

on this machine. The producer (a thread here) sends each frame in one burst
at --fps and notes when its last byte went out; the consumer parses the PLY
stream decode writes and notes when each frame's last byte came out. Reported:

  frame latency    frame sent -> the same frame decoded out (p50, p99, max)
  segment latency  a segment's last frame sent -> encode reporting the segment
                   written and flushed (its stderr line, printed after the write)
  throughput       frames/s with the producer unpaced (as fast as TCP takes them)

Not a ctest: it takes about a minute and its numbers depend on the machine.
"""
import argparse
import os
import re
import socket
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "cli"))
from ply_stream_times import Reader, read_frame  # noqa: E402


def load_frames(path):
    """A directory of .ply frames (sorted by name) as one stream, and where each frame starts."""
    names = sorted(n for n in os.listdir(path) if n.endswith(".ply"))
    data, starts = bytearray(), []
    for n in names:
        starts.append(len(data))
        with open(os.path.join(path, n), "rb") as f:
            data += f.read()
    return bytes(data), starts


def percentile(values, p):
    v = sorted(values)
    if not v:
        return float("nan")
    k = min(len(v) - 1, max(0, int(round(p / 100.0 * (len(v) - 1)))))
    return v[k]


def run(ultron, data, starts, fps, max_segment):
    """One pipeline run; returns per-frame sent/out times and per-segment written times."""
    encode = subprocess.Popen([ultron, "encode", "-i", "tcp://127.0.0.1:0", "-o", "-", "--max-segment", max_segment],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    decode = subprocess.Popen([ultron, "decode", "-i", "-", "-o", "-"], stdin=encode.stdout,
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    encode.stdout.close()  # decode owns the pipe now
    port, segments, summary = [None], [], []
    port_known = threading.Event()

    def watch_encoder():
        for raw in encode.stderr:
            line, now = raw.decode(errors="replace").rstrip(), time.time()
            m = re.match(r"ultron encode: listening on tcp://127\.0\.0\.1:(\d+)$", line)
            if m:
                port[0] = int(m.group(1))
                port_known.set()
            m = re.match(r"segment (\d+): frames (\d+)-(\d+)", line)
            if m:
                segments.append((int(m.group(2)), int(m.group(3)), now))
            if line.startswith("encoded "):
                summary.append(line)
        port_known.set()

    out_times = []

    def consume():
        r = Reader(decode.stdout)
        while read_frame(r) is not None:
            out_times.append(time.time())

    threads = [threading.Thread(target=watch_encoder), threading.Thread(target=consume)]
    for t in threads:
        t.start()
    port_known.wait(30)
    if port[0] is None:
        raise SystemExit("latency.py: encode did not listen")
    sock = socket.create_connection(("127.0.0.1", port[0]))
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    ends = starts[1:] + [len(data)]
    sent = []
    t0 = time.time()
    for k, (s, e) in enumerate(zip(starts, ends)):
        if fps > 0:
            time.sleep(max(0.0, t0 + k / fps - time.time()))
        sock.sendall(data[s:e])
        sent.append(time.time())
    sock.close()
    encode.wait()
    decode.wait()
    for t in threads:
        t.join()
    if len(out_times) != len(sent):
        raise SystemExit("latency.py: %d frames sent, %d decoded" % (len(sent), len(out_times)))
    return sent, out_times, segments, summary


def untimed(data):
    # Frames keep their own time otherwise; arrival time is what a live capture has.
    return data.replace(b"\ncomment time ", b"\ncomment xxxx ")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--ultron", default=os.path.join(HERE, "..", "build", "bin", "ultron"))
    p.add_argument("--fps", type=float, default=30)
    p.add_argument("--max-segment", action="append", help="repeatable; default 5 and 30 (frames)")
    p.add_argument("data", nargs="*")
    a = p.parse_args()
    segs = a.max_segment or ["5", "30"]
    dirs = a.data or [os.path.join(HERE, "..", "..", "shared", "data", "vlasic-samba")]

    with tempfile.TemporaryDirectory() as tmp:
        sample = os.path.join(tmp, "sample")
        subprocess.run([a.ultron, "synth", "--kind", "constant", "--frames", "90", "-o", sample],
                       check=True, stderr=subprocess.DEVNULL)
        sequences = [("built-in sample", sample)]
        for d in dirs:
            if os.path.isdir(d):
                sequences.append((os.path.basename(os.path.normpath(d)), d))
            else:
                print("latency.py: %s absent, skipped" % d, file=sys.stderr)

        print("load average before: %.2f %.2f %.2f (%d cores)" % (os.getloadavg() + (os.cpu_count(),)))
        print("| sequence | frames | vertices | max-segment | frame latency p50 / p99 / max (ms) | "
              "segment latency p50 / p99 / max (ms) | throughput (frames/s) |")
        print("|---|---|---|---|---|---|---|")
        for name, path in sequences:
            data, starts = load_frames(path)
            data = untimed(data)
            header = data[:2000].decode(errors="replace")
            m = re.search(r"element vertex (\d+)", header)
            vertices = m.group(1) if m else "?"
            for seg in segs:
                sent, out, segments, _ = run(a.ultron, data, starts, a.fps, seg)
                lat = [(o - s) * 1000 for s, o in zip(sent, out)]
                seg_lat = [(w - sent[last]) * 1000 for _, last, w in segments]
                sent_u, out_u, _, _ = run(a.ultron, data, starts, 0, seg)
                throughput = len(out_u) / (out_u[-1] - sent_u[0])
                print("| %s | %d | %s | %s | %.0f / %.0f / %.0f | %.0f / %.0f / %.0f | %.1f |" % (
                    name, len(starts), vertices, seg, percentile(lat, 50), percentile(lat, 99), max(lat),
                    percentile(seg_lat, 50), percentile(seg_lat, 99), max(seg_lat), throughput), flush=True)
        print("load average after: %.2f %.2f %.2f" % os.getloadavg())


if __name__ == "__main__":
    main()
