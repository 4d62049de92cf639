// SIMD lanes for the contact kernel: the instruction sets it can use, the widest one this CPU
// has (chosen at run time, so the default build runs AVX2 / AVX-512 code where the CPU has it),
// and per instruction set the vector types, gathers and comparisons. Compiler builtins only (GCC
// vector extensions under target attributes): no extra dependency, nothing to enable.
#pragma once

#include "fdem/detail/require.hpp"

#include <cstdint>

// Lanes need GCC (vector extensions, per-function targets and optimize attributes) on x86-64.
// Clang is left on the scalar path: its contraction of a*b+c is per expression and cannot be
// switched off per function here, which would break the bitwise equality with the scalar path.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define FDEM_HAVE_LANES 1
// No contraction into FMA inside the lanes: each lane then rounds exactly as the scalar code
// (generic x86-64 has no FMA), so every instruction set gives bitwise the same results.
#define FDEM_LANES_AVX2 __attribute__((target("avx2"), optimize("fp-contract=off")))
#define FDEM_LANES_AVX512                                                                          \
  __attribute__((target("avx512f,avx512dq,avx512vl,avx512bw"), optimize("fp-contract=off")))
#else
#define FDEM_HAVE_LANES 0
#endif

namespace fdem {

/// Instruction set of the contact kernel: scalar, AVX2 (4 doubles / 8 floats in a lane group),
/// AVX-512 F+DQ+VL+BW (8 / 16), or the widest this CPU has. All give bitwise the same results.
enum class simd_isa { scalar, avx2, avx512, best };

inline const char* to_string(simd_isa isa) {
  switch (isa) {
  case simd_isa::scalar:
    return "scalar";
  case simd_isa::avx2:
    return "avx2";
  case simd_isa::avx512:
    return "avx512";
  default:
    return "best";
  }
}

/// Whether this build and CPU can run `isa` (scalar and best always can).
inline bool simd_isa_available(simd_isa isa) {
#if FDEM_HAVE_LANES
  switch (isa) {
  case simd_isa::avx2:
    return __builtin_cpu_supports("avx2");
  case simd_isa::avx512:
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
           __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw");
  default:
    return true;
  }
#else
  return isa == simd_isa::scalar || isa == simd_isa::best;
#endif
}

/// The instruction set `want` stands for: `best` is the widest available; an unavailable one
/// is refused with its name.
inline simd_isa resolve_simd_isa(simd_isa want) {
  if (want == simd_isa::best) {
    if (simd_isa_available(simd_isa::avx512)) return simd_isa::avx512;
    if (simd_isa_available(simd_isa::avx2)) return simd_isa::avx2;
    return simd_isa::scalar;
  }
  detail::require(simd_isa_available(want), "simd instruction set", to_string(want),
                  "is not supported by this CPU or build (use best or scalar)");
  return want;
}

#if FDEM_HAVE_LANES
namespace detail {

typedef double lanes_d4 __attribute__((vector_size(32)));
typedef float lanes_f8 __attribute__((vector_size(32)));
typedef double lanes_d8 __attribute__((vector_size(64)));
typedef float lanes_f16 __attribute__((vector_size(64)));

// Per lane-group type, compiled for its instruction set: the gather out[l] = base[idx[l]] (by
// element loads: on the Zen 5 of docs/PERFORMANCE.md the hardware gathers made the kernel slower
// than scalar), the comparisons and the clamp. A comparison written in generic (default-target)
// code is split into scalar compares by GCC even when that code is inlined into an AVX
// function, so the kernel's templates call these instead.
#define FDEM_LANES_OPS(TARGET, V, T)                                                               \
  inline TARGET void lanes_gather(V& out, const T* base, const std::int32_t* idx) {                \
    for (int l = 0; l < static_cast<int>(sizeof(V) / sizeof(T)); ++l)                              \
      out[l] = base[idx[l]];                                                                       \
  }                                                                                                \
  inline TARGET void lanes_greater(decltype(V{} < V{}) & out, const V& a, const V& b) {            \
    out = a > b;                                                                                   \
  }                                                                                                \
  inline TARGET void lanes_greater_equal(decltype(V{} < V{}) & out, const V& a, const V& b) {      \
    out = a >= b;                                                                                  \
  }                                                                                                \
  inline TARGET void lanes_clamp_non_negative(V& x) { x = x < V{} ? V{} : x; }
FDEM_LANES_OPS(FDEM_LANES_AVX2, lanes_d4, double)
FDEM_LANES_OPS(FDEM_LANES_AVX2, lanes_f8, float)
FDEM_LANES_OPS(FDEM_LANES_AVX512, lanes_d8, double)
FDEM_LANES_OPS(FDEM_LANES_AVX512, lanes_f16, float)
#undef FDEM_LANES_OPS

/// AVX2: lane groups of 256 bits.
struct isa_avx2 {
  template <class T> struct vec;
};
template <> struct isa_avx2::vec<double> { using type = lanes_d4; };
template <> struct isa_avx2::vec<float> { using type = lanes_f8; };

/// AVX-512: lane groups of 512 bits.
struct isa_avx512 {
  template <class T> struct vec;
};
template <> struct isa_avx512::vec<double> { using type = lanes_d8; };
template <> struct isa_avx512::vec<float> { using type = lanes_f16; };

} // namespace detail
#endif

} // namespace fdem
