// Per-lump-point state flags shared by contact laws and reports.
#pragma once

#include <cstdint>

namespace fdem {

/// Bits of a lump point's state.
enum point_flag : std::uint8_t {
  point_broken = 1,   ///< bond lost (tension cut-off, or a slip under the drop policy)
  point_slipping = 2, ///< at the Coulomb limit this step (a "slip point", Figs. 4 and 6)
};

/// Joint properties in the form the contact law uses each step.
template <class T> struct material_coeffs { T kn, ks, tan_phi, cohesion, tensile; };

} // namespace fdem
