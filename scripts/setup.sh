#!/usr/bin/env bash
# Installs the Debian packages Metrolux builds with (only the missing ones), then configures and
# builds the release preset. METROLUX_SETUP_FUZZ=1 also installs clang and libclang-rt-14-dev
# for the optional `fuzz` preset (scripts/fuzz.sh); the normal build stays g++. Idempotent: a
# second run only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(g++ cmake ninja-build pkg-config
  libembree-dev libtbb-dev libtinyobjloader-dev libtinygltf-dev libassimp-dev
  libopenexr-dev libpng-dev libstb-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module (python/) and its tests
  libopenmpi-dev openmpi-bin  # optional MPI: the same metrolux under mpirun (README "Running on a cluster")
  clang-format-14  # the format check (scripts/check_format.sh, a ctest)
  jq gnuplot-nox)  # the error-vs-time plot (scripts/plot_error_time.sh)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Optional: the fuzz preset (scripts/fuzz.sh) needs clang and its sanitizer/libFuzzer runtime.
if [[ ${METROLUX_SETUP_FUZZ:-0} == 1 ]]; then
  for p in clang libclang-rt-14-dev; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
fi
# Node.js and npm for the Khronos glTF Validator that the bake tests run (any npm will do).
command -v npm >/dev/null 2>&1 || missing+=(nodejs npm)
if ((${#missing[@]})); then
  echo "metrolux setup: installing ${missing[*]}"
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The Khronos glTF Validator (npm package gltf-validator, pinned in tools/package.json) into
# tools/node_modules; tools/validate_gltf.js runs it. The bake tests need it.
if [[ ! -d tools/node_modules/gltf-validator ]]; then
  if command -v npm >/dev/null 2>&1; then
    echo "metrolux setup: installing the glTF validator into tools/ (npm)"
    npm install --prefix tools --no-audit --no-fund --loglevel=error ||
      echo "metrolux setup: warning: npm could not install gltf-validator; the bake validation tests will fail" >&2
  else
    echo "metrolux setup: warning: npm not found; the bake validation tests will fail" >&2
  fi
fi

cmake --preset release >/dev/null
cmake --build --preset release
