"""Lights from keyword settings (the settings table's sky/sun rows): a sun and an HDR sky light a
bare mesh, equal to the CLI bit for bit; a malformed sun names the setting."""
import numpy as np
import pytest

import metrolux
from conftest import FAST, SCENES, cli_flags, run_cli

BUNNY = SCENES / "stanford_bunny" / "bun_zipper.ply"


def test_sun_lights_a_bare_mesh_and_equals_the_cli(tmp_path):
    settings = dict(FAST, sun="0.3,1,0.2,3")
    image = metrolux.render(str(BUNNY), **settings)
    assert image.shape == (48, 64, 3) and float(image.mean()) > 0
    out = tmp_path / "cli.exr"
    run_cli("render", BUNNY, "-q", "-o", out, *cli_flags(settings))
    assert np.array_equal(image, metrolux.read_image(out))


def test_hdr_sky_from_a_file(tmp_path):
    sky = np.full((8, 16, 3), 0.2, dtype=np.float32)
    sky[2, 9] = [50, 40, 30]  # one bright texel above the horizon
    path = tmp_path / "sky.exr"
    metrolux.write_image(str(path), sky)
    image = metrolux.render(str(BUNNY), sky=str(path), sky_rotate=45, **FAST)
    assert float(image.mean()) > 0


def test_malformed_sun_names_the_setting():
    with pytest.raises(Exception, match="--sun"):
        metrolux.render(str(BUNNY), sun="0,0,0,1", **FAST)


def test_point_light_lights_a_bare_mesh_and_equals_the_cli(tmp_path):
    lamp = "point:0,0.3,0.3,0.02,0.02,0.02"  # in front of and above the bunny (about 0.15 m tall)
    image = metrolux.render(str(BUNNY), lights=[lamp], **FAST)
    assert float(image.mean()) > 0
    out = tmp_path / "cli.exr"
    run_cli("render", BUNNY, "-q", "-o", out, "--light", lamp, *cli_flags(FAST))
    assert np.array_equal(image, metrolux.read_image(out))


def test_malformed_point_light_names_the_option():
    with pytest.raises(ValueError, match="--light"):
        metrolux.render(str(BUNNY), lights=["point:0,1"], **FAST)
