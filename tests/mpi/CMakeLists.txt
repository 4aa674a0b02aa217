# MPI tests: the compositing strategies on real ranks (tests/mpi_compositing_main.cpp),
# run under mpiexec for 1-4 ranks; the program's exit code is the verdict on every rank.
add_executable(mpi_compositing ../mpi_compositing_main.cpp)
target_link_libraries(mpi_compositing PRIVATE dtvr_cli)

foreach(np 1 2 3 4)
  add_test(NAME mpi_compositing_np${np}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe
                   ${MPIEXEC_PREFLAGS} $<TARGET_FILE:mpi_compositing> ${MPIEXEC_POSTFLAGS})
  set_tests_properties(mpi_compositing_np${np} PROPERTIES
                       ENVIRONMENT "${DTVR_MPI_TEST_ENV}" TIMEOUT 120 LABELS mpi)
endforeach()

# A rank that leaves without composing: the others must report it by name within the
# 2 s timeout and abort the job (which then ends non-zero) rather than hang. The pass
# condition is the survivors' line; CTest ignores the exit code with
# PASS_REGULAR_EXPRESSION, and TIMEOUT catches a hang.
add_test(NAME mpi_compositing_dead_rank
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 3 --oversubscribe
                 ${MPIEXEC_PREFLAGS} $<TARGET_FILE:mpi_compositing> --test-dead-rank
                 ${MPIEXEC_POSTFLAGS})
set_tests_properties(mpi_compositing_dead_rank PROPERTIES
                     ENVIRONMENT "${DTVR_MPI_TEST_ENV};DTVR_COMM_TIMEOUT=2" TIMEOUT 30 LABELS mpi
                     PASS_REGULAR_EXPRESSION "dead-rank check: rank [02]: no message from rank 1 \\(tag [0-9]+\\) within 2 s")

# SPEC §6 on real ranks: the distributed renderer against the single-brick image. The
# sanitized build renders a subset (--quick: every strategy, fewer views and splits),
# since the whole set under ASan does not fit its CI stage (docs/reliability.md).
add_executable(mpi_render ../mpi_render_main.cpp)
target_link_libraries(mpi_render PRIVATE dtvr_cli)
set(DTVR_MPI_RENDER_ARGS "")
if(DTVR_SANITIZE)
  set(DTVR_MPI_RENDER_ARGS --quick)
endif()
foreach(np 1 2 3 4)
  add_test(NAME mpi_render_np${np}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe
                   ${MPIEXEC_PREFLAGS} $<TARGET_FILE:mpi_render> ${DTVR_MPI_RENDER_ARGS} ${MPIEXEC_POSTFLAGS})
  set_tests_properties(mpi_render_np${np} PROPERTIES
                       ENVIRONMENT "${DTVR_MPI_TEST_ENV}" TIMEOUT 600 LABELS mpi)
endforeach()

# Fault tests: SCRIPT MPIEXEC DTVR PASS RANK HOW for each PASS:RANK:HOW of the list, as
# CTest entries mpi_render_<KIND>_<PASS>_<HOW>; the script's exit status is the verdict.
function(dtvr_fault_tests kind script)
  foreach(fault ${ARGN})
    string(REPLACE ":" ";" parts ${fault})
    list(GET parts 0 pass)
    list(GET parts 1 rank)
    list(GET parts 2 how)
    add_test(NAME mpi_render_${kind}_${pass}_${how}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:dtvr> ${pass} ${rank} ${how})
    set_tests_properties(mpi_render_${kind}_${pass}_${how} PROPERTIES ENVIRONMENT "${DTVR_MPI_TEST_ENV}"
                         TIMEOUT 120 LABELS mpi)
  endforeach()
endfunction()

# A rank that dies as each of the three passes starts (killed, or failing) ends the job
# within 60 s, and the message names that rank (dead_rank.sh says how).
dtvr_fault_tests(dead_rank dead_rank.sh
                 shadow:1:kill render:2:kill composite:1:kill shadow:2:fail render:1:fail composite:2:fail)
# A rank whose shadow maps or framelet pieces arrive truncated or as garbage: the job
# ends non-zero within 60 s, the receiver's line names the sending rank, and no image is
# written (bad_message.sh).
dtvr_fault_tests(bad_message bad_message.sh
                 shadow:1:truncate shadow:2:garbage composite:1:garbage composite:2:truncate)

# Each rank reads only its own bricks from a generated NRRD file; a cap on host memory
# streams them (file_bricks.sh says what it checks).
add_test(NAME mpi_file_bricks
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/file_bricks.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:dtvr>
                 $<TARGET_FILE:dtvr-make-volume> $<TARGET_FILE:dtvr-bench>)
set_tests_properties(mpi_file_bricks PROPERTIES ENVIRONMENT "${DTVR_MPI_TEST_ENV}" TIMEOUT 300 LABELS mpi)

# dtvr-composite-bench checks itself: 2 ranks at 64², every dtvr strategy, backend and wire
# format (IceT's too where it was found) against the serial composite; the bench exits 1
# on a difference above 1e-5. About 2 s (bench/ is added after tests/, hence the
# generator expression rather than if(TARGET)).
add_test(NAME mpi_composite_bench_np2
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe ${MPIEXEC_PREFLAGS}
                 $<TARGET_FILE:dtvr-composite-bench> --size 64 --reps 2 ${MPIEXEC_POSTFLAGS})
set_tests_properties(mpi_composite_bench_np2 PROPERTIES ENVIRONMENT "${DTVR_MPI_TEST_ENV}" TIMEOUT 60 LABELS mpi)

# Per-rank busy and CPU times per pass in `dtvr orbit --json` (rank_busy.sh says what it
# checks; 2 ranks, 3 frames at 64², a few seconds).
add_test(NAME mpi_orbit_rank_busy
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rank_busy.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:dtvr>)
set_tests_properties(mpi_orbit_rank_busy PROPERTIES ENVIRONMENT "${DTVR_MPI_TEST_ENV}" TIMEOUT 120 LABELS mpi)
