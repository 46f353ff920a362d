#pragma once
// Helpers of the per-frame kernels (core/src/geometry, the deformer plugins; not
// for general use): a 4-double vector type and a function attribute that
// compiles a kernel three times, for x86-64-v4 (AVX-512), x86-64-v3 (AVX2 + FMA)
// and for the baseline, with
// the choice made once at load time (GCC/Clang function multi-versioning). The
// build stays portable (no -march flag) and recent CPUs still get AVX2 and FMA.
// Kernels using v4d should be plain functions over raw arrays marked
// SKINNING_SIMD_CLONES; elsewhere v4d compiles to pairs of SSE2 operations.

namespace skinning::simd {

// Four doubles; aligned(8) and may_alias make a dereferenced v4d pointer an
// unaligned load/store of any double array.
typedef double v4d __attribute__((vector_size(32), aligned(8), may_alias));
// Eight doubles: one AVX-512 register, two AVX ones, four SSE2 ones.
typedef double v8d __attribute__((vector_size(64), aligned(8), may_alias));

}  // namespace skinning::simd

// Macros rather than functions: a function returning v4d would change its ABI
// between the AVX and the baseline clone (GCC's -Wpsabi).
#define SKINNING_LOAD4(p) (*reinterpret_cast<const ::skinning::simd::v4d*>(p))
#define SKINNING_STORE4(p, v) (*reinterpret_cast<::skinning::simd::v4d*>(p) = (v))
#define SKINNING_LOAD8(p) (*reinterpret_cast<const ::skinning::simd::v8d*>(p))
#define SKINNING_STORE8(p, v) (*reinterpret_cast<::skinning::simd::v8d*>(p) = (v))

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__SANITIZE_ADDRESS__) && defined(__ELF__)
#define SKINNING_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define SKINNING_SIMD_CLONES
#endif
