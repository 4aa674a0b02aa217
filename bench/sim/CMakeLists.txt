# dtvr-sim: dtvr's frame on a simulated cluster under SimGrid's SMPI (docs/simulation.md).
# Optional: built only when SimGrid (Debian libsimgrid-dev, with smpirun) is found.
#
# smpirun loads the program with dlopen, so it must be a shared object, and every object
# in it position-independent. The layers are static libraries of PIE objects, which a
# shared object cannot hold; the parts of them the simulator runs (scene and volume
# loading, the brick split and frame plan, the comm layer without MPI and OpenCL) are
# compiled once more here with -fPIC. The real MPI communicator is left out (the sim has
# its own, smpi_communicator.h says why), and so is the OpenCL compose backend: pass 3
# runs on the host backend.
find_path(SIMGRID_INCLUDE_DIR simgrid/host.h)
find_path(SMPI_INCLUDE_DIR mpi.h PATHS ${SIMGRID_INCLUDE_DIR}/smpi NO_DEFAULT_PATH)
find_library(SIMGRID_LIBRARY simgrid)
find_program(SMPIRUN smpirun)
if(NOT SIMGRID_INCLUDE_DIR OR NOT SMPI_INCLUDE_DIR OR NOT SIMGRID_LIBRARY OR NOT SMPIRUN)
  message(STATUS "SimGrid SMPI not found: dtvr-sim is not built (apt-get install libsimgrid-dev)")
  return()
endif()
message(STATUS "SimGrid SMPI found (${SMPIRUN}): building dtvr-sim")

set(root ${CMAKE_SOURCE_DIR})
file(GLOB sim_layer_sources CONFIGURE_DEPENDS ${root}/host/core/*.cpp ${root}/host/io/*.cpp)
foreach(f communicator collectives compositing compose_backend partition wire_format brick_network
          local_communicator subgroup_communicator message_fault)
  list(APPEND sim_layer_sources ${root}/comm/${f}.cpp)
endforeach()
foreach(f brick frame_plan frame_setup slice_geometry sweep_plan assignment shadow_message pass_results)
  list(APPEND sim_layer_sources ${root}/host/slicing/${f}.cpp)
endforeach()
list(APPEND sim_layer_sources ${root}/host/cli/orbit_frame.cpp ${root}/host/cli/job_split.cpp)
set_property(SOURCE ${root}/host/io/data_root.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             DTVR_DEFAULT_DATA="${DTVR_DEFAULT_DATA}")

add_library(dtvr_sim_layers OBJECT ${sim_layer_sources})
set_target_properties(dtvr_sim_layers PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(dtvr_sim_layers PUBLIC ${root})
target_compile_definitions(dtvr_sim_layers PUBLIC ${DTVR_DEFINES})
target_compile_options(dtvr_sim_layers PRIVATE ${DTVR_WARNINGS})
target_link_libraries(dtvr_sim_layers PUBLIC glm::glm nlohmann_json::nlohmann_json OpenEXR::OpenEXR ZLIB::ZLIB
                      PNG::PNG JPEG::JPEG dtvr_nifti gdcmMSFF HDF5::HDF5 Threads::Threads)

add_library(dtvr-sim SHARED sim_main.cpp smpi_communicator.cpp kernel_model.cpp sim_job.cpp sim_frame.cpp
            sim_report.cpp $<TARGET_OBJECTS:dtvr_sim_layers>)
# The file smpirun runs: build/bench/dtvr-sim, as the other benchmarks.
set_target_properties(dtvr-sim PROPERTIES PREFIX "" SUFFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
# SMPI's mpi.h before any other; the sim files are the only ones that include it.
target_include_directories(dtvr-sim BEFORE PRIVATE ${SMPI_INCLUDE_DIR} ${SIMGRID_INCLUDE_DIR})
target_compile_options(dtvr-sim PRIVATE ${DTVR_WARNINGS})
target_link_libraries(dtvr-sim PRIVATE dtvr_sim_layers ${SIMGRID_LIBRARY})
# Undefined symbols must fail the link, not the dlopen inside smpirun (smpicxx does the same).
target_link_options(dtvr-sim PRIVATE -Wl,-z,defs)

# The CTest check on a small simulated platform (label sim): bytes per rank as
# comm/partition.h predicts them, step counts, pass times that add up (check_sim.py).
find_program(DTVR_SIM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
foreach(ranks 2 3 4)
  add_test(NAME sim_ranks_${ranks}
           COMMAND ${DTVR_SIM_PYTHON} -B ${CMAKE_CURRENT_SOURCE_DIR}/check_sim.py ${SMPIRUN} $<TARGET_FILE:dtvr-sim>
                   ${CMAKE_SOURCE_DIR}/bench/platforms/this_machine.xml ${ranks})
  set_tests_properties(sim_ranks_${ranks} PROPERTIES TIMEOUT 300 LABELS sim)
endforeach()
