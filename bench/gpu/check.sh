#!/usr/bin/env bash
# The GPU check of issue #15 item 6, for a machine with an NVIDIA GPU where nothing can
# be installed: finds the OpenCL ICD, lists the devices, runs the device tests,
# dtvr-micro and its tuning, and the render and orbit benchmarks on the GPU, and writes
# JSON and one log under OUT, each step under its own time limit so that the whole run
# ends within about 5 minutes.
#
# Usage (from the repository root, after bench/gpu/bundle.sh here):
#   bash bench/gpu/check.sh [BUNDLE=.gpu] [OUT=$OUT] [DEVICE=GPU]
# DEVICE is a device type or name substring (`dtvr devices`); DEVICE=pthread runs the same
# steps on PoCL, which is how the script is tested on machines without a GPU.
set -uo pipefail
packed="${1:-.gpu}/dtvr-gpu.tar.xz"
out=${2:-${OUT:-gpu_out}}
device=${3:-GPU}
mkdir -p "$out"
log="$out/check.log"
: >"$log"
[ -f "$packed" ] || { echo "gpu check: $packed is missing: run bench/gpu/bundle.sh first" | tee -a "$log"; exit 1; }
bundle=$(mktemp -d /tmp/dtvr-gpu.XXXXXX)
tar -C "$bundle" -xJf "$packed"
export LD_LIBRARY_PATH="$bundle/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export DTVR_KERNEL_DIR="$PWD/kernels" DTVR_TUNING_FILE="$out/tuning.json"

note() { echo "$*" | tee -a "$log"; }

# ocl-icd reads /etc/OpenCL/vendors; where the machine has no such file for NVIDIA,
# point it at the driver's library wherever the driver installed it.
find_nvidia_icd() {
  if grep -qs nvidia /etc/OpenCL/vendors/*.icd; then
    note "icd: $(grep -ls nvidia /etc/OpenCL/vendors/*.icd | tr '\n' ' ')"
    return
  fi
  local lib
  lib=$(ldconfig -p 2>/dev/null | awk '/libnvidia-opencl\.so\.1/ {print $NF; exit}')
  [ -n "$lib" ] || lib=$(find / -xdev -name 'libnvidia-opencl.so.1*' 2>/dev/null | head -1)
  if [ -z "$lib" ]; then
    note "icd: no libnvidia-opencl.so.1 on this machine"
    return
  fi
  mkdir -p "$out/icd"
  echo "$lib" >"$out/icd/nvidia.icd"
  export OCL_ICD_VENDORS="$out/icd"
  note "icd: $lib (no /etc/OpenCL/vendors entry; OCL_ICD_VENDORS=$OCL_ICD_VENDORS)"
}

# step NAME SECONDS COMMAND...: runs it under the limit, its output into the log.
step() {
  local name=$1 limit=$2 start rc
  shift 2
  start=$(date +%s%N)
  echo "=== $name: $*" >>"$log"
  timeout "$limit" "$@" >>"$log" 2>&1
  rc=$?
  note "$name: rc $rc, $(( ($(date +%s%N) - start) / 1000000 )) ms"
}

# A 256^3 volume (the issue's target: 100 frames/s at 512^2 with shadows) of blobs.
scene_256() {
  cat <<'JSON'
{"volume": {"procedural": "blobs", "dims": [256, 256, 256]},
 "transfer_function": {"points": [[0, 0, 0, 0, 0], [0.3, 0.9, 0.5, 0.3, 0], [0.6, 1, 0.9, 0.7, 0.4], [1, 1, 1, 1, 0.8]]},
 "camera": {"projection": "perspective", "eye": [0, -600, 150], "target": [0, 0, 0], "up": [0, 0, 1], "fov_y_deg": 30},
 "light": {"direction": [0.5, -0.6, 0.6], "ambient": 0.2},
 "image": {"width": 512, "height": 512}}
JSON
}

nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader >>"$log" 2>&1
[ "$device" = GPU ] && find_nvidia_icd
step devices 30 "$bundle/dtvr" devices
scene_256 >"$bundle/scene_256.json"
# The device tests take the first OpenCL device: on the GPU machine, the only one.
step tests 120 "$bundle/dtvr_tests" "[device]" --reporter compact
step micro 60 "$bundle/dtvr-micro" run --device "$device" --json "$out/micro.json"
step tune 45 "$bundle/dtvr-micro" tune --device "$device" --json "$out/tune.json"
step render 45 "$bundle/dtvr-bench" render --device "$device" --frames 10 --json "$out/render.json"
step orbit 45 "$bundle/dtvr" orbit --scene "$bundle/scene_256.json" --device "$device" --frames 100 --json "$out/orbit.json"
note "done"
