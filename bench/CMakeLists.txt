# Benchmarks: see bench/README.md.
# dtvr-bench times whole frames of the slicer on the embedded default scene and on the
# scenes under scenes/; DTVR_SOURCE_DIR lets it find those without a --scene argument.
add_executable(dtvr-bench render_bench.cpp accuracy_bench.cpp)
target_link_libraries(dtvr-bench PRIVATE dtvr_core)
target_compile_definitions(dtvr-bench PRIVATE DTVR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(dtvr-bench PRIVATE -Wall -Wextra -Wno-ignored-attributes)
