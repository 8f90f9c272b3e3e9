#!/usr/bin/env python3
"""Peak memory of `ultron encode` against the length of its input.

    bench/encoder_memory.py [--ultron build/bin/ultron] [--frames 90,900,9000]
                            [--varying-frames 30,120,240] [DATA_DIR...]

The encoder holds the open segment and its read-ahead queue, never the whole
stream, so its peak RSS must not grow with the number of frames. This runs

    ultron synth --kind K --frames N -o - | ultron encode -i - -o OUT.ult --qp 10

for each N (the built-in constant sample, and the varying one with
--tolerance 0.0003, which adds the tracker), and `ultron encode -i DATA_DIR`
for each DATA_DIR, and prints the encoder's own peak RSS (wait4's ru_maxrss
of that process alone), the bytes written and the time. Not a ctest: the
constant runs take about a minute, the varying ones a few.
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def peak_rss_mb(pid):
    _, status, usage = os.wait4(pid, 0)
    if not os.WIFEXITED(status) or os.WEXITSTATUS(status) != 0:
        sys.exit(f"encoder_memory: ultron encode failed (status {status})")
    return usage.ru_maxrss / 1024.0  # Linux reports KiB


def synth_run(ultron, kind, frames, extra, out):
    start = time.monotonic()
    synth = subprocess.Popen([ultron, "synth", "--kind", kind, "--frames", str(frames), "-o", "-"],
                             stdout=subprocess.PIPE)
    encode = subprocess.Popen([ultron, "encode", "-i", "-", "-o", out, "--qp", "10", "-q"] + extra,
                              stdin=synth.stdout)
    synth.stdout.close()  # encode alone holds the pipe: synth sees it close
    rss = peak_rss_mb(encode.pid)
    if synth.wait() != 0:
        sys.exit("encoder_memory: ultron synth failed")
    return rss, time.monotonic() - start


def data_run(ultron, path, out):
    start = time.monotonic()
    encode = subprocess.Popen([ultron, "encode", "-i", path, "-o", out, "--qp", "10", "-q"])
    return peak_rss_mb(encode.pid), time.monotonic() - start


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ultron", default=os.path.join(HERE, "..", "build", "bin", "ultron"))
    ap.add_argument("--frames", default="90,900,9000")
    ap.add_argument("--varying-frames", default="30,120,240")
    ap.add_argument("data", nargs="*")
    a = ap.parse_args()
    runs = [("constant", int(n), []) for n in a.frames.split(",") if n]
    runs += [("varying", int(n), ["--tolerance", "0.0003"]) for n in a.varying_frames.split(",") if n]
    print("| input | frames | peak RSS (MB) | bytes | seconds |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out.ult")
        for kind, frames, extra in runs:
            rss, seconds = synth_run(a.ultron, kind, frames, extra, out)
            label = f"built-in {kind}" + (" --tolerance 0.0003" if extra else "")
            print(f"| {label} | {frames} | {rss:.1f} | {os.path.getsize(out)} | {seconds:.1f} |", flush=True)
        for path in a.data:
            if not os.path.isdir(path):
                print(f"encoder_memory: skipping {path} (not a directory)", file=sys.stderr)
                continue
            frames = sum(1 for n in os.listdir(path) if n.endswith(".ply"))
            rss, seconds = data_run(a.ultron, path, out)
            print(f"| {os.path.basename(os.path.normpath(path))} | {frames} | {rss:.1f} | {os.path.getsize(out)} | {seconds:.1f} |",
                  flush=True)


if __name__ == "__main__":
    main()
