## ifed-heart: immersed finite element / finite difference heart simulator on deal.II 9.4
CMAKE_MINIMUM_REQUIRED(VERSION 3.13.4)

FIND_PACKAGE(deal.II 9.4.0 REQUIRED
  HINTS ${DEAL_II_DIR} ../ ../../ $ENV{DEAL_II_DIR} /usr/share/cmake/deal.II)

# Release by default: tests do real nonlinear solves and debug is ~20x slower.
IF(NOT CMAKE_BUILD_TYPE)
  SET(CMAKE_BUILD_TYPE "Release" CACHE STRING "Debug or Release")
ENDIF()
DEAL_II_INITIALIZE_CACHED_VARIABLES()

FIND_PROGRAM(CCACHE_PROGRAM ccache)
IF(CCACHE_PROGRAM)
  SET(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
ENDIF()

PROJECT(ifed-heart CXX)

IF(NOT DEAL_II_WITH_TRILINOS OR NOT DEAL_II_WITH_MPI OR NOT DEAL_II_WITH_METIS)
  MESSAGE(FATAL_ERROR "ifed-heart needs deal.II with MPI, Trilinos and METIS (Debian's libdeal.ii-dev has them).")
ENDIF()

FILE(GLOB_RECURSE IFED_LIB_SOURCES
  ${CMAKE_SOURCE_DIR}/source/base/*.cc
  ${CMAKE_SOURCE_DIR}/source/structure/*.cc
  ${CMAKE_SOURCE_DIR}/source/fluid/*.cc
  ${CMAKE_SOURCE_DIR}/source/coupling/*.cc
  ${CMAKE_SOURCE_DIR}/source/scene/*.cc)

# The multigrid kernels at -O3 (after deal.II's -O2 in Release): GCC then
# vectorizes the stride-2 red-black sweeps (measured in doc/performance.md).
OPTION(IFED_O3_MULTIGRID "Compile source/fluid/multigrid.cc with -O3 in Release" ON)
IF(CMAKE_BUILD_TYPE STREQUAL "Release" AND IFED_O3_MULTIGRID)
  SET_SOURCE_FILES_PROPERTIES(${CMAKE_SOURCE_DIR}/source/fluid/multigrid.cc PROPERTIES COMPILE_OPTIONS "-O3")
ENDIF()
# The kernel weights and the spread/interpolation loops of the coupling at
# -O3 without errno from sqrt (no code here reads errno): GCC then
# vectorizes the weights of a batch of points (doc/performance.md).
IF(CMAKE_BUILD_TYPE STREQUAL "Release")
  SET_SOURCE_FILES_PROPERTIES(${CMAKE_SOURCE_DIR}/source/coupling/kernel.cc
    ${CMAKE_SOURCE_DIR}/source/coupling/mac_transfer.cc ${CMAKE_SOURCE_DIR}/source/coupling/mass_solver.cc PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math")
ENDIF()
ADD_LIBRARY(ifed-lib SHARED ${IFED_LIB_SOURCES})
# The coupling's hot loops also as AVX2 clones, chosen at load time on CPUs
# that have it (include/ifed/base/vector_clones.h; same answers bit for bit).
OPTION(IFED_VECTOR_CLONES "Compile the coupling's hot loops for AVX2 as well (x86-64, GCC)" ON)
IF(IFED_VECTOR_CLONES)
  TARGET_COMPILE_DEFINITIONS(ifed-lib PRIVATE IFED_WITH_VECTOR_CLONES)
ENDIF()
TARGET_INCLUDE_DIRECTORIES(ifed-lib PUBLIC ${CMAKE_SOURCE_DIR}/include)
TARGET_COMPILE_DEFINITIONS(ifed-lib PUBLIC IFED_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
DEAL_II_SETUP_TARGET(ifed-lib)

ADD_EXECUTABLE(ifed ${CMAKE_SOURCE_DIR}/source/app/ifed.cc)
TARGET_LINK_LIBRARIES(ifed ifed-lib)
DEAL_II_SETUP_TARGET(ifed)

ADD_EXECUTABLE(ifed-test ${CMAKE_SOURCE_DIR}/source/app/ifed_test.cc)
TARGET_LINK_LIBRARIES(ifed-test ifed-lib)
DEAL_II_SETUP_TARGET(ifed-test)

# Micro-benchmarks for contrib/benchmarks (STREAM triad, multigrid factors).
ADD_EXECUTABLE(ifed-bench ${CMAKE_SOURCE_DIR}/source/app/ifed_bench.cc)
TARGET_LINK_LIBRARIES(ifed-bench ifed-lib)
DEAL_II_SETUP_TARGET(ifed-bench)

# Tests (deal.II style): ctest in the build directory.
# Root (as in CI) needs these flags for Open MPI.
SET(DEAL_II_MPIEXEC_PREFLAGS "--allow-run-as-root;--oversubscribe")
ENABLE_TESTING()
ADD_SUBDIRECTORY(tests)
