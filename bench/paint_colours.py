#!/usr/bin/env python3
"""Paints vertex colours onto ASCII PLY frames (ultron synth --ascii): each
channel 127.5 + 127 sin(FREQ * coordinate + channel), a function of position,
so each frame has its own colours as a capture's lighting would give. The
colour term of `ultron encode --color-tolerance` was measured on these
(README, "Varying topology"); no data set in ../shared/data carries colours.

usage: bench/paint_colours.py IN_DIR OUT_DIR FREQ
"""
import math
import os
import sys


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__.strip().splitlines()[-1])
    src, dst, freq = sys.argv[1], sys.argv[2], float(sys.argv[3])
    os.makedirs(dst, exist_ok=True)
    for name in sorted(os.listdir(src)):
        if not name.endswith('.ply'):
            continue
        lines = open(os.path.join(src, name)).read().split('\n')
        if lines[1] != 'format ascii 1.0':
            sys.exit(f'{name}: not an ASCII PLY (write the frames with ultron synth --ascii)')
        end = lines.index('end_header')
        header = lines[:end]
        vertices = int(next(l for l in header if l.startswith('element vertex')).split()[2])
        out = []
        for line in header:
            out.append(line)
            if line == 'property float z':
                out += ['property uchar red', 'property uchar green', 'property uchar blue']
        out.append('end_header')
        for line in lines[end + 1:end + 1 + vertices]:
            xyz = [float(v) for v in line.split()[:3]]
            rgb = [int(127.5 + 127 * math.sin(freq * xyz[c] + c)) for c in range(3)]
            out.append(line + ' %d %d %d' % tuple(rgb))
        out += lines[end + 1 + vertices:]
        open(os.path.join(dst, name), 'w').write('\n'.join(out))


if __name__ == '__main__':
    main()
