#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine (packages), builds dtvr and runs the whole test
# suite with CTest. Used by the README's test command and by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash cmake/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
cd build
ctest --output-on-failure -j"$(nproc)"
