#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine (packages), builds dtvr and serves the embedded
# default scene (or the scene file given as the first argument) to a browser with
# `dtvr view`: open the URL it prints. Further arguments go to dtvr view
# (--port 0, --bind ADDR, --bricks X,Y,Z, ...). Ctrl-C ends it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash cmake/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target dtvr
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then
  scene="$1"
  shift
  exec ./build/dtvr view --scene "$scene" "$@"
fi
exec ./build/dtvr view "$@"
