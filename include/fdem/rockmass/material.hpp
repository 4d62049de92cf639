// Joint and intact-rock materials: stiffness per unit area and Mohr-Coulomb strength.
#pragma once

#include "fdem/detail/require.hpp"

#include <cmath>
#include <string>

namespace fdem {

/// Interface properties of a joint set (or of intact rock treated as a bonded interface).
/// SI units: kn, ks in Pa/m; cohesion and tensile strength in Pa; friction angle in radians.
struct joint_material {
  double normal_stiffness = 10e9;             ///< kn [Pa/m] (docs/MODEL.md default for joints)
  double shear_stiffness = 4e9;               ///< ks [Pa/m]
  double friction_angle = 0.5235987755982988; ///< phi [rad], 30 deg
  double cohesion = 0.13e6;                   ///< c [Pa]
  double tensile_strength = 0.6e6;            ///< sigma_t [Pa]
  std::string name = "joint";

  /// Throws invalid_parameter naming the first bad value.
  void validate() const {
    detail::require_positive("joint_material.normal_stiffness", normal_stiffness);
    detail::require_positive("joint_material.shear_stiffness", shear_stiffness);
    detail::require(std::isfinite(friction_angle) && friction_angle >= 0 &&
                        friction_angle < 1.5707963267948966,
                    "joint_material.friction_angle [rad]", friction_angle,
                    "must be in [0, pi/2): a friction angle of 90 deg or more has no meaning");
    detail::require_non_negative("joint_material.cohesion", cohesion);
    detail::require_non_negative("joint_material.tensile_strength", tensile_strength);
  }
};

/// The paper's Sect. 4.1 joint: phi 30 deg, c 0.13 MPa, sigma_t 0.6 MPa, kn 10 GPa/m, ks 4 GPa/m.
inline joint_material paper_joint() { return joint_material{}; }

/// The paper's intact rock as a bonded interface: phi 50 deg, c 0.6 MPa, sigma_t 0.6 MPa,
/// kn 50 GPa/m, ks 20 GPa/m (stiffnesses: docs/MODEL.md defaults).
inline joint_material paper_intact_rock() {
  return joint_material{50e9, 20e9, 50.0 * 3.14159265358979323846 / 180.0, 0.6e6, 0.6e6, "intact"};
}

/// Degrees to radians.
constexpr double deg(double degrees) { return degrees * 3.14159265358979323846 / 180.0; }

} // namespace fdem
