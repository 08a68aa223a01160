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
# A scripted test: <interpreter> <script> <ifed> <ranks> <source dir> <work
# dir> [extra], passing when its last line says PASS and no line says FAIL.
FUNCTION(IFED_SCRIPT_TEST name ranks work interpreter script)
  ADD_TEST(NAME ${name}
    COMMAND ${interpreter} ${CMAKE_CURRENT_SOURCE_DIR}/${script} $<TARGET_FILE:ifed> ${ranks}
      ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${work} ${ARGN})
  SET_TESTS_PROPERTIES(${name} PROPERTIES
    PASS_REGULAR_EXPRESSION "^PASS|\nPASS" FAIL_REGULAR_EXPRESSION "FAIL" PROCESSORS ${ranks} TIMEOUT 300)
ENDFUNCTION()
FOREACH(_ranks 1 2)
  # Restart: kill -9 after a checkpoint, resume, the same state bit for bit,
  # for a fluid scene, a coupled one (structure, fluid and coupling state) and
  # the disk in a refined box of the cavity (both grids' state)
  IFED_SCRIPT_TEST(restart/kill_resume.ranks=${_ranks} ${_ranks} restart/ranks=${_ranks}
    sh restart/kill_resume.sh)
  IFED_SCRIPT_TEST(restart/kill_resume_fsi.ranks=${_ranks} ${_ranks} restart/fsi.ranks=${_ranks}
    sh restart/kill_resume.sh fsi)
  IFED_SCRIPT_TEST(restart/kill_resume_fsi_nested.ranks=${_ranks} ${_ranks} restart/fsi_nested.ranks=${_ranks}
    sh restart/kill_resume.sh fsi_nested)
  # SIGTERM to the ranks after the first checkpoint: exit 0, status stopped;
  # --resume ends bit for bit as the uninterrupted run
  IFED_SCRIPT_TEST(restart/sigterm_resume.ranks=${_ranks} ${_ranks} restart/sigterm.ranks=${_ranks}
    python3 restart/sigterm_resume.py)
  # the pressure-driven source against its ODE with the sampled pressure
  IFED_SCRIPT_TEST(circulation/source_transient.ranks=${_ranks} ${_ranks}
    circulation/source_transient.ranks=${_ranks} python3 circulation/source_transient.py)
  # a structure driven past its limit load: the message and summary.json
  IFED_SCRIPT_TEST(summary/limit_load.ranks=${_ranks} ${_ranks} summary/limit_load.ranks=${_ranks}
    python3 summary/limit_load.py)
  # the kernel advisory at walls: in the log and summary.json, and only there
  IFED_SCRIPT_TEST(summary/kernel_wall_warning.ranks=${_ranks} ${_ranks}
    summary/kernel_wall_warning.ranks=${_ranks} python3 summary/kernel_wall_warning.py)
  # what a failed run leaves in summary.json (error, failed_in, failed_after_step)
  IFED_SCRIPT_TEST(summary/failed_run.ranks=${_ranks} ${_ranks} summary/failed_run.ranks=${_ranks}
    python3 summary/failed_run.py)
  # exit status and summary.json status: checks pass (0, ok), a check fails
  # (2, checks_failed), input errors (1, the message names the parameter or file)
  IFED_SCRIPT_TEST(summary/exit_status.ranks=${_ranks} ${_ranks} summary/exit_status.ranks=${_ranks}
    python3 summary/exit_status.py)
ENDFOREACH()
# Pressure and volume control on the same levels of Land problem 2 and the
# Klotz scene (the bordered Newton on 2 ranks; the thick sphere's scene tests
# cover 1 and 2).
# Linear solver = direct: three runs on 3 ranks, the same bits
IFED_SCRIPT_TEST(structure/direct_reproducible.ranks=3 3 structure/direct_reproducible.ranks=3
  python3 structure/direct_reproducible.py)
ADD_TEST(NAME structure/volume_control_agrees.ranks=2
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/structure/volume_control_agrees.py $<TARGET_FILE:ifed> 2
    ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/structure/volume_control_agrees.ranks=2)
SET_TESTS_PROPERTIES(structure/volume_control_agrees.ranks=2 PROPERTIES
  PASS_REGULAR_EXPRESSION "^PASS|\nPASS" FAIL_REGULAR_EXPRESSION "FAIL" PROCESSORS 2 TIMEOUT 600)
# Several immersed parts: two disks as two parts = one part of both, mixed
# kernels and couplings the same on 1, 2 and 3 ranks, and the refusals
IFED_SCRIPT_TEST(coupling/two_parts.ranks=3 3 coupling/two_parts.ranks=3
  python3 coupling/two_parts.py)
