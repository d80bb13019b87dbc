#!/usr/bin/env python3
"""Sweep a setting and print each image's error against a path-traced reference: the research loop
(one reference, many runs, RMSE and relative MSE) without files or a shell.

    PYTHONPATH=build/release/python python3 examples/sweep_vs_reference.py \
        [--scene cornell] [--setting rays] [--values 100000,300000,1000000] [--quick]
"""
import argparse
import pathlib
import time

import metrolux

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--scene", default="cornell")
parser.add_argument("--setting", default="rays", help="a key of metrolux.settings_table()")
parser.add_argument("--values", default=None, help="comma-separated values of the setting")
parser.add_argument("--reference-spp", type=int, default=None, help="path tracer samples per pixel")
parser.add_argument("--quick", action="store_true", help="tiny settings (the test suite's)")
parser.add_argument("--out", default=".", help="folder for the reference image")
args = parser.parse_args()

size = dict(width=48, height=36) if args.quick else dict(width=256, height=192)
ref_spp = args.reference_spp or (16 if args.quick else 1024)
values = args.values.split(",") if args.values else (
    ["20000", "80000"] if args.quick else ["100000", "300000", "1000000", "3000000"])
# Values as the table's types: ints where they parse as ints, floats, else strings.
def typed(v):
    for kind in (int, float):
        try:
            return kind(v)
        except ValueError:
            pass
    return v

t0 = time.monotonic()
reference = metrolux.render(args.scene, method="path", spp=ref_spp, seed=12345, **size)
print(f"reference: path tracer, {ref_spp} spp, {time.monotonic() - t0:.1f} s")
metrolux.write_image(pathlib.Path(args.out) / "reference.exr", reference)

fixed = dict(size, spp=4) if args.quick else dict(size)
if args.setting != "rays" and args.quick:
    fixed["rays"] = 50_000
print(f"{args.setting:>14} {'seconds':>8} {'RMSE':>10} {'relMSE':>10}")
for value in values:
    t0 = time.monotonic()
    image = metrolux.render(args.scene, **dict(fixed, **{args.setting: typed(value)}))
    d = metrolux.compare(image, reference)
    print(f"{value:>14} {time.monotonic() - t0:8.2f} {d['rmse']:10.5f} {d['rel_mse']:10.5f}")
