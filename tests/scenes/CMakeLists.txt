DEAL_II_PICKUP_TESTS()
# A 2-rank test takes both cores: running it beside another test
# oversubscribes the machine and Open MPI's busy polling makes both crawl.
FILE(GLOB _mpi_outputs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} "*.mpirun=2.output")
FOREACH(_f ${_mpi_outputs})
  STRING(REGEX REPLACE "\\.mpirun=2\\.output$" "" _name ${_f})
  STRING(TOLOWER "${CMAKE_BUILD_TYPE}" _build)
  SET_TESTS_PROPERTIES("scenes/${_name}.mpirun=2.${_build}" PROPERTIES PROCESSORS 2)
ENDFOREACH()
