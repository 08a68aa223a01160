// ifed-heart: hot loops compiled twice, for the baseline instruction set and
// for AVX2, the one to run chosen when the library loads.
#ifndef ifed_base_vector_clones_h
#define ifed_base_vector_clones_h

// GCC's function multiversioning (an ifunc resolved once by the loader):
// the AVX2 clone vectorizes 4 doubles wide where the baseline x86-64 build
// has 2. No FMA in the clone, so both clones round alike and give the same
// answers bit for bit. Off elsewhere, or with -DIFED_VECTOR_CLONES=OFF.
#if defined(IFED_WITH_VECTOR_CLONES) && defined(__GNUC__) && \
  !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#  define IFED_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#  define IFED_VECTOR_CLONES
#endif

#endif
