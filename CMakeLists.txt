# dtvr — distributed translucent volume renderer (half-angle slicing, OpenCL, MPI).
cmake_minimum_required(VERSION 3.18)
project(dtvr VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

find_package(OpenCL REQUIRED)
find_package(Threads REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(glm REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(Catch2 REQUIRED)

include(EmbedKernels)
file(GLOB DTVR_KERNEL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cl
     ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.h)
dtvr_embed_kernels(${CMAKE_CURRENT_BINARY_DIR}/embedded_kernels.cpp ${DTVR_KERNEL_FILES})

# The core library: everything but main(). One concept a file under host/ and comm/.
file(GLOB DTVR_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/comm/*.cpp)
list(REMOVE_ITEM DTVR_HOST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/host/main.cpp)
add_library(dtvr_core STATIC ${DTVR_HOST_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/embedded_kernels.cpp)
target_include_directories(dtvr_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${CMAKE_CURRENT_SOURCE_DIR}/host ${CMAKE_CURRENT_SOURCE_DIR}/comm)
target_compile_definitions(dtvr_core PUBLIC CL_HPP_TARGET_OPENCL_VERSION=120
                           CL_HPP_MINIMUM_OPENCL_VERSION=120 CL_HPP_ENABLE_EXCEPTIONS
                           GLM_FORCE_CXX17
                           DTVR_SOURCE_KERNEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/kernels")
target_compile_options(dtvr_core PRIVATE -Wall -Wextra -Wno-ignored-attributes)
target_link_libraries(dtvr_core PUBLIC OpenCL::OpenCL Threads::Threads MPI::MPI_CXX glm::glm
                      OpenEXR::OpenEXR nlohmann_json::nlohmann_json ZLIB::ZLIB PNG::PNG)

add_executable(dtvr host/main.cpp)
target_link_libraries(dtvr PRIVATE dtvr_core)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
