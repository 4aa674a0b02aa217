# dtvr-sim: dtvr's frame on a simulated cluster under SimGrid's SMPI (docs/simulation.md).
# Optional: built only when SimGrid (Debian libsimgrid-dev, with smpirun) is found, and not
# with -DDTVR_SIM=OFF or in a sanitized build (run_sanitized.sh builds only the targets its
# tests need). Without it, the CTest check is registered as skipped (exit 77), not passed.
option(DTVR_SIM "Build dtvr-sim when SimGrid's SMPI is found" ON)
find_path(SIMGRID_INCLUDE_DIR simgrid/host.h)
find_path(SMPI_INCLUDE_DIR mpi.h PATHS ${SIMGRID_INCLUDE_DIR}/smpi NO_DEFAULT_PATH)
find_library(SIMGRID_LIBRARY simgrid)
find_program(SMPIRUN smpirun)
find_program(DTVR_SIM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(sim_ranks 2 3 4)
set(sim_off "")
if(NOT DTVR_SIM)
  set(sim_off "DTVR_SIM is OFF")
elseif(DTVR_SANITIZE)
  set(sim_off "not in a sanitized build")
elseif(NOT SIMGRID_INCLUDE_DIR OR NOT SMPI_INCLUDE_DIR OR NOT SIMGRID_LIBRARY OR NOT SMPIRUN)
  set(sim_off "SimGrid SMPI not found (apt-get install libsimgrid-dev)")
endif()
if(sim_off)
  message(STATUS "dtvr-sim is not built: ${sim_off}")
  foreach(ranks ${sim_ranks})
    add_test(NAME sim_ranks_${ranks} COMMAND ${DTVR_SIM_PYTHON} -c
             "print('sim_ranks_${ranks}: skipped: ${sim_off}'); raise SystemExit(77)")
    set_tests_properties(sim_ranks_${ranks} PROPERTIES SKIP_RETURN_CODE 77 LABELS sim)
  endforeach()
  return()
endif()
message(STATUS "SimGrid SMPI found (${SMPIRUN}): building dtvr-sim")

# smpirun loads the program with dlopen, so it must be a shared object, and every object
# in it position-independent: the layers it runs (scene and volume loading, the brick split
# and frame plan, the comm layer) are built PIC for it (dtvr_layer(... PIC) in the top
# CMakeLists.txt) and linked here as archives, so only the members it calls come in: not
# the real MPI communicator (the sim has its own, smpi_communicator.h says why), nor the
# OpenCL compose backend (pass 3 runs on the host backend), nor anything of OpenCL or Open
# MPI. The archives are named by file, not as targets: a target would bring their link
# interface, Open MPI's libmpi and OpenCL among it, into a program that SMPI's MPI runs.
# The two files of the cli layer it needs are compiled here (that layer is not PIC).
set(root ${CMAKE_SOURCE_DIR})
add_library(dtvr-sim SHARED sim_main.cpp smpi_communicator.cpp kernel_model.cpp slice_samples.cpp sim_job.cpp sim_frame.cpp
            sim_report.cpp ${root}/host/cli/orbit_frame.cpp ${root}/host/cli/job_split.cpp)
add_dependencies(dtvr-sim dtvr_core dtvr_io dtvr_comm dtvr_slicing)
# The file smpirun runs: build/bench/dtvr-sim, as the other benchmarks.
set_target_properties(dtvr-sim PROPERTIES PREFIX "" SUFFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
# SMPI's mpi.h before any other; the sim files are the only ones that include it.
target_include_directories(dtvr-sim BEFORE PRIVATE ${SMPI_INCLUDE_DIR} ${SIMGRID_INCLUDE_DIR})
target_include_directories(dtvr-sim PRIVATE ${root})
target_compile_definitions(dtvr-sim PRIVATE ${DTVR_DEFINES})
target_compile_options(dtvr-sim PRIVATE ${DTVR_WARNINGS})
target_link_libraries(dtvr-sim PRIVATE
  -Wl,--start-group $<TARGET_FILE:dtvr_slicing> $<TARGET_FILE:dtvr_comm> $<TARGET_FILE:dtvr_io>
  $<TARGET_FILE:dtvr_core> -Wl,--end-group
  glm::glm nlohmann_json::nlohmann_json OpenEXR::OpenEXR ZLIB::ZLIB PNG::PNG JPEG::JPEG dtvr_nifti gdcmMSFF
  HDF5::HDF5 Threads::Threads ${SIMGRID_LIBRARY})
# Undefined symbols must fail the link, not the dlopen inside smpirun (smpicxx does the same).
target_link_options(dtvr-sim PRIVATE -Wl,-z,defs)

# The CTest check on a small simulated platform (label sim, docs/simulation.md#test):
# bytes per rank as dtvr render sends them under mpiexec for the same split (one strategy
# a rank count: 2 the paper's pipeline, 3 binary swap with its fold, 4 direct send), at most
# comm/partition.h's whole-image totals, step counts, pass times that add up (check_sim.py).
set(sim_strategy_2 pipeline)
set(sim_strategy_3 binary-swap)
set(sim_strategy_4 direct)
foreach(ranks ${sim_ranks})
  add_test(NAME sim_ranks_${ranks}
           COMMAND ${DTVR_SIM_PYTHON} -B ${CMAKE_CURRENT_SOURCE_DIR}/check_sim.py ${SMPIRUN} $<TARGET_FILE:dtvr-sim>
                   ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:dtvr> ${CMAKE_SOURCE_DIR}/bench/platforms/this_machine.xml
                   ${ranks} ${sim_strategy_${ranks}})
  set_tests_properties(sim_ranks_${ranks} PROPERTIES TIMEOUT 300 LABELS "sim;mpi" ENVIRONMENT
                       "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;POCL_MAX_PTHREAD_COUNT=1")
endforeach()
