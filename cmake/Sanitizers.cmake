# The instrumentation of a DTVR_SANITIZE build (cmake/run_sanitized.sh, build-asan): every
# target this project compiles (the layers, dtvr, the tests, the MPI programs, bench) gets
# AddressSanitizer and UndefinedBehaviorSanitizer. Imported libraries (PoCL, Open MPI,
# OpenEXR...) stay uninstrumented: their known reports are suppressed by name in
# tests/sanitizers/ (docs/reliability.md, "Sanitizers"), never frames of ours.
# A UBSan report aborts (no recovery) so that a CTest entry fails on it instead of
# printing a line nobody reads; ASan aborts on its first report anyway.
if(DTVR_FUZZ)
  message(FATAL_ERROR "DTVR_SANITIZE and DTVR_FUZZ are separate builds (build-asan, build-fuzz)")
endif()
set(DTVR_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
add_compile_options(${DTVR_SANITIZE_FLAGS})
add_link_options(${DTVR_SANITIZE_FLAGS})
# Every executable defined after this keeps its shared libraries loaded to the end
# (tests/sanitizers/keep_loaded.cpp says why: leak stacks that name Open MPI's components).
add_library(dtvr_keep_loaded OBJECT ${CMAKE_CURRENT_LIST_DIR}/../tests/sanitizers/keep_loaded.cpp)
link_libraries(dtvr_keep_loaded)
