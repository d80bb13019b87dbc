"""metrolux.load, Scene.info, Scene.from_arrays (arrays round-trip, the furnace)."""
import json

import numpy as np
import pytest

import metrolux
from conftest import SCENES, run_cli


def test_load_every_format():
    for spec in ["cornell", SCENES / "cornell_box_tinyobjloader" / "cornell_box.obj",
                 SCENES / "beethoven" / "beethoven.ply", str(SCENES / "gltf")]:
        if str(spec).endswith("gltf"):
            files = sorted((SCENES / "gltf").rglob("*.gltf")) + sorted((SCENES / "gltf").rglob("*.glb"))
            if not files:
                continue
            spec = files[0]
        scene = metrolux.load(spec)
        assert len(scene.triangles) > 0 and len(scene.materials) > 0
        assert scene.vertices.shape[1] == 3 and scene.vertices.dtype == np.float32


def test_info_is_the_cli_info_json():
    cli = json.loads(run_cli("info", "cornell", "--json").stdout)
    info = metrolux.load("cornell").info()
    for d in (cli, info):
        d["memory"].pop("peak_rss_bytes")
    assert info == cli
    assert metrolux.load("cornell").info(patches=1000)["patches"] >= 900


def test_sky_and_lights():
    scene = metrolux.load("cornell", sky=[0.1, 0.2, 0.3],
                          lights=[[0, 1.5, 0, 0.2, 0, 0, 0, 0, 0.2, 5, 5, 5]])
    base = metrolux.load("cornell")
    assert len(scene.triangles) == len(base.triangles) + 2
    image = metrolux.render(scene, width=16, height=16, spp=1, rays=20_000)
    assert image.shape == (16, 16, 3)


def cube(size=1.0, inward=True):
    """A closed cube [-s, s]^3 of 12 triangles, fronts facing in (or out)."""
    s = size
    v = np.array([[x, y, z] for x in (-s, s) for y in (-s, s) for z in (-s, s)], dtype=np.float64)
    idx = lambda x, y, z: (x > 0) * 4 + (y > 0) * 2 + (z > 0)  # noqa: E731
    quads = []
    for axis in range(3):
        for sign in (-1, 1):
            corners = []
            for a in (-1, 1):
                for b in (-1, 1):
                    p = [0, 0, 0]
                    p[axis] = sign
                    p[(axis + 1) % 3] = a
                    p[(axis + 2) % 3] = b
                    corners.append(idx(*p))
            c00, c01, c10, c11 = corners
            # (a, b) = (-1,-1), (-1,1), (1,-1), (1,1): the quad c00 c10 c11 c01 faces +axis*?
            quad = [c00, c10, c11, c01]
            # orient: the normal of (c10 - c00) x (c01 - c00) is +axis; inward means -sign
            if (sign > 0) == inward:
                quad = quad[::-1]
            quads.append(quad)
    tris = []
    for q in quads:
        tris += [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
    return v, np.array(tris, dtype=np.int64)


def test_from_arrays_round_trips_the_arrays():
    v, t = cube()
    ids = np.arange(12) % 2
    mats = [{"name": "a", "kd": [0.5, 0.4, 0.3]}, {"name": "b", "kd": 0.2, "Le": 1, "two_sided_emission": False}]
    scene = metrolux.Scene.from_arrays(v, t, ids, mats)
    # The mesh is cleaned as a loaded one is (its vertices renumbered): every triangle keeps its
    # corners' positions and its material.
    assert np.array_equal(scene.vertices[scene.triangles], v.astype(np.float32)[t])
    assert np.array_equal(scene.material_ids, ids)
    assert scene.materials[0]["name"] == "a"
    assert np.allclose(scene.materials[0]["kd"], [0.5, 0.4, 0.3])
    assert scene.materials[1]["Le"] == (1.0, 1.0, 1.0)
    again = metrolux.Scene.from_arrays(scene.vertices, scene.triangles, scene.material_ids, scene.materials)
    assert np.array_equal(again.vertices, scene.vertices) and np.array_equal(again.triangles, scene.triangles)
    assert again.materials == scene.materials


@pytest.mark.parametrize("rho", [0.3, 0.6])
def test_from_arrays_furnace(rho):
    # A closed box, every side emitting Le into it with albedo rho: the radiance of every inner
    # side is Le / (1 - rho) (the geometric series of the reflections).
    v, t = cube(inward=True)
    le = 1.0
    scene = metrolux.Scene.from_arrays(v, t, np.zeros(12, dtype=np.int64), [{"kd": rho, "Le": le}])
    sol = metrolux.solve(scene, rays=200_000, patches=200, seed=3)
    inner = sol.patch_radiance()["radiance"][:, 0]
    expected = le / (1 - rho)
    assert inner.shape[0] >= 150
    assert abs(inner.mean() / expected - 1) < 0.01, inner.mean()  # measured: 0.03%
    assert np.abs(inner / expected - 1).max() < 0.15, (inner.min(), inner.max())
    outer = sol.patch_radiance()["radiance"][:, 1]
    assert np.abs(outer).max() == 0  # nothing reaches the outside; one-sided emission


def test_from_arrays_errors():
    v, t = cube()
    ids = np.zeros(12, dtype=np.int64)
    with pytest.raises(ValueError, match=r"triangles\[0\].*out of range"):
        metrolux.Scene.from_arrays(v, t + 100, ids, [{}])
    with pytest.raises(ValueError, match=r"material_ids\[0\]"):
        metrolux.Scene.from_arrays(v, t, ids + 5, [{}])
    with pytest.raises(ValueError, match="vertices"):
        metrolux.Scene.from_arrays(v[:, :2], t, ids, [{}])
    with pytest.raises(ValueError, match="kd"):
        metrolux.Scene.from_arrays(v, t, ids, [{"kd": "red"}])
    with pytest.raises(ValueError, match=r"uvs: expected shape \(8, 2\)"):
        metrolux.Scene.from_arrays(v, t, ids, [{}], uvs=np.zeros((7, 2)))
    with pytest.raises(ValueError, match=r"uvs\[3\]"):
        metrolux.Scene.from_arrays(v, t, ids, [{}], uvs=np.array([[0, 0]] * 3 + [[np.inf, 0]] * 5))


def test_from_arrays_uvs_are_kept():
    v, t = cube()
    ids = np.zeros(12, dtype=np.int64)
    uvs = np.stack([v[:, 0] * 0.5 + 0.5, v[:, 1] * 0.5 + 0.5], axis=1)
    scene = metrolux.Scene.from_arrays(v, t, ids, [{}], uvs=uvs)
    assert scene.uvs.shape == (8, 2)
    for p, uv in zip(scene.vertices, scene.uvs):  # the clean-up may reorder the vertices
        assert np.allclose(uv, [p[0] * 0.5 + 0.5, p[1] * 0.5 + 0.5])
    assert metrolux.Scene.from_arrays(v, t, ids, [{}]).uvs is None
