# libFuzzer targets (DTVR_FUZZ=ON, cmake/Fuzzing.cmake): one executable a file. Each
# links the layers it parses with (dtvr_core, dtvr_io, built here with the sanitizers)
# and compiles the few sources it needs from the layers above, since linking those
# layers would pull in OpenCL and MPI (docs/reliability.md says how to run them).
find_package(Threads REQUIRED)

set(DTVR_FUZZ_WIRE_SOURCES ${CMAKE_SOURCE_DIR}/comm/wire_format.cpp
    ${CMAKE_SOURCE_DIR}/host/slicing/shadow_message.cpp ${CMAKE_SOURCE_DIR}/host/slicing/pass_results.cpp
    ${CMAKE_SOURCE_DIR}/host/slicing/slice_geometry.cpp)
file(GLOB DTVR_PAGE_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/view/page/*)
dtvr_embed_files(${CMAKE_CURRENT_BINARY_DIR}/embedded_page.cpp embedded_page_files host/view/page.h PageFile
                 ${DTVR_PAGE_FILES})
set(DTVR_FUZZ_VIEW_SOURCES ${CMAKE_SOURCE_DIR}/host/view/view_message.cpp ${CMAKE_SOURCE_DIR}/host/view/network_json.cpp)
set(DTVR_FUZZ_HTTP_SOURCES ${DTVR_FUZZ_VIEW_SOURCES} ${CMAKE_SOURCE_DIR}/host/view/http_routes.cpp
    ${CMAKE_SOURCE_DIR}/host/view/page.cpp
    ${CMAKE_SOURCE_DIR}/host/view/token.cpp ${CMAKE_SOURCE_DIR}/host/view/view_state.cpp
    ${CMAKE_SOURCE_DIR}/host/view/volume_cache.cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_page.cpp)

# Runs per CTest entry: enough to replay the seed corpus and explore around it, a few
# seconds to half a minute a target on one core under ASan (RUNS: fewer for a slow one).
# All six take about 35 s on 2 cores (docs/reliability.md).
set(DTVR_FUZZ_RUNS 100000 CACHE STRING "libFuzzer -runs for each fuzz target's CTest entry")

# GDCM's codecs leak on their own error paths (lsan_gdcm.supp says where); dtvr's code is
# not named there, so a leak of ours still fails.
set(DTVR_FUZZ_LSAN ${CMAKE_CURRENT_SOURCE_DIR}/lsan_gdcm.supp)

function(dtvr_fuzz_target NAME)
  cmake_parse_arguments(F "" "RUNS;MAX_LEN" "SOURCES;LINKS;ENV;SEEDS" ${ARGN})
  if(NOT F_RUNS)
    set(F_RUNS ${DTVR_FUZZ_RUNS})
  endif()
  if(NOT F_MAX_LEN)
    set(F_MAX_LEN 4096)
  endif()
  add_executable(${NAME} ${NAME}.cpp ${F_SOURCES})
  target_link_libraries(${NAME} PRIVATE dtvr_io ${F_LINKS})
  target_compile_options(${NAME} PRIVATE ${DTVR_WARNINGS})
  target_link_options(${NAME} PRIVATE -fsanitize=fuzzer)
  # The corpus is copied to the build folder: libFuzzer adds what it finds to its first
  # corpus folder, and the repository's seeds must stay as they are.
  set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${NAME} ${F_SEEDS})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${NAME})
  set(artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts)  # a crashing input, to replay
  add_test(NAME ${NAME}
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1
                   LSAN_OPTIONS=suppressions=${DTVR_FUZZ_LSAN} ${F_ENV}
                   $<TARGET_FILE:${NAME}> -runs=${F_RUNS} -seed=1 -max_len=${F_MAX_LEN} -rss_limit_mb=2048
                   -malloc_limit_mb=1024 -timeout=10 -print_final_stats=1 -artifact_prefix=${artifacts}/${NAME}-
                   ${work} ${seeds})
  set_tests_properties(${NAME} PROPERTIES LABELS fuzz TIMEOUT 300)
  add_test(NAME ${NAME}_corpus_folder COMMAND ${CMAKE_COMMAND} -E make_directory ${work} ${artifacts})
  set_tests_properties(${NAME}_corpus_folder PROPERTIES LABELS fuzz FIXTURES_SETUP ${NAME}_corpus)
  set_tests_properties(${NAME} PROPERTIES FIXTURES_REQUIRED ${NAME}_corpus)
endfunction()

dtvr_fuzz_target(fuzz_scene)
# A file written and read per input. The DICOM modes are mutated too, from their own seeds,
# since GDCM only reads what dtvr has checked (docs/reliability.md): 20000 runs took 66.8 s
# with them and 65.1 s without (load 8-11).
dtvr_fuzz_target(fuzz_volume RUNS 20000 SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_volume_dicom)
# The DICOM modes of fuzz_volume: their seeds, every input that failed, and the inputs that
# made GDCM abort (gdcm_aborts/, also replayed through dtvr by dicom_gdcm_aborts_replay),
# each run once under the sanitizers.
file(GLOB DTVR_FUZZ_DICOM_INPUTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_volume_dicom/*
     ${CMAKE_CURRENT_SOURCE_DIR}/gdcm_aborts/*)
add_test(NAME fuzz_volume_dicom
         COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1
                 LSAN_OPTIONS=suppressions=${DTVR_FUZZ_LSAN} $<TARGET_FILE:fuzz_volume> -malloc_limit_mb=1024 -rss_limit_mb=2048 -timeout=10 ${DTVR_FUZZ_DICOM_INPUTS})
set_tests_properties(fuzz_volume_dicom PROPERTIES LABELS fuzz TIMEOUT 120)
# libhdf5 parses each input, in a child process per open and per box (a fork each); a file
# written per input. hdf5_crashes/: the inputs on which libhdf5 crashed or misbehaved when
# it ran in this process (docs/reliability.md), replayed as seeds.
dtvr_fuzz_target(fuzz_hdf5 RUNS 250 MAX_LEN 8192 SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/hdf5_crashes)
dtvr_fuzz_target(fuzz_image RUNS 50000)  # three encoders per input
dtvr_fuzz_target(fuzz_wire SOURCES ${DTVR_FUZZ_WIRE_SOURCES})
dtvr_fuzz_target(fuzz_view_message SOURCES ${DTVR_FUZZ_VIEW_SOURCES})
dtvr_fuzz_target(fuzz_http SOURCES ${DTVR_FUZZ_HTTP_SOURCES} LINKS Boost::headers Threads::Threads)

# The tool that made corpus/fuzz_wire (real messages of every format): not a test.
add_executable(make_wire_seeds make_wire_seeds.cpp ${DTVR_FUZZ_WIRE_SOURCES})
target_link_libraries(make_wire_seeds PRIVATE dtvr_io)
# The tool that made corpus/fuzz_volume_dicom/dicom_* with GDCM's writer: not a test, and not
# built by CI (cmake --build build-fuzz --target make_dicom_seeds).
add_executable(make_dicom_seeds EXCLUDE_FROM_ALL make_dicom_seeds.cpp)
target_link_libraries(make_dicom_seeds PRIVATE dtvr_io)
# The tool that made corpus/fuzz_hdf5 with libhdf5's writer: not a test, and not built by CI
# (cmake --build build-fuzz --target make_hdf5_seeds).
add_executable(make_hdf5_seeds EXCLUDE_FROM_ALL make_hdf5_seeds.cpp)
target_link_libraries(make_hdf5_seeds PRIVATE dtvr_io)
