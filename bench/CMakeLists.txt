# Benchmarks: see bench/README.md.
# dtvr-bench times whole frames of the slicer on the embedded default scene and on the
# scenes under scenes/; DTVR_SOURCE_DIR lets it find those without a --scene argument.
add_executable(dtvr-bench render_bench.cpp accuracy_bench.cpp stability_bench.cpp error_target_bench.cpp
               compare_images.cpp timed_render.cpp)
target_link_libraries(dtvr-bench PRIVATE dtvr_cli)
target_compile_definitions(dtvr-bench PRIVATE DTVR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(dtvr-bench PRIVATE -Wall -Wextra -Wno-ignored-attributes)

# dtvr-micro: microbenchmarks of every kernel against the device's measured peak and a
# native C++ baseline, and the slice kernels' tuning sweep (see bench/README.md). The
# cases live in a library so that tests/tuning_test.cpp checks what they compute.
find_package(benchmark REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# The native baseline's own flags: -fno-trapping-math is what lets GCC vectorize the
# per-sample loop (../shared/POCL.md), 512-bit vectors as PoCL's 16 lanes use.
add_library(dtvr_native_baseline STATIC native_baseline.cpp)
target_link_libraries(dtvr_native_baseline PUBLIC dtvr_cli PRIVATE OpenMP::OpenMP_CXX)
target_compile_options(dtvr_native_baseline PRIVATE -O3 -march=native -mprefer-vector-width=512
                       -fno-trapping-math -fno-math-errno -Wall -Wextra -Wno-ignored-attributes)
# The benchmarks' own kernels (bench/kernels) are a second embedded table (bench_kernels.h).
file(GLOB DTVR_BENCH_KERNEL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cl)
dtvr_embed_kernels(${CMAKE_CURRENT_BINARY_DIR}/bench_kernels_table.cpp bench_kernel_files ${DTVR_BENCH_KERNEL_FILES})
add_library(dtvr_micro STATIC micro_slice.cpp micro_slice_run.cpp micro_buffer_cases.cpp micro_slice_cases.cpp
            micro_overhead.cpp micro_tune.cpp bench_kernels.cpp ${CMAKE_CURRENT_BINARY_DIR}/bench_kernels_table.cpp)
target_link_libraries(dtvr_micro PUBLIC dtvr_cli dtvr_native_baseline)
target_compile_options(dtvr_micro PRIVATE -Wall -Wextra -Wno-ignored-attributes)
add_executable(dtvr-micro micro_bench.cpp)
target_link_libraries(dtvr-micro PRIVATE dtvr_micro benchmark::benchmark)
target_compile_options(dtvr-micro PRIVATE -Wall -Wextra -Wno-ignored-attributes)
# dtvr-slice-threads: the launch times of one-slice launches and of slice runs, for
# bench/slice_threads.py, which lines them up with the scheduler's trace (why one launch
# does not scale with PoCL's threads; docs/performance.md).
add_executable(dtvr-slice-threads slice_threads.cpp)
target_link_libraries(dtvr-slice-threads PRIVATE dtvr_micro)
target_compile_options(dtvr-slice-threads PRIVATE -Wall -Wextra -Wno-ignored-attributes)

# dtvr-make-volume: large generated volumes for the data-at-scale benchmark
# (bench/scale_bench.py) and the MPI tests that read a file brick by brick.
add_executable(dtvr-make-volume make_volume.cpp)
target_compile_options(dtvr-make-volume PRIVATE -O2 -Wall -Wextra)

# dtvr-composite-bench: pass 3 alone on MPI ranks, every strategy, backend and wire format
# (bench/composite_bench.cpp), with IceT's ordered strategies beside them where IceT is
# installed (Debian's paraview-dev ships it as vtkIceTCore / vtkIceTMPI; not required).
add_library(dtvr_composite_layers STATIC composite_layers.cpp)
target_link_libraries(dtvr_composite_layers PUBLIC dtvr_comm)
target_compile_options(dtvr_composite_layers PRIVATE -Wall -Wextra -Wno-ignored-attributes)
add_executable(dtvr-composite-bench composite_bench.cpp)
target_link_libraries(dtvr-composite-bench PRIVATE dtvr_composite_layers dtvr_comm)
target_compile_options(dtvr-composite-bench PRIVATE -Wall -Wextra -Wno-ignored-attributes)
find_path(DTVR_ICET_INCLUDE_DIR IceT.h PATHS /usr/include/paraview-5.11/vtkicet/src/include
          PATH_SUFFIXES paraview-5.11/vtkicet/src/include)
find_library(DTVR_ICET_CORE NAMES vtkIceTCore-pv5.11 vtkIceTCore IceTCore)
find_library(DTVR_ICET_MPI NAMES vtkIceTMPI-pv5.11 vtkIceTMPI IceTMPI)
if(DTVR_ICET_INCLUDE_DIR AND DTVR_ICET_CORE AND DTVR_ICET_MPI)
  message(STATUS "dtvr-composite-bench: IceT found (${DTVR_ICET_CORE})")
  target_sources(dtvr-composite-bench PRIVATE composite_icet.cpp)
  target_include_directories(dtvr-composite-bench SYSTEM PRIVATE ${DTVR_ICET_INCLUDE_DIR})
  target_link_libraries(dtvr-composite-bench PRIVATE ${DTVR_ICET_MPI} ${DTVR_ICET_CORE})
  target_compile_definitions(dtvr-composite-bench PRIVATE DTVR_HAVE_ICET)
else()
  message(STATUS "dtvr-composite-bench: IceT not found, dtvr's strategies only")
endif()

# dtvr-pingpong: one-way times of dtvr's MPI communicator, which calibrate the loopback of
# bench/platforms/this_machine.xml (docs/simulation.md).
add_executable(dtvr-pingpong sim/pingpong.cpp)
target_link_libraries(dtvr-pingpong PRIVATE dtvr_comm)
target_compile_options(dtvr-pingpong PRIVATE -Wall -Wextra -Wno-ignored-attributes)

# dtvr-sim: the frame's communication on simulated clusters (SimGrid SMPI), when found.
add_subdirectory(sim)

# dtvr-mpiio-bench: each rank's brick boxes read by pread against MPI-IO subarray views,
# independent and collective (bench/mpiio_bench.py, docs/data.md).
add_executable(dtvr-mpiio-bench mpiio_bench.cpp)
target_link_libraries(dtvr-mpiio-bench PRIVATE dtvr_cli MPI::MPI_CXX)
target_compile_options(dtvr-mpiio-bench PRIVATE -Wall -Wextra)

# dtvr-hdf5-isolation-bench: HDF5 read in a child process against in this process
# (host/io/isolated_read.h, issue #14; docs/reliability.md has its numbers).
add_executable(dtvr-hdf5-isolation-bench hdf5_isolation_bench.cpp)
target_link_libraries(dtvr-hdf5-isolation-bench PRIVATE dtvr_io)
target_compile_options(dtvr-hdf5-isolation-bench PRIVATE -Wall -Wextra)
