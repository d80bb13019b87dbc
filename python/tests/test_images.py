"""read_image / write_image / compare / error_image on arrays."""
import numpy as np
import pytest

import metrolux
from conftest import run_cli


def gradient(h=12, w=20):
    y, x = np.mgrid[0:h, 0:w]
    return np.stack([x / w, y / h, np.full_like(x, 0.25, dtype=float)], axis=-1).astype(np.float32)


@pytest.mark.parametrize("ext", ["exr", "pfm"])
def test_linear_formats_round_trip_exactly(tmp_path, ext):
    a = gradient() * 3
    metrolux.write_image(tmp_path / f"a.{ext}", a)
    b = metrolux.read_image(tmp_path / f"a.{ext}")
    assert b.dtype == np.float32 and np.array_equal(a, b)


def test_png_round_trips_within_8_bits(tmp_path):
    a = gradient()
    metrolux.write_image(tmp_path / "a.png", a)
    b = metrolux.read_image(tmp_path / "a.png")
    assert b.shape == a.shape and np.abs(a - b).max() < 0.02


def test_layers_and_compare_match_the_cli(tmp_path):
    a, b = gradient(), gradient()[::-1].copy()
    metrolux.write_image(tmp_path / "a.exr", a, layers={"albedo": b})
    metrolux.write_image(tmp_path / "b.exr", b)
    import json

    cli = json.loads(run_cli("compare", tmp_path / "a.exr", tmp_path / "b.exr", "--json").stdout)
    d = metrolux.compare(a, b)
    for key in ("rmse", "rel_mse", "mae", "pixels", "nonfinite", "width", "height"):
        assert d[key] == cli[key], key
    assert list(d["mean_test"]) == cli["mean_test"]
    assert metrolux.compare(tmp_path / "a.exr", b)["rmse"] == d["rmse"]  # paths work too
    assert metrolux.compare(a, a)["rmse"] == 0
    part = metrolux.compare(a, b, rect=(0, 0, 4, 4))
    assert part["pixels"] == 16
    err = metrolux.error_image(a, b)
    assert err.shape == a.shape


def test_image_errors(tmp_path):
    with pytest.raises(ValueError, match="shape"):
        metrolux.write_image(tmp_path / "x.exr", np.zeros((4, 4)))
    with pytest.raises(ValueError, match="extension"):
        metrolux.write_image(tmp_path / "x.jpg", gradient())
    with pytest.raises(metrolux.Error, match="missing.exr"):
        metrolux.read_image(tmp_path / "missing.exr")
    with pytest.raises(ValueError, match="size|differ"):
        metrolux.compare(gradient(), gradient(6, 6))
    # a failed write leaves nothing behind
    with pytest.raises(metrolux.Error):
        metrolux.write_image(tmp_path / "no" / "such" / "dir.exr", gradient())
    assert not (tmp_path / "no").exists()
