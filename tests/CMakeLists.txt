# deal.II-style test suite: each sub-folder is a category picked up by DEAL_II_PICKUP_TESTS.
SET(TEST_LIBRARIES ifed-lib)
SET(TEST_TARGET ifed-test)
SET(TEST_MPI_RANK_LIMIT 2)
SET(TEST_TIME_LIMIT 900)
ADD_SUBDIRECTORY(unit)
ADD_SUBDIRECTORY(scenes)
ADD_SUBDIRECTORY(errors)
