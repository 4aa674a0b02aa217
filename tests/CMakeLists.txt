# One Catch2 executable for unit and device tests; every TEST_CASE becomes a CTest test.
file(GLOB DTVR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(dtvr_tests test_main.cpp ${DTVR_TEST_SOURCES})
target_link_libraries(dtvr_tests PRIVATE dtvr_cli dtvr_micro Catch2::Catch2)
target_compile_definitions(dtvr_tests PRIVATE
  DTVR_BINARY="$<TARGET_FILE:dtvr>"
  DTVR_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  DTVR_MPIEXEC="${MPIEXEC_EXECUTABLE}")
# The real data sets beside the repository (README): a clean checkout, as CI has, lacks
# them, so the test that reads one exists only where they are (and fails if they go).
set(DTVR_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data")
if(EXISTS "${DTVR_SHARED_DATA}/headsq.nrrd")
  target_compile_definitions(dtvr_tests PRIVATE DTVR_SHARED_DATA_DIR="${DTVR_SHARED_DATA}")
else()
  message(STATUS "dtvr: ${DTVR_SHARED_DATA}/headsq.nrrd is absent; the shared-data test is not built")
endif()
add_dependencies(dtvr_tests dtvr)
include(Catch)
# --warn NoTests: an entry whose filter matches no test case fails instead of passing
# with "No tests ran" (a test name holding ';' is split by catch_discover_tests into two
# such entries; tests/check_test_names.py refuses those names outright).
catch_discover_tests(dtvr_tests EXTRA_ARGS --warn NoTests PROPERTIES ENVIRONMENT "POCL_MAX_PTHREAD_COUNT=2")

# Two OpenCL devices of different speeds in one process (PoCL's basic and pthread).
add_test(NAME two_devices_in_one_process COMMAND dtvr_tests "[.two-devices]")
set_tests_properties(two_devices_in_one_process PROPERTIES
  ENVIRONMENT "POCL_DEVICES=basic pthread;POCL_MAX_PTHREAD_COUNT=2" TIMEOUT 900 RUN_SERIAL TRUE)
# For the tests under mpiexec (tests/mpi, tests/view): root in containers, more ranks than
# cores, one PoCL thread a rank so 4 ranks do not fight over 2 cores.
set(DTVR_MPI_TEST_ENV OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    OMPI_MCA_rmaps_base_oversubscribe=1 POCL_MAX_PTHREAD_COUNT=1)
add_subdirectory(mpi)
add_subdirectory(view)

# Includes follow the layer arrows of the top-level CMakeLists.txt (and come from the
# repository root): a header that reaches up a layer fails here, not at some later link.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME test_names COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/tests/check_test_names.py ${CMAKE_SOURCE_DIR}/tests)
add_test(NAME include_layers COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/tests/check_layers.py ${CMAKE_SOURCE_DIR})

# cmake/fetch_data.sh against local file:// mirrors (docs/data.md).
add_test(NAME fetch_data COMMAND ${CMAKE_SOURCE_DIR}/tests/fetch_data_test.sh ${CMAKE_SOURCE_DIR}
         ${CMAKE_SOURCE_DIR}/../shared/data)

# The soak benchmark's short run (bench/soak_bench.py, docs/reliability.md#soak): orbits
# of 200 frames on 1 and 2 ranks and 500 requests against `dtvr view`; fails if a rank's
# resident memory grows steadily (the second half's slope over 2 KiB a frame or 1 KiB a
# request), ends 5 % off frame 50 (request 500), or a descriptor is left open.
find_program(DTVR_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME soak_short
         COMMAND ${DTVR_DEBIAN_PYTHON} -B ${CMAKE_SOURCE_DIR}/bench/soak_bench.py --check --retry-steps
                 --dtvr $<TARGET_FILE:dtvr> --mpiexec ${MPIEXEC_EXECUTABLE}
                 --frames 200 --ranks 1,2 --size 64 --requests 500
                 --out ${CMAKE_CURRENT_BINARY_DIR}/soak_short)
set_tests_properties(soak_short PROPERTIES ENVIRONMENT "${DTVR_MPI_TEST_ENV}" TIMEOUT 300 LABELS mpi)
# Both of PoCL's launch variants of the slice kernels compiled before the first frame
# ends (SliceKernels::warm_launch_variants): the cause of soak_short's one-off step.
add_test(NAME pocl_launch_variants
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/launch_variants.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:dtvr>)
set_tests_properties(pocl_launch_variants PROPERTIES ENVIRONMENT "${DTVR_MPI_TEST_ENV}" TIMEOUT 120 LABELS mpi
                     SKIP_RETURN_CODE 77)

# Every fuzz input that once made GDCM abort dtvr on its own assertions (docs/reliability.md),
# through `dtvr info`: each must end with exit status 1 and one `dtvr: error:` line, no
# signal. 5.6-14 s for the 98 inputs (one process each; load 5-11). Not in the sanitized
# stage (tests/sanitizers/skipped.txt): fuzz_volume_dicom runs them under ASan and UBSan.
add_test(NAME dicom_gdcm_aborts_replay
         COMMAND ${DTVR_DEBIAN_PYTHON} -B ${CMAKE_SOURCE_DIR}/tests/fuzz/replay_dicom.py $<TARGET_FILE:dtvr>
                 ${CMAKE_SOURCE_DIR}/tests/fuzz/gdcm_aborts)
set_tests_properties(dicom_gdcm_aborts_replay PROPERTIES TIMEOUT 120)
