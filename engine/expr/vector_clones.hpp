// MS_VECTOR_CLONES: compile a kernel for the baseline ISA and for AVX2, chosen once at
// load time (GCC's ifunc-based function multi-versioning). Only "avx2" is enabled, not
// "fma": the same lane-wise IEEE operations run either way, so results are
// bit-identical on every machine.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    !defined(__SANITIZE_ADDRESS__)
#define MS_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define MS_VECTOR_CLONES
#endif
