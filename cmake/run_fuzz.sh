#!/usr/bin/env bash
# The fuzz stage of CI (docs/reliability.md): builds the libFuzzer targets of tests/fuzz
# with clang, ASan and UBSan in build-fuzz (only the layers they need, no OpenCL or MPI)
# and runs each for a fixed number of runs from its seed corpus (ctest -L fuzz).
# Expects the packages of cmake/install_deps.sh (clang, libclang-rt-14-dev).
set -euo pipefail
cd "$(dirname "$0")/.."
CXX=clang++ CC=clang cmake -S . -B build-fuzz -DDTVR_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build-fuzz -j"$(nproc)"
cd build-fuzz
ctest --output-on-failure -L fuzz -j"$(nproc)"
