#!/usr/bin/env bash
# Installs every Debian 12 package dtvr needs to build, test and benchmark.
# Used by the README's two commands and by .ci/run, so all three agree.
set -euo pipefail
PKGS=(
  build-essential cmake pkg-config
  ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers pocl-opencl-icd clinfo
  libopenmpi-dev openmpi-bin
  libglm-dev libopenexr-dev catch2 nlohmann-json3-dev libcli11-dev zlib1g-dev libpng-dev
  libjpeg62-turbo-dev libboost-dev  # Boost.Beast and Asio (header-only) for dtvr view
  libnifti2-dev libgdcm-dev  # NIfTI and DICOM readers (host/io)
  libhdf5-dev  # HDF5 reader (host/io/hdf5_reader.h): serial; each rank reads its own hyperslabs
  mricron-data  # tests/nifti_test.cpp: the Colin27 MRI, a real NIfTI file
  python3-pydicom  # tests/dicom_test.cpp: its test files, real DICOM slices in every transfer syntax
  curl  # cmake/fetch_data.sh and its test
  libbenchmark-dev python3 python3-matplotlib python3-numpy
  chromium chromium-driver python3-selenium python3-pil  # tests/view: the page in a browser
  clang libclang-rt-14-dev  # tests/fuzz: libFuzzer, ASan and UBSan (cmake/run_fuzz.sh)
  libsimgrid-dev  # SimGrid 3.32 SMPI: dtvr-sim and its sim_ranks_* tests (docs/simulation.md; ~1 min of CI)
)
# --peer: ParaView 5.11 and an X server for bench/peer_bench.py (about 400 MB; not in CI).
if [ "${1:-}" = "--peer" ]; then
  PKGS+=(paraview python3-paraview xvfb x11-utils)
fi
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
