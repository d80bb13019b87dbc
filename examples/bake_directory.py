#!/usr/bin/env python3
"""Bake every scene of a folder (OBJ, PLY, glTF, JSON) into vertex-coloured glTF binaries for an engine,
with one solve per scene and a summary line each; a scene that fails is reported and skipped.

    PYTHONPATH=build/release/python python3 examples/bake_directory.py [FOLDER] [--out bakes] [--quick]
"""
import argparse
import pathlib
import time

import metrolux

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("folder", nargs="?", default="data/scenes/cornell_box_mcguire")
parser.add_argument("--out", default="bakes", help="folder for the .glb files")
parser.add_argument("--exposure", type=float, default=0.0, help="stops, for the COLOR_0 attribute")
parser.add_argument("--quick", action="store_true", help="tiny settings and at most 2 scenes (the test suite's)")
args = parser.parse_args()

out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
scenes = sorted(p for p in pathlib.Path(args.folder).rglob("*")
                if p.suffix.lower() in {".obj", ".ply", ".gltf", ".glb", ".json"})
if args.quick:
    scenes = scenes[:2]
settings = dict(rays=50_000, patches=500) if args.quick else dict(rays=5_000_000)
failed = 0
for path in scenes:
    t0 = time.monotonic()
    try:
        sol = metrolux.solve(path, **settings)
        target = out / (path.stem + ".glb")
        sol.bake(target, exposure=args.exposure)
    except (metrolux.Error, ValueError) as e:
        failed += 1
        print(f"{path}: failed: {e}")
        continue
    radiance = sol.patch_radiance()["radiance"]
    print(f"{path.name}: {sol.patch_count} patches, max radiance {radiance.max():.3g}, "
          f"{time.monotonic() - t0:.1f} s -> {target}")
print(f"{len(scenes) - failed} of {len(scenes)} scenes baked into {out}")
