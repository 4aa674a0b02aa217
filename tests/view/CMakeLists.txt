# `dtvr view` end to end (SPEC §7): the server started by a Python harness
# (view_harness.py) and checked over HTTP and WebSocket, in headless Chromium, and with
# a rank killed under mpiexec. Debian's python3 runs them: it has python3-selenium and
# python3-pil from cmake/install_deps.sh (a python3 earlier on PATH may not).
find_program(DTVR_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DTVR_DEBIAN_PYTHON)
  message(FATAL_ERROR "tests/view need /usr/bin/python3 (cmake/install_deps.sh installs it)")
endif()

set(DTVR_VIEW_TEST ${DTVR_DEBIAN_PYTHON} -B)  # -B: no __pycache__ in the source tree
set(DTVR_VIEW_ARGS --dtvr $<TARGET_FILE:dtvr> --mpiexec ${MPIEXEC_EXECUTABLE})

add_test(NAME view_api COMMAND ${DTVR_VIEW_TEST} ${CMAKE_CURRENT_SOURCE_DIR}/view_api_test.py ${DTVR_VIEW_ARGS})
set_tests_properties(view_api PROPERTIES ENVIRONMENT "POCL_MAX_PTHREAD_COUNT=2" TIMEOUT 300)

add_test(NAME view_api_np3
         COMMAND ${DTVR_VIEW_TEST} ${CMAKE_CURRENT_SOURCE_DIR}/view_api_test.py ${DTVR_VIEW_ARGS} --np 3)
set_tests_properties(view_api_np3 PROPERTIES ENVIRONMENT "${DTVR_MPI_TEST_ENV}" TIMEOUT 400 LABELS mpi)

# Chromium takes a core or two of its own: alone, so that its timeouts measure the page.
add_test(NAME view_browser
         COMMAND ${DTVR_VIEW_TEST} ${CMAKE_CURRENT_SOURCE_DIR}/view_browser_test.py ${DTVR_VIEW_ARGS})
set_tests_properties(view_browser PROPERTIES ENVIRONMENT "POCL_MAX_PTHREAD_COUNT=2" TIMEOUT 180 RUN_SERIAL TRUE)

add_test(NAME view_dead_rank
         COMMAND ${DTVR_VIEW_TEST} ${CMAKE_CURRENT_SOURCE_DIR}/view_dead_rank_test.py ${DTVR_VIEW_ARGS} --np 3)
set_tests_properties(view_dead_rank PROPERTIES ENVIRONMENT "${DTVR_MPI_TEST_ENV}" TIMEOUT 150 LABELS mpi)
