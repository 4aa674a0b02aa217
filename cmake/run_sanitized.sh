#!/usr/bin/env bash
# The sanitizer stage of CI (docs/reliability.md, "Sanitizers"): builds dtvr, its Catch2
# suite and the MPI programs with AddressSanitizer and UndefinedBehaviorSanitizer (gcc,
# -DDTVR_SANITIZE=ON, build-asan) and runs the part of the CTest suite that fits the CI
# time. Any report fails its test: UBSan does not recover, ASan stops at its first error,
# LeakSanitizer runs at every exit. The reports of the uninstrumented libraries (PoCL and
# the LLVM it compiles kernels with, the ICD loader, Open MPI) are suppressed by name in
# tests/sanitizers/, each entry saying why it is not ours.
# Expects the packages of cmake/install_deps.sh. Usage: run_sanitized.sh [ctest args...]
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
# -O0 -g1: the compiler's optimiser is most of an instrumented build's time (gcc at -O1
# took 1.6 times the CPU of -O0 on the same sources), and the tests' time is mostly PoCL's
# kernels and the sanitizer runtime, which the level does not change (docs/reliability.md
# has the measurements); -g1 keeps the line tables the reports name. NDEBUG as in
# Release, so the code checked is the code shipped. No compiler cache: CI has none.
cmake -S . -B build-asan -DDTVR_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O0 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O0 -g1 -DNDEBUG" >/dev/null
# Only what the tests that run here need: no benchmarks but the composite bench its MPI
# test runs, no fuzzers (build-fuzz), no viewer browser test.
cmake --build build-asan -j"$(nproc)" --target dtvr dtvr_tests mpi_compositing mpi_render dtvr-composite-bench
echo "run_sanitized.sh: build done after ${SECONDS} s"

supp=$root/tests/sanitizers
asan="suppressions=$supp/asan.supp:halt_on_error=1:detect_leaks=1:check_initialization_order=1:strict_init_order=1"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="suppressions=$supp/ubsan.supp:print_stacktrace=1:halt_on_error=1"
# The tests left out: ctest -E takes one regular expression (skipped.txt says why).
# slow.txt lists, by exact name, the tests that take over 10 s each under ASan: left out
# of CI's stage for time, run with DTVR_SANITIZE_ALL=1 (docs/reliability.md).
skip=$(grep -v '^#' "$supp/skipped.txt" | grep -v '^$' | paste -sd'|')
if [ "${DTVR_SANITIZE_ALL:-0}" != 1 ]; then
  slow=$(grep -v '^#' "$supp/slow.txt" | grep -v '^$' | sed 's/[][\\.*^$()+?{}|]/\\&/g; s/.*/^&$/' | paste -sd'|')
  skip=$skip${slow:+|$slow}
fi
: "${skip:=^$}"  # none: a pattern no test name matches
cd build-asan
# One ctest run for the tests with and without MPI, so that the two cores stay busy to the
# end. ASan's fast (frame-pointer) unwinder is enough for every stack: the programs of
# this build keep the libraries they load mapped (tests/sanitizers/keep_loaded.cpp), so
# the leaks of Open MPI's components name them (lsan.supp).
ASAN_OPTIONS=$asan ctest --output-on-failure -j"$(nproc)" -E "$skip" "$@"
echo "run_sanitized.sh: tests done after ${SECONDS} s"
