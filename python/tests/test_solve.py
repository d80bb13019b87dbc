"""metrolux.solve: the Solution's stats, arrays, bake (byte-identical to the CLI's) and render."""
import numpy as np

import metrolux
from conftest import FAST, cli_flags, run_cli

SOLVE = dict(rays=100_000, patches=400)


def test_solution_arrays_and_stats():
    sol = metrolux.solve("cornell", **SOLVE)
    assert sol.stats["method"] == "metropolis" and sol.stats["rays"] >= 100_000
    assert sol.stats["options"]["patches"] == 400
    p = sol.patch_radiance()
    n = sol.patch_count
    assert p["radiance"].shape == (n, 2, 3) and p["radiance"].dtype == np.float32
    assert p["positions"].shape == (n, 3) and p["normals"].shape == (n, 3) and p["areas"].shape == (n,)
    assert np.allclose(np.linalg.norm(p["normals"], axis=1), 1, atol=1e-5)
    assert (p["radiance"] >= 0).all() and p["radiance"][:, 0].max() > 0
    # the light's patches carry its Le
    assert p["radiance"][:, 0].max() >= 10
    v = sol.vertex_radiance(exposure=-2)
    assert v["positions"].shape == v["normals"].shape == v["radiance"].shape == v["colors"].shape
    assert v["triangles"].shape == (2 * n, 3)  # both sides of every patch
    assert v["triangles"].max() < len(v["positions"])
    assert (v["colors"] <= 1).all()


def test_bake_equals_the_cli_bake_byte_for_byte(tmp_path):
    run_cli("bake", "cornell", tmp_path / "cli.ply", "-q", *cli_flags(SOLVE))
    sol = metrolux.solve("cornell", **SOLVE)
    sol.bake(tmp_path / "py.ply")
    assert (tmp_path / "py.ply").read_bytes() == (tmp_path / "cli.ply").read_bytes()
    sol.bake(str(tmp_path / "py.glb"), exposure=1, scale=0.01)
    assert (tmp_path / "py.glb").stat().st_size > 0


def test_solution_render_and_camera():
    sol = metrolux.solve("cornell", **dict(SOLVE, width=64, height=48))
    cam = sol.camera
    assert cam["width"] == 64 and cam["height"] == 48
    image = sol.render(spp=2)
    assert image.shape == (48, 64, 3) and image.max() > 0
    moved = sol.render(dict(eye=[0, 1, 3.5], width=32, height=32), spp=1)
    assert moved.shape == (32, 32, 3)
    preview = sol.render(preview=True, aovs=["albedo"])
    assert preview["image"].shape == (48, 64, 3) and preview["albedo"].shape == (48, 64, 3)


def test_solution_render_gather_equals_a_full_render():
    # The final gather reads only the final state: solve + render == render, bit for bit.
    settings = dict(FAST, patches=400)
    full = metrolux.render("cornell", **settings)
    sol = metrolux.solve("cornell", **settings)
    assert np.array_equal(sol.render(), full)


def test_solution_render_denoised_equals_a_full_render():
    settings = dict(FAST, patches=400)
    full = metrolux.render("cornell", denoise=True, aovs=["noisy"], **settings)
    sol = metrolux.solve("cornell", **settings)
    mine = sol.render(denoise=True, aovs=["noisy"])
    assert np.array_equal(mine["image"], full["image"]) and np.array_equal(mine["noisy"], full["noisy"])


def test_path_method_has_no_solution():
    import pytest

    with pytest.raises(ValueError, match="path"):
        metrolux.solve("cornell", method="path")
