#!/usr/bin/env python3
"""block_ratios.py TEST.pfm REF.pfm [BW BH]: the mean luminance ratio TEST/REF and the ratios of
BW x BH pixel blocks (default 32 x 48), their range and how many lie within 3% (docs/RESULTS.md)."""
import struct
import sys


def read_pfm(path):
    with open(path, "rb") as f:
        kind = f.readline().strip()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        data = f.read()
    channels = 3 if kind == b"PF" else 1
    v = struct.unpack(("<" if scale < 0 else ">") + "f" * (w * h * channels), data[: w * h * channels * 4])
    if channels == 1:
        return w, h, list(v)
    return w, h, [0.2126 * v[3 * i] + 0.7152 * v[3 * i + 1] + 0.0722 * v[3 * i + 2] for i in range(w * h)]


def main():
    (w, h, a), (w2, h2, b) = read_pfm(sys.argv[1]), read_pfm(sys.argv[2])
    if (w, h) != (w2, h2):
        sys.exit(f"sizes differ: {w}x{h} and {w2}x{h2}")
    bw = int(sys.argv[3]) if len(sys.argv) > 3 else 32
    bh = int(sys.argv[4]) if len(sys.argv) > 4 else 48
    ratios = []
    for by in range(h // bh):
        for bx in range(w // bw):
            sa = sb = 0.0
            for y in range(by * bh, (by + 1) * bh):
                row = y * w
                for x in range(bx * bw, (bx + 1) * bw):
                    sa += a[row + x]
                    sb += b[row + x]
            ratios.append(sa / sb if sb > 0 else float("nan"))
    ratios.sort()
    print(f"mean {sum(a) / len(a):.5f} ref {sum(b) / len(b):.5f} ratio {sum(a) / sum(b):.4f}; {len(ratios)} blocks "
          f"{bw}x{bh}: min {ratios[0]:.3f} max {ratios[-1]:.3f} within 3%: {sum(abs(r - 1) <= 0.03 for r in ratios)}"
          f"/{len(ratios)}")


if __name__ == "__main__":
    main()
