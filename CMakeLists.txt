# dtvr — distributed translucent volume renderer (half-angle slicing, OpenCL, MPI).
cmake_minimum_required(VERSION 3.18)
project(dtvr VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

# DTVR_FUZZ builds only the libFuzzer targets of tests/fuzz (a build folder of its own,
# clang only): the layers they parse with, instrumented by ASan and UBSan, and nothing
# that needs OpenCL or MPI.
option(DTVR_FUZZ "Build only the libFuzzer targets (tests/fuzz; clang)" OFF)
if(DTVR_FUZZ)
  include(Fuzzing)
endif()
# DTVR_SANITIZE instruments the whole normal build with ASan and UBSan (a build folder of
# its own, build-asan; cmake/run_sanitized.sh runs part of the suite in it).
option(DTVR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(DTVR_SANITIZE)
  include(Sanitizers)
endif()

find_package(glm REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)  # libjpeg-turbo's jpeglib.h, for the viewer's frames
find_package(Boost 1.74 REQUIRED)  # header-only Beast and Asio: host/view/view_server.h says why
# libnifti2-dev: NIfTI-1 and -2 (host/io/nifti_reader.h). Found by hand: Debian 12's
# NIFTIConfig.cmake names /usr/lib/libznz.so.3.0.0, which the package installs elsewhere.
find_path(NIFTI_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti REQUIRED)
find_library(NIFTI2_LIBRARY nifti2 REQUIRED)
find_library(NIFTI_ZNZ_LIBRARY znz REQUIRED)
add_library(dtvr_nifti INTERFACE)
target_include_directories(dtvr_nifti INTERFACE ${NIFTI_INCLUDE_DIR})
target_link_libraries(dtvr_nifti INTERFACE ${NIFTI2_LIBRARY} ${NIFTI_ZNZ_LIBRARY} ZLIB::ZLIB m)
find_package(GDCM REQUIRED)   # libgdcm-dev: DICOM series (host/io/dicom_series.h)
# libhdf5-dev: HDF5 datasets (host/io/hdf5_reader.h). The serial library: every rank
# opens the file itself and reads its own hyperslabs, which needs no MPI-IO, and the io
# layer (and the fuzz build, which has no MPI) stays free of mpi.h.
find_package(HDF5 REQUIRED COMPONENTS C)

# Every target includes from the repository root only: #include "host/io/scene_file.h".
set(DTVR_DEFINES CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120
    CL_HPP_ENABLE_EXCEPTIONS GLM_FORCE_CXX17)
set(DTVR_WARNINGS -Wall -Wextra -Wno-ignored-attributes)

# One static library a layer; each links only the layers below it, so an include that
# points the wrong way fails to link (core <- io <- cl <- comm <- slicing <- methods <- view <- cli):
#   host/core     scene, volume, transfer function, camera, image, errors (no I/O)
#   host/io       scene files, volume readers, image writers, atomic files, procedural volumes
#   host/cl       OpenCL devices, kernel sources, per-device tuning
#   comm/         communicators, wire formats, compositing strategies and backends
#   host/slicing  half-angle slicing: geometry, bricks, frame set-up, brick renderer,
#                 the distributed three-pass renderer
#   host/methods  the light-volume ray caster, the reference integrator, the quality
#                 planner and the method dispatch
#   host/view     the viewer (dtvr view): HTTP/WebSocket server, view state, frame loop,
#                 progressive quality, the embedded page (host/view/page)
#   host/cli      the command line (dtvr's main, options, orbit, view)
# PIC: position-independent objects, for the layers dtvr-sim (bench/sim) links into the
# shared object smpirun loads, so that it reuses them instead of compiling them again (in
# CI that second compile cost minutes). -fno-semantic-interposition keeps the inlining a
# PIE build does: nothing interposes these functions.
function(dtvr_layer NAME)
  cmake_parse_arguments(L "PIC" "" "SOURCES;LINKS" ${ARGN})
  add_library(${NAME} STATIC ${L_SOURCES})
  if(L_PIC)
    set_target_properties(${NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(${NAME} PRIVATE -fno-semantic-interposition)
  endif()
  target_include_directories(${NAME} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${NAME} PUBLIC ${DTVR_DEFINES})
  target_compile_options(${NAME} PRIVATE ${DTVR_WARNINGS})
  target_link_libraries(${NAME} PUBLIC ${L_LINKS})
endfunction()
function(dtvr_sources VAR)
  set(files)
  foreach(dir ${ARGN})
    file(GLOB found CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
    list(APPEND files ${found})
  endforeach()
  set(${VAR} ${files} PARENT_SCOPE)
endfunction()

dtvr_sources(CORE_SOURCES host/core)
dtvr_layer(dtvr_core PIC SOURCES ${CORE_SOURCES} LINKS glm::glm nlohmann_json::nlohmann_json)
dtvr_sources(IO_SOURCES host/io)
dtvr_layer(dtvr_io PIC SOURCES ${IO_SOURCES} LINKS dtvr_core OpenEXR::OpenEXR ZLIB::ZLIB PNG::PNG
           JPEG::JPEG dtvr_nifti gdcmMSFF HDF5::HDF5)
# Where "$DTVR_DATA/..." volume paths point when the environment has no DTVR_DATA
# (host/io/data_root.h): the development machines keep the sample volumes beside the tree.
set(DTVR_DEFAULT_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "data root of scene files when DTVR_DATA is unset (docs/scene.md)")
set_property(SOURCE host/io/data_root.cpp APPEND PROPERTY COMPILE_DEFINITIONS DTVR_DEFAULT_DATA="${DTVR_DEFAULT_DATA}")

include(EmbedKernels)
if(DTVR_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
  return()
endif()

find_package(OpenCL REQUIRED)
find_package(Threads REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(Catch2 REQUIRED)
find_package(CLI11 REQUIRED)  # header-only; host/cli/options.cpp says why

file(GLOB DTVR_KERNEL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cl
     ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.h)
dtvr_embed_kernels(${CMAKE_CURRENT_BINARY_DIR}/embedded_kernels.cpp embedded_kernel_files ${DTVR_KERNEL_FILES})
dtvr_sources(CL_SOURCES host/cl)
dtvr_layer(dtvr_cl SOURCES ${CL_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/embedded_kernels.cpp
           LINKS dtvr_io OpenCL::OpenCL)

dtvr_sources(COMM_SOURCES comm)
dtvr_layer(dtvr_comm PIC SOURCES ${COMM_SOURCES} LINKS dtvr_cl MPI::MPI_CXX Threads::Threads)
dtvr_sources(SLICING_SOURCES host/slicing)
dtvr_layer(dtvr_slicing PIC SOURCES ${SLICING_SOURCES} LINKS dtvr_comm)
dtvr_sources(METHODS_SOURCES host/methods)
dtvr_layer(dtvr_methods SOURCES ${METHODS_SOURCES} LINKS dtvr_slicing)
file(GLOB DTVR_PAGE_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host/view/page/*)
dtvr_embed_files(${CMAKE_CURRENT_BINARY_DIR}/embedded_page.cpp embedded_page_files host/view/page.h PageFile
                 ${DTVR_PAGE_FILES})
dtvr_sources(VIEW_SOURCES host/view)
dtvr_layer(dtvr_view SOURCES ${VIEW_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/embedded_page.cpp
           LINKS dtvr_methods Boost::headers)
dtvr_sources(CLI_SOURCES host/cli)
list(REMOVE_ITEM CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/host/cli/main.cpp)
dtvr_layer(dtvr_cli SOURCES ${CLI_SOURCES} LINKS dtvr_view)
target_link_libraries(dtvr_cli PRIVATE CLI11::CLI11)

add_executable(dtvr host/cli/main.cpp)
target_link_libraries(dtvr PRIVATE dtvr_cli)
target_compile_options(dtvr PRIVATE ${DTVR_WARNINGS})

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
