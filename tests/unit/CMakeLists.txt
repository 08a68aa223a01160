DEAL_II_PICKUP_TESTS()
# A test with a plain and a .mpirun=2 variant shares one executable, and
# each variant builds it through make before running it. deal.II 9.4 orders
# the variants that name a rank count, but not the plain one after them: with
# ctest -j2 the plain variant can relink the executable while the 2-rank
# variant starts it ("Text file busy", seen in CI). The plain variant therefore
# waits for the 2-rank one. A 2-rank test also takes both cores.
STRING(TOLOWER "${CMAKE_BUILD_TYPE}" _build)
FILE(GLOB _mpi_outputs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} "*.mpirun=2.output")
FOREACH(_f ${_mpi_outputs})
  STRING(REGEX REPLACE "\\.mpirun=2\\.output$" "" _name ${_f})
  SET_TESTS_PROPERTIES("unit/${_name}.mpirun=2.${_build}" PROPERTIES PROCESSORS 2)
  IF(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_name}.output)
    SET_TESTS_PROPERTIES("unit/${_name}.${_build}" PROPERTIES
      DEPENDS "unit/${_name}.mpirun=2.${_build}")
  ENDIF()
ENDFOREACH()
