#!/usr/bin/env bash
# Packs what bench/gpu/check.sh runs on a GPU machine where nothing can be installed
# (the `device` tool's machines): dtvr's programs from a build made here and every
# shared library they load that is not glibc's, into one folder that the run carries.
# The OpenCL ICD loader (ocl-icd's libOpenCL.so.1) travels too; NVIDIA's ICD, which it
# loads, is the machine's own. Packed as one xz tarball (56 MB of files are 14 MB
# packed: the tool carries at most 64 MiB with the working tree); check.sh unpacks it.
#
# Usage (from the repository root): bash bench/gpu/bundle.sh [BUILD=build] [DEST=.gpu]
# DEST must be ignored by git (.git/info/exclude) and named in the run's `carry`.
set -euo pipefail
build=${1:-build}
dest=${2:-.gpu}
programs=("$build/dtvr" "$build/tests/dtvr_tests" "$build/bench/dtvr-micro" "$build/bench/dtvr-bench")
for p in "${programs[@]}"; do
  [ -x "$p" ] || { echo "gpu bundle: $p is missing: build first (cmake --build $build)" >&2; exit 1; }
done
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage/lib"
cp "${programs[@]}" "$stage/"
# glibc and the dynamic loader stay the machine's: a second copy of them cannot be mixed
# with the machine's own in one process.
glibc='^(linux-vdso|ld-linux|libc\.so|libm\.so|libpthread|libdl\.so|librt\.so)'
for p in "${programs[@]}"; do ldd "$p"; done | awk '$3 ~ /^\// {print $1, $3}' | sort -u |
  while read -r name path; do
    [[ $name =~ $glibc ]] || cp -L "$path" "$stage/lib/$name"
  done
rm -rf "$dest"
mkdir -p "$dest"
tar -C "$stage" -cJf "$dest/dtvr-gpu.tar.xz" .
echo "gpu bundle: ${#programs[@]} programs and $(ls "$stage/lib" | wc -l) libraries ($(du -sh "$stage" | cut -f1))," \
  "$(du -h "$dest/dtvr-gpu.tar.xz" | cut -f1) packed in $dest/dtvr-gpu.tar.xz"
