// MS_VECTOR_CLONES: compile a kernel for the baseline ISA and for AVX2, chosen once at
// load time (GCC's ifunc-based function multi-versioning). Only "avx2" is enabled, not
// "fma": the same lane-wise IEEE operations run either way, so results are
// bit-identical on every machine. MS_NO_VECTOR_CLONES compiles one variant only, the
// one of the compiler flags: the tests build each variant on its own that way
// (tests/engine/CMakeLists.txt, program_baseline_test and program_avx2_test).
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(MS_NO_VECTOR_CLONES)
#define MS_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define MS_VECTOR_CLONES
#endif
