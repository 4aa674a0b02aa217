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
add_library(dtvr_micro STATIC micro_slice.cpp micro_buffer_cases.cpp micro_slice_cases.cpp
            micro_overhead.cpp micro_tune.cpp bench_kernels.cpp ${CMAKE_CURRENT_BINARY_DIR}/bench_kernels_table.cpp)
target_link_libraries(dtvr_micro PUBLIC dtvr_cli dtvr_native_baseline)
target_compile_options(dtvr_micro PRIVATE -Wall -Wextra -Wno-ignored-attributes)
add_executable(dtvr-micro micro_bench.cpp)
target_link_libraries(dtvr-micro PRIVATE dtvr_micro benchmark::benchmark)
target_compile_options(dtvr-micro PRIVATE -Wall -Wextra -Wno-ignored-attributes)

# dtvr-make-volume: large generated volumes for the data-at-scale benchmark
# (bench/scale_bench.py) and the MPI tests that read a file brick by brick.
add_executable(dtvr-make-volume make_volume.cpp)
target_compile_options(dtvr-make-volume PRIVATE -O2 -Wall -Wextra)

# dtvr-mpiio-bench: each rank's brick boxes read by pread against MPI-IO subarray views,
# independent and collective (bench/mpiio_bench.py, docs/data.md).
add_executable(dtvr-mpiio-bench mpiio_bench.cpp)
target_link_libraries(dtvr-mpiio-bench PRIVATE dtvr_cli MPI::MPI_CXX)
target_compile_options(dtvr-mpiio-bench PRIVATE -Wall -Wextra)
