DEAL_II_PICKUP_TESTS()
# The .mpirun=2 variants: errors that can be raised on any rank (a runtime
# failure in one rank's part of the structure or grid, a file read on one
# rank) must stop every rank with the same message as on one rank; where the
# message names one element or point (coupling_unstable_stiff,
# reference_gradient_inverted), it is the first that the lowest failing rank
# met, so the 2-rank golden names another one of the same kind. A 2-rank
# test takes both cores.
FILE(GLOB _mpi_outputs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} "*.mpirun=2.output")
FOREACH(_f ${_mpi_outputs})
  STRING(REGEX REPLACE "\\.mpirun=2\\.output$" "" _name ${_f})
  STRING(TOLOWER "${CMAKE_BUILD_TYPE}" _build)
  SET_TESTS_PROPERTIES("errors/${_name}.mpirun=2.${_build}" PROPERTIES PROCESSORS 2)
ENDFOREACH()
