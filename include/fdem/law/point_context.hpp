// What a contact law may know about a lump point beyond its motion: its position and the field
// values there (the pore pressure). A law asks for it through a trait; the stock laws do not, so
// the kernel builds no context for them and keeps their SIMD lanes.
#pragma once

#include <type_traits>

namespace fdem {

/// The context of one lump point, handed to a law (and to its slots) that asks for it.
template <class T, int D> struct lump_point_context {
  T position[D];   ///< world position (initial geometry: (y, z) in plane strain, (x, y, z) in 3D)
  T pore_pressure; ///< [Pa] set by an effect (joint_water); 0 where none is set
};

/// A slot or law says `static constexpr bool needs_context = true` to be called with a
/// lump_point_context as its last argument; everything else is called without one.
template <class S, class = void> struct needs_point_context : std::false_type {};
template <class S>
struct needs_point_context<S, std::void_t<decltype(S::needs_context)>>
    : std::bool_constant<S::needs_context> {};

/// A slot or law says `static constexpr bool lanes = true` when its operations are exactly those
/// of the stock slots that the kernel's fast path (and SIMD lanes) evaluates: linear_normal,
/// incremental_shear, elastic or mohr_coulomb, no_contact_damping or contact_dashpot. A slot
/// derived from a stock one inherits the flag: one that changes the operations must set it false.
template <class S, class = void> struct runs_in_lanes : std::false_type {};
template <class S>
struct runs_in_lanes<S, std::void_t<decltype(S::lanes)>> : std::bool_constant<S::lanes> {};

} // namespace fdem
