# deal.II-style test suite: each sub-folder is a category picked up by DEAL_II_PICKUP_TESTS.
# zlib: tests/unit/structure_output decodes the VTU points (zlib comes with deal.II)
SET(TEST_LIBRARIES ifed-lib z)
SET(TEST_TARGET ifed-test)
SET(TEST_MPI_RANK_LIMIT 3)
SET(TEST_TIME_LIMIT 900)
ADD_SUBDIRECTORY(unit)
ADD_SUBDIRECTORY(scenes)
ADD_SUBDIRECTORY(errors)
# No golden holds FAIL, FAILED or NO (nor a scene golden an error), and no
# variant golden exists.
ADD_TEST(NAME lint/goldens COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/lint/goldens.py ${CMAKE_CURRENT_SOURCE_DIR})
SET_TESTS_PROPERTIES(lint/goldens PROPERTIES
  PASS_REGULAR_EXPRESSION "^PASS|\nPASS" FAIL_REGULAR_EXPRESSION "FAIL:" TIMEOUT 60)
# Restart: kill -9 after a checkpoint, resume, the same state bit for bit
# (tests/restart/kill_resume.sh), on 1 and 2 ranks; the source ODE in the
# fluid (tests/circulation/source_transient.py).
FOREACH(_ranks 1 2)
  ADD_TEST(NAME restart/kill_resume.ranks=${_ranks}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/restart/kill_resume.sh $<TARGET_FILE:ifed> ${_ranks}
      ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/restart/ranks=${_ranks})
  SET_TESTS_PROPERTIES(restart/kill_resume.ranks=${_ranks} PROPERTIES
    PASS_REGULAR_EXPRESSION "^PASS|\nPASS" FAIL_REGULAR_EXPRESSION "FAIL" PROCESSORS ${_ranks} TIMEOUT 300)
  # the same for a coupled scene (structure, fluid and coupling state)
  ADD_TEST(NAME restart/kill_resume_fsi.ranks=${_ranks}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/restart/kill_resume.sh $<TARGET_FILE:ifed> ${_ranks}
      ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/restart/fsi.ranks=${_ranks} fsi)
  SET_TESTS_PROPERTIES(restart/kill_resume_fsi.ranks=${_ranks} PROPERTIES
    PASS_REGULAR_EXPRESSION "^PASS|\nPASS" FAIL_REGULAR_EXPRESSION "FAIL" PROCESSORS ${_ranks} TIMEOUT 300)
  # the same with the disk in a refined box of the cavity (both grids' state)
  ADD_TEST(NAME restart/kill_resume_fsi_nested.ranks=${_ranks}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/restart/kill_resume.sh $<TARGET_FILE:ifed> ${_ranks}
      ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/restart/fsi_nested.ranks=${_ranks} fsi_nested)
  SET_TESTS_PROPERTIES(restart/kill_resume_fsi_nested.ranks=${_ranks} PROPERTIES
    PASS_REGULAR_EXPRESSION "^PASS|\nPASS" FAIL_REGULAR_EXPRESSION "FAIL" PROCESSORS ${_ranks} TIMEOUT 300)
  # the pressure-driven source against its ODE with the sampled pressure
  ADD_TEST(NAME circulation/source_transient.ranks=${_ranks}
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/circulation/source_transient.py $<TARGET_FILE:ifed> ${_ranks}
      ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/circulation/source_transient.ranks=${_ranks})
  SET_TESTS_PROPERTIES(circulation/source_transient.ranks=${_ranks} PROPERTIES
    PASS_REGULAR_EXPRESSION "^PASS|\nPASS" FAIL_REGULAR_EXPRESSION "FAIL" PROCESSORS ${_ranks} TIMEOUT 300)
  # a structure driven past its limit load: the message and summary.json
  ADD_TEST(NAME summary/limit_load.ranks=${_ranks}
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/summary/limit_load.py $<TARGET_FILE:ifed> ${_ranks}
      ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/summary/limit_load.ranks=${_ranks})
  SET_TESTS_PROPERTIES(summary/limit_load.ranks=${_ranks} PROPERTIES
    PASS_REGULAR_EXPRESSION "^PASS|\nPASS" FAIL_REGULAR_EXPRESSION "FAIL" PROCESSORS ${_ranks} TIMEOUT 300)
  # the kernel advisory at walls: in the log and summary.json, and only there
  ADD_TEST(NAME summary/kernel_wall_warning.ranks=${_ranks}
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/summary/kernel_wall_warning.py $<TARGET_FILE:ifed> ${_ranks}
      ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/summary/kernel_wall_warning.ranks=${_ranks})
  SET_TESTS_PROPERTIES(summary/kernel_wall_warning.ranks=${_ranks} PROPERTIES
    PASS_REGULAR_EXPRESSION "^PASS|\nPASS" FAIL_REGULAR_EXPRESSION "FAIL" PROCESSORS ${_ranks} TIMEOUT 300)
  # what a failed run leaves in summary.json (error, failed_in, failed_after_step)
  ADD_TEST(NAME summary/failed_run.ranks=${_ranks}
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/summary/failed_run.py $<TARGET_FILE:ifed> ${_ranks}
      ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/summary/failed_run.ranks=${_ranks})
  SET_TESTS_PROPERTIES(summary/failed_run.ranks=${_ranks} PROPERTIES
    PASS_REGULAR_EXPRESSION "^PASS|\nPASS" FAIL_REGULAR_EXPRESSION "FAIL" PROCESSORS ${_ranks} TIMEOUT 300)
  # exit status and summary.json status: checks pass (0, ok), a check fails
  # (2, checks_failed), input errors (1, the message names the parameter or file)
  ADD_TEST(NAME summary/exit_status.ranks=${_ranks}
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/summary/exit_status.py $<TARGET_FILE:ifed> ${_ranks}
      ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/summary/exit_status.ranks=${_ranks})
  SET_TESTS_PROPERTIES(summary/exit_status.ranks=${_ranks} PROPERTIES
    PASS_REGULAR_EXPRESSION "^PASS|\nPASS" FAIL_REGULAR_EXPRESSION "FAIL" PROCESSORS ${_ranks} TIMEOUT 300)
  # SIGTERM to the ranks after the first checkpoint: exit 0, status stopped;
  # --resume ends bit for bit as the uninterrupted run
  ADD_TEST(NAME restart/sigterm_resume.ranks=${_ranks}
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/restart/sigterm_resume.py $<TARGET_FILE:ifed> ${_ranks}
      ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/restart/sigterm.ranks=${_ranks})
  SET_TESTS_PROPERTIES(restart/sigterm_resume.ranks=${_ranks} PROPERTIES
    PASS_REGULAR_EXPRESSION "^PASS|\nPASS" FAIL_REGULAR_EXPRESSION "FAIL" PROCESSORS ${_ranks} TIMEOUT 300)
ENDFOREACH()
# Pressure and volume control on the same levels of Land problem 2 and the
# Klotz scene (the bordered Newton on 2 ranks; the thick sphere's scene tests
# cover 1 and 2).
ADD_TEST(NAME structure/volume_control_agrees.ranks=2
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/structure/volume_control_agrees.py $<TARGET_FILE:ifed> 2
    ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/structure/volume_control_agrees.ranks=2)
SET_TESTS_PROPERTIES(structure/volume_control_agrees.ranks=2 PROPERTIES
  PASS_REGULAR_EXPRESSION "^PASS|\nPASS" FAIL_REGULAR_EXPRESSION "FAIL" PROCESSORS 2 TIMEOUT 600)
