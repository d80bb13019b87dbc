"""Builds the metrolux Python package for `pip install .` (see pyproject.toml): the CMake release
preset's metrolux_python target, then the package folder it makes (build/release/python/metrolux:
__init__.py and the compiled _metrolux module) copied into the wheel. Nothing is compiled twice:
the module is the one `cmake --build --preset release` builds."""
import pathlib
import subprocess

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

ROOT = pathlib.Path(__file__).resolve().parent
PACKAGE = ROOT / "build" / "release" / "python" / "metrolux"


class CMakeBuildPy(build_py):
    def run(self):
        if not (ROOT / "build" / "release" / "build.ninja").exists():
            subprocess.check_call(["cmake", "--preset", "release"], cwd=ROOT)
        subprocess.check_call(["cmake", "--build", "--preset", "release", "--target", "metrolux_python"], cwd=ROOT)
        super().run()


class BinaryDistribution(Distribution):
    def has_ext_modules(self):  # a platform wheel: the package holds a compiled module
        return True


setup(packages=["metrolux"], package_dir={"": "build/release/python"}, package_data={"metrolux": ["*.so"]},
      cmdclass={"build_py": CMakeBuildPy}, distclass=BinaryDistribution)
