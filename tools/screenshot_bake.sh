#!/usr/bin/env bash
# Screenshot of a baked .glb as three.js shows it (GLTFLoader, no lights), in headless Chromium:
#   tools/screenshot_bake.sh BAKE.glb OUT.png EYE TARGET [FOV] [BACKGROUND] [WIDTH] [HEIGHT]
#   e.g. tools/screenshot_bake.sh tiny.glb tiny.png 278,273,-800 278,273,0 40 '#000000'
#   (FOV is three.js's vertical field of view in degrees; the window is WIDTH x HEIGHT, 480 x 400)
# Needs `apt-get install chromium` and `npm install --prefix tools three` (neither is needed by
# the build or the tests, so scripts/setup.sh does not install them).
set -euo pipefail
[[ $# -ge 4 ]] || { sed -n 2,6p "$0"; exit 2; }
tools=$(cd "$(dirname "$0")" && pwd)
[[ -d "$tools/node_modules/three" ]] || { echo "missing three.js: npm install --prefix tools three" >&2; exit 1; }
command -v chromium >/dev/null || { echo "missing chromium: apt-get install chromium" >&2; exit 1; }
bake=$(realpath "$1") out=$(realpath -m "$2") eye=$3 target=$4 fov=${5:-40} bg=${6:-#000000} w=${7:-480} h=${8:-400}
serve=$(mktemp -d)
trap 'kill "$server" 2>/dev/null || true; rm -rf "$serve"' EXIT
ln -s "$tools/node_modules" "$serve/node_modules"
cp "$tools/bake_viewer.html" "$serve/view.html"
cp "$bake" "$serve/bake.glb"
port=$((20000 + RANDOM % 20000))
(cd "$serve" && exec python3 -m http.server "$port" >/dev/null 2>&1) &
server=$!
sleep 1
chromium --headless=new --no-sandbox --hide-scrollbars --use-gl=angle --use-angle=swiftshader \
  --enable-unsafe-swiftshader --window-size=$w,$h --virtual-time-budget=15000 --screenshot="$out" \
  "http://localhost:$port/view.html?file=bake.glb&eye=$eye&target=$target&fov=$fov&bg=${bg//#/%23}&w=$w&h=$h" \
  2>/dev/null
