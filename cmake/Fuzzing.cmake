# The instrumentation of a DTVR_FUZZ build (tests/fuzz): every object of the build is
# compiled with AddressSanitizer, UndefinedBehaviorSanitizer and libFuzzer's coverage
# hooks (fuzzer-no-link), and the fuzz targets link libFuzzer's main. Debian's clang has
# libFuzzer in libclang-rt-14-dev; GCC has none, hence the check.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DTVR_FUZZ needs clang (libFuzzer): configure with CXX=clang++ CC=clang, "
                      "in a build folder of its own")
endif()
# A report aborts the run (no recovery), so libFuzzer keeps the input as a crash.
set(DTVR_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_compile_options(${DTVR_SANITIZERS} -fsanitize=fuzzer-no-link)
add_link_options(${DTVR_SANITIZERS})
