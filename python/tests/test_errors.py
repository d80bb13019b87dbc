"""Bad settings raise ValueError naming the key and its range; bad files metrolux.Error naming the file."""
import pytest

import metrolux


@pytest.mark.parametrize("call", [metrolux.render, metrolux.solve, metrolux.load])
def test_bad_values_name_the_key_and_range(call):
    with pytest.raises(ValueError, match=r"spp.*must be in \[1, "):
        call("cornell", spp=0)
    with pytest.raises(ValueError, match=r"large_step_probability.*must be in"):
        call("cornell", large_step_probability=2.0)
    with pytest.raises(ValueError, match=r"method.*unknown value 'nope'.*metropolis"):
        call("cornell", method="nope")
    with pytest.raises(ValueError, match=r"unknown setting 'bogus'.*known: method"):
        call("cornell", bogus=1)
    with pytest.raises(ValueError, match=r"seed.*integer"):
        call("cornell", seed=1.5)
    with pytest.raises(ValueError, match=r"patches"):
        call("cornell", patches="many")


def test_rays_and_time_exclude_each_other():
    with pytest.raises(ValueError, match="rays and time_seconds"):
        metrolux.render("cornell", rays=1000, time_seconds=1)


def test_bad_files_name_the_file(tmp_path):
    with pytest.raises(metrolux.Error, match="no_such_scene.obj"):
        metrolux.load(tmp_path / "no_such_scene.obj")
    bad = tmp_path / "bad.json"
    bad.write_text('{"meshes": [{"builtin": "cornell"}], "render": {"spp": -3}}')
    with pytest.raises(metrolux.Error, match=r"bad.json.*render.spp"):
        metrolux.render(bad)
    broken = tmp_path / "broken.obj"
    broken.write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    with pytest.raises(metrolux.Error, match="broken.obj"):
        metrolux.load(broken)
    with pytest.raises(metrolux.Error, match="not_a_builtin_scene: not a built-in scene"):
        metrolux.load("not_a_builtin_scene")


def test_call_arguments():
    with pytest.raises(ValueError, match="aovs"):
        metrolux.render("cornell", aovs=["bogus"])
    with pytest.raises(ValueError, match="eye"):
        metrolux.render("cornell", eye=[1, 2])
    with pytest.raises(ValueError, match="camera"):
        metrolux.render("cornell", eye=[0, 0, 0], target=[0, 0, 0], spp=1, rays=1000)
    with pytest.raises(ValueError, match="sky"):
        metrolux.load("cornell", sky=[-1, 0, 0])
    with pytest.raises(ValueError, match="12 numbers"):
        metrolux.load("cornell", lights=[[1, 2, 3]])
    sol = metrolux.solve("cornell", rays=2000, patches=50)
    with pytest.raises(ValueError, match="exposure"):
        sol.bake("x.glb", exposure=100)
    with pytest.raises(ValueError, match="jpg|extension"):
        sol.bake("x.jpg")
