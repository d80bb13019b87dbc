#!/usr/bin/env python3
"""Render a scene into a NumPy array and look at it with NumPy: exposure, a luminance histogram and a
row profile printed as text, the image saved as PNG (and plotted with matplotlib when it is there).

    PYTHONPATH=build/release/python python3 examples/render_and_plot.py [--scene cornell] [--quick]
"""
import argparse
import pathlib

import metrolux  # first: it finds the NumPy it was built with if this interpreter has none
import numpy as np

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--scene", default="cornell", help="built-in name, mesh or JSON scene")
parser.add_argument("--quick", action="store_true", help="tiny settings (the test suite's)")
parser.add_argument("--out", default=".", help="folder for the images")
args = parser.parse_args()
out = pathlib.Path(args.out)

settings = dict(width=96, height=72, spp=4, rays=100_000) if args.quick else dict(width=512, height=384)
result = metrolux.render(args.scene, stats=True, **settings)
image, stats = result["image"], result["stats"]
print(f"{args.scene}: {image.shape[1]}x{image.shape[0]}, {stats['rays']} solver rays in {stats['seconds']:.2f} s, "
      f"image pass {stats['image_pass']['seconds']:.2f} s")

# Luminance (Rec. 709) and an exposure that puts the median at middle grey.
lum = image @ np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)
median = float(np.median(lum[lum > 0])) if (lum > 0).any() else 1.0
exposure = float(np.log2(0.18 / median))
print(f"luminance: mean {lum.mean():.4f}, median {median:.4f}, max {lum.max():.3f} -> exposure {exposure:+.2f} stops")

# A histogram of log2 luminance, as text.
counts, edges = np.histogram(np.log2(np.maximum(lum, 1e-6)), bins=12, range=(-12, 4))
for c, lo in zip(counts, edges):
    print(f"  2^{lo:+5.1f} {'#' * int(60 * c / max(1, counts.max()))}")

# The middle row's luminance, as a sparkline.
row = lum[lum.shape[0] // 2]
bars = " .:-=+*#%@"
scaled = np.clip(row / max(row.max(), 1e-6) * (len(bars) - 1), 0, len(bars) - 1).astype(int)
print("middle row: " + "".join(bars[i] for i in scaled[:: max(1, len(row) // 64)]))

png = out / f"{pathlib.Path(args.scene).stem}.png"
metrolux.write_image(png, image, exposure=exposure, tonemap=True)
print(f"wrote {png}")
try:
    import matplotlib.pyplot as plt
except ImportError:
    pass
else:
    plt.imshow(np.clip(image * 2.0**exposure, 0, 1) ** (1 / 2.2))
    plt.title(args.scene)
    plt.savefig(out / "plot.png")
    print(f"wrote {out / 'plot.png'}")
