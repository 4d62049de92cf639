// SIMD lanes for the contact kernel: the instruction sets it can use, the widest one this CPU
// has (chosen at run time, so the default build runs AVX2 / AVX-512 code where the CPU has it),
// and per instruction set the vector types, gathers and comparisons. Compiler builtins only (GCC
// vector extensions under target attributes): no extra dependency, nothing to enable.
#pragma once

#include "fdem/detail/require.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>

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
/// AVX-512 F+DQ+VL+BW (8 / 16), the widest this CPU has (`best`), or `automatic`: the one
/// measured fastest for the model (see simd_isa_for_model; the environment variable FDEM_SIMD
/// overrides it without a rebuild). All give bitwise the same results.
enum class simd_isa { scalar, avx2, avx512, best, automatic };

inline const char* to_string(simd_isa isa) {
  switch (isa) {
  case simd_isa::scalar:
    return "scalar";
  case simd_isa::avx2:
    return "avx2";
  case simd_isa::avx512:
    return "avx512";
  case simd_isa::best:
    return "best";
  default:
    return "automatic";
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
  return isa == simd_isa::scalar || isa == simd_isa::best || isa == simd_isa::automatic;
#endif
}

/// The instruction set `want` stands for: `best` is the widest available; an unavailable one
/// is refused with its name.
inline simd_isa resolve_simd_isa(simd_isa want) {
  if (want == simd_isa::automatic) want = simd_isa::best; // without a model: the widest
  if (want == simd_isa::best) {
    if (simd_isa_available(simd_isa::avx512)) return simd_isa::avx512;
    if (simd_isa_available(simd_isa::avx2)) return simd_isa::avx2;
    return simd_isa::scalar;
  }
  detail::require(simd_isa_available(want), "simd instruction set", to_string(want),
                  "is not supported by this CPU or build (use best or scalar)");
  return want;
}

/// What `automatic` picks for a model of `Space`: AVX2 lanes in 3D where the CPU has AVX2,
/// scalar in plane strain and without AVX2. Measured (docs/PERFORMANCE.md, "SIMD lanes"): the
/// plane-strain slope of Table 1 (2,525 blocks, 1 thread) took 25.1 s scalar, 26.1 s AVX2 and
/// 31.5 s AVX-512 (a plane-strain contact has two points: too little arithmetic for the lanes'
/// gathers); the 3D step, 1k-64k blocks, AVX2 5-8 % faster than scalar; AVX-512 slower than
/// scalar on both machines measured (Intel Xeon, AMD Zen 5), so it is never picked unasked.
template <class Space> simd_isa simd_isa_for_model() {
  if constexpr (Space::dim == 2) return simd_isa::scalar;
  return simd_isa_available(simd_isa::avx2) ? simd_isa::avx2 : simd_isa::scalar;
}

/// FDEM_SIMD from the environment (scalar, avx2, avx512, best, automatic), or automatic when
/// unset or empty; any other value is refused, naming the variable, the value and the choices.
inline simd_isa simd_isa_from_environment() {
  const char* e = std::getenv("FDEM_SIMD");
  if (e == nullptr || *e == '\0') return simd_isa::automatic;
  for (auto isa :
       {simd_isa::scalar, simd_isa::avx2, simd_isa::avx512, simd_isa::best, simd_isa::automatic})
    if (std::strcmp(e, to_string(isa)) == 0) return isa;
  detail::require(false, "environment variable FDEM_SIMD", e,
                  "is not one of scalar, avx2, avx512, best, automatic");
  return simd_isa::automatic;
}

/// The instruction set a model of `Space` runs for `want`: `automatic` is FDEM_SIMD's choice
/// when set, else simd_isa_for_model; the others as resolve_simd_isa.
template <class Space> simd_isa resolve_simd_isa_for(simd_isa want) {
  if (want == simd_isa::automatic) {
    const simd_isa env = simd_isa_from_environment();
    return env != simd_isa::automatic ? resolve_simd_isa(env) : simd_isa_for_model<Space>();
  }
  return resolve_simd_isa(want);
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
