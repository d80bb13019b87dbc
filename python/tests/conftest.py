"""Shared pieces of the metrolux pytest suite (run by CTest: python/CMakeLists.txt sets
PYTHONPATH to the build's package and METROLUX_BINARY to the CLI)."""
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENES = REPO / "data" / "scenes"

# Small, fast settings shared by the tests (a few seconds each on 2 loaded cores).
FAST = dict(width=64, height=48, spp=4, rays=100_000)


def cli_binary():
    path = os.environ.get("METROLUX_BINARY") or str(REPO / "build" / "release" / "metrolux")
    if not os.path.exists(path):
        pytest.skip(f"the metrolux CLI binary is not at {path} (set METROLUX_BINARY)")
    return path


def run_cli(*args):
    """Runs the CLI quietly; returns the CompletedProcess (check=True)."""
    return subprocess.run([cli_binary(), *map(str, args)], check=True, capture_output=True, text=True)


def cli_flags(settings):
    """The CLI flags of keyword settings, through the settings table's flag column."""
    import metrolux

    rows = {row["key"]: row for row in metrolux.settings_table()}
    out = []
    for key, value in settings.items():
        row = rows[key]
        if isinstance(value, bool):
            # the table's bool rows are flags (--no-gather, ...) that set the opposite of the default
            if value != row["default"]:
                out.append(row["flag"])
            continue
        out += [row["flag"], str(value)]
    return out
