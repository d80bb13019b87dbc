"""Metrolux from Python: scenes, settings, solve, render and bake, with NumPy arrays in and out.

    import metrolux
    image = metrolux.render("cornell", width=64, height=48, spp=4)   # float32 (48, 64, 3)
    sol = metrolux.solve("room", rays=2_000_000)
    sol.patch_radiance()["radiance"]                                 # (patches, 2 sides, RGB)
    sol.bake("room.glb")

Every call runs the library itself (the compiled module `metrolux._metrolux`): `render` is
`metrolux render` phase for phase, so the same settings and seed give the same image bit for bit.
Keyword settings are the keys of the settings table (`settings_table()`, the JSON scene's "render"
block, the README's "Options"), checked the same way: a bad value raises ValueError naming the key
and its range; a bad file raises metrolux.Error naming the file. Library warnings arrive as
metrolux.Warning; nothing is printed unless verbose=True. Long calls release the GIL, report
progress to progress(fraction, rays_per_second, noise, phase) and stop on Ctrl-C with
KeyboardInterrupt, returning nothing partial.
"""
import sys as _sys

try:
    import numpy as _numpy  # noqa: F401
except ImportError:
    # Built for another interpreter of the same Python version whose NumPy this one lacks (a
    # pyenv `python3` beside Debian's /usr/bin/python3 with python3-numpy): use that NumPy.
    from . import _build

    if "%d.%d" % _sys.version_info[:2] != _build.PYTHON_VERSION or not _build.NUMPY_SITE:
        raise ImportError(
            "metrolux needs NumPy; it was built for %s (Python %s)" % (_build.PYTHON, _build.PYTHON_VERSION)
        ) from None
    _sys.path.append(_build.NUMPY_SITE)
    import numpy as _numpy  # noqa: F401

from ._metrolux import (  # noqa: F401,E402
    Error,
    Scene,
    Solution,
    Warning,
    __version__,
    compare,
    error_image,
    load,
    read_image,
    render,
    settings_table,
    solve,
    write_image,
)

__all__ = [
    "Error",
    "Scene",
    "Solution",
    "Warning",
    "compare",
    "error_image",
    "load",
    "read_image",
    "render",
    "settings_table",
    "solve",
    "write_image",
]
