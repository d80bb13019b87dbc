#!/usr/bin/env python3
"""A/B of two metrolux binaries' solutions over seeds (no NumPy needed).

For each seed, both binaries render the patch solution (--preview: no camera-sample noise, the
image is the solver's Ld seen through the camera) to PFM; per block of pixels the mean over the
seeds and its standard error are compared. If the two estimators are the same, the z-scores of
the differences are standard normal: |z| > 3 in about 0.3% of the blocks, and the per-block
variance ratio near 1.

usage: ab_solution_stats.py OLD NEW SEEDS BLOCK -- RENDER-ARGS...
"""
import math, os, struct, subprocess, sys, tempfile

def read_pfm(path):
    with open(path, 'rb') as f:
        kind = f.readline().strip()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        n = w * h * (3 if kind == b'PF' else 1)
        fmt = ('<' if scale < 0 else '>') + 'f' * n
        data = struct.unpack(fmt, f.read(4 * n))
    c = 3 if kind == b'PF' else 1
    lum = [0.2126 * data[c * i] + 0.7152 * data[c * i + 1] + 0.0722 * data[c * i + 2] for i in range(w * h)]
    return w, h, lum

def blocks(w, h, lum, b):
    out = []
    for by in range(0, h, b):
        for bx in range(0, w, b):
            s = [lum[y * w + x] for y in range(by, min(h, by + b)) for x in range(bx, min(w, bx + b))]
            out.append(sum(s) / len(s))
    return out

def main():
    old, new, seeds, block = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    args = sys.argv[sys.argv.index('--') + 1:]
    tmp = tempfile.mkdtemp(prefix='ab_')
    runs = {old: [], new: []}
    for k in range(1, seeds + 1):
        for exe in (old, new):  # interleaved
            out = os.path.join(tmp, f'{len(runs[exe])}_{abs(hash(exe))}.pfm')
            subprocess.run([exe, 'render', *args, '--seed', str(k), '-o', out, '-q'], check=True)
            w, h, lum = read_pfm(out)
            runs[exe].append(blocks(w, h, lum, block))
    nb = len(runs[old][0])
    def stats(r, j):
        xs = [run[j] for run in r]
        m = sum(xs) / len(xs)
        v = sum((x - m) ** 2 for x in xs) / (len(xs) - 1)
        return m, v
    zs, ratios, rel = [], [], []
    for j in range(nb):
        mo, vo = stats(runs[old], j)
        mn, vn = stats(runs[new], j)
        if mo <= 0 and mn <= 0:
            continue
        se = math.sqrt((vo + vn) / seeds)
        if se > 0:
            zs.append((mn - mo) / se)
        if vo > 0:
            ratios.append(vn / vo)
        rel.append((mn - mo) / max(mo, 1e-30))
    zs_abs = sorted(abs(z) for z in zs)
    ratios.sort()
    mean_z = sum(zs) / len(zs)
    print(f'blocks {len(zs)}, seeds {seeds} each')
    print(f'z of the mean difference: mean {mean_z:+.3f} (expect 0 +- {1/math.sqrt(len(zs)):.3f} if independent), '
          f'rms {math.sqrt(sum(z*z for z in zs)/len(zs)):.3f} (expect ~1), max |z| {zs_abs[-1]:.2f}, '
          f'|z|>3: {sum(1 for z in zs_abs if z > 3)} of {len(zs)}')
    print(f'variance ratio new/old per block: median {ratios[len(ratios)//2]:.3f}, '
          f'geometric mean {math.exp(sum(math.log(r) for r in ratios if r > 0)/len(ratios)):.3f}')
    def whole(r):
        xs = [sum(run) / nb for run in r]
        m = sum(xs) / len(xs)
        return m, sum((x - m) ** 2 for x in xs) / (len(xs) - 1)
    mo, vo = whole(runs[old])
    mn, vn = whole(runs[new])
    z = (mn - mo) / math.sqrt((vo + vn) / seeds)
    print(f'image mean: old {mo:.6g} (sd over seeds {math.sqrt(vo):.3g}), new {mn:.6g} (sd {math.sqrt(vn):.3g}): '
          f'{(mn/mo-1)*100:+.3f}%, z {z:+.2f}')

main()
