#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine (packages), builds dtvr and renders the embedded
# default scene to dtvr.png (and its float image dtvr.exr) in the repository root.
set -euo pipefail
cd "$(dirname "$0")/.."
bash cmake/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target dtvr
./build/dtvr render --out dtvr.png --stats dtvr_stats.json
./build/dtvr render --out dtvr.exr
echo "wrote dtvr.png, dtvr.exr and dtvr_stats.json"
