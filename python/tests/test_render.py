"""metrolux.render: the Done-when one-liner, bit-identity with the CLI, AOVs, stats, progress."""
import subprocess
import sys

import numpy as np
import pytest

import metrolux
from conftest import FAST, REPO, cli_binary, cli_flags, run_cli


def test_one_liner_shape_in_a_fresh_interpreter():
    # The README's one-liner, in its own interpreter (PYTHONPATH as CTest sets it).
    out = subprocess.run(
        [sys.executable, "-c",
         "import metrolux; print(metrolux.render('cornell', width=64, height=48, spp=4).shape)"],
        check=True, capture_output=True, text=True, cwd=REPO)
    assert out.stdout.strip() == "(48, 64, 3)"
    assert out.stderr == ""  # nothing printed unless verbose=True


@pytest.mark.parametrize("settings", [
    dict(spp=4),  # the one-liner's settings, default rays and patches
    dict(FAST, gather=2, seed=7),
    dict(width=64, height=48, method="path", spp=2),
    dict(FAST, method="shooting", patches=500),
])
def test_image_equals_the_cli_bit_for_bit(tmp_path, settings):
    settings = dict(dict(width=64, height=48), **settings)
    out = tmp_path / "cli.exr"
    run_cli("render", "cornell", "-q", "-o", out, *cli_flags(settings))
    cli = metrolux.read_image(out)
    image = metrolux.render("cornell", **settings)
    assert image.dtype == np.float32 and image.shape == (48, 64, 3)
    assert np.array_equal(image, cli), metrolux.compare(image, cli)
    assert metrolux.compare(image, cli)["rmse"] == 0


def test_no_gather_and_aovs_equal_the_cli(tmp_path):
    out = tmp_path / "cli.exr"
    run_cli("render", "cornell", "-q", "-o", out, "--aov", "albedo,direct", *cli_flags(dict(FAST, final_gather=False)))
    result = metrolux.render("cornell", final_gather=False, aovs=["albedo", "direct"], **FAST)
    assert set(result) == {"image", "albedo", "direct"}
    assert np.array_equal(result["image"], metrolux.read_image(out))
    # The EXR's layers, read back through the CLI's own compare of a PFM sidecar render.
    pfm = tmp_path / "cli.pfm"
    run_cli("render", "cornell", "-q", "-o", pfm, "--aov", "albedo,direct", *cli_flags(dict(FAST, final_gather=False)))
    assert np.array_equal(result["albedo"], metrolux.read_image(tmp_path / "cli.albedo.pfm"))
    assert np.array_equal(result["direct"], metrolux.read_image(tmp_path / "cli.direct.pfm"))


@pytest.mark.parametrize("settings", [dict(FAST, seed=3), dict(width=64, height=48, method="path", spp=4)])
def test_denoised_render_and_its_aovs_equal_the_cli(tmp_path, settings):
    # denoise= is the settings table's --denoise; the guides, the filter and the layers are the CLI's.
    settings = dict(settings, denoise=True)
    aovs = ["depth", "noisy", "variance"]
    pfm = tmp_path / "cli.pfm"
    run_cli("render", "cornell", "-q", "-o", pfm, "--aov", ",".join(aovs), *cli_flags(settings))
    result = metrolux.render("cornell", aovs=aovs, stats=True, **settings)
    assert np.array_equal(result["image"], metrolux.read_image(pfm))
    for name in aovs:
        assert np.array_equal(result[name], metrolux.read_image(tmp_path / f"cli.{name}.pfm")), name
    assert not np.array_equal(result["image"], result["noisy"])  # the filter did something
    assert result["stats"]["denoise"]["method"] == "atrous"
    with pytest.raises(ValueError, match="noisy"):
        metrolux.render("cornell", aovs=["noisy"], **FAST)  # only with denoise=True


def test_stats_record_has_the_cli_keys(tmp_path):
    stats_file = tmp_path / "stats.json"
    run_cli("render", "cornell", "-q", "-o", tmp_path / "x.exr", "--stats", stats_file, *cli_flags(FAST))
    import json

    cli = json.loads(stats_file.read_text())
    result = metrolux.render("cornell", stats=True, **FAST)
    stats = result["stats"]
    assert set(stats) == set(cli)
    assert stats["options"]["spp"] == 4 and stats["options"]["rays"] == 100_000
    assert stats["rays"] == cli["rays"] and stats["b"] == cli["b"]
    assert stats["scene_info"] == cli["scene_info"]


def test_progress_callback_runs_on_the_calling_thread():
    import threading

    calls = []
    main = threading.get_ident()

    def progress(fraction, rays_per_second, noise, phase):
        assert threading.get_ident() == main
        calls.append((fraction, rays_per_second, noise, phase))

    metrolux.render("cornell", progress=progress, **dict(FAST, rays=300_000))
    assert calls, "no progress reported"
    assert all(0 <= f <= 1 for f, _, _, _ in calls)
    assert {p for _, _, _, p in calls} <= {"pilot", "solve", "image", "path"}
    assert "solve" in {p for _, _, _, p in calls}


def test_settings_given_to_load_apply_below_the_calls():
    scene = metrolux.load("cornell", spp=2, width=32, height=24)
    assert scene.settings == {"spp": 2, "width": 32, "height": 24}
    assert metrolux.render(scene, rays=50_000).shape == (24, 32, 3)
    assert metrolux.render(scene, rays=50_000, width=16).shape == (24, 16, 3)


def test_verbose_prints_the_log(capfd):
    metrolux.render("cornell", verbose=True, **FAST)
    err = capfd.readouterr().err
    assert "solver:" in err and "image pass" in err
    metrolux.render("cornell", **FAST)
    assert capfd.readouterr().err == ""


def test_cli_binary_is_the_one_tested():
    assert cli_binary()
