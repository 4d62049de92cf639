// A reinforcement element: a straight rock bolt, cable or anchor from a head point along a
// direction, fully grouted or end-anchored (a free length, then a bonded length), with its axial
// and shear stiffness and capacity, a pretension and the stage it is installed at.
#pragma once

#include "fdem/blocks/space.hpp"
#include "fdem/detail/require.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <sstream>
#include <string>

namespace fdem {

namespace detail {
/// A number as a message shows it (6 significant digits, no trailing zeros).
inline std::string format_number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
} // namespace detail

/// What an element does past its capacity: hold it (perfectly plastic) or break and carry
/// nothing from then on.
enum class reinforcement_failure { yield, rupture };

/// A straight element. Forces and stiffnesses are per element (one bolt); in plane strain a
/// row of bolts at `spacing` along x acts per metre as one element divided by the spacing.
template <class Space> struct reinforcement_element {
  static constexpr int D = Space::dim;
  using vec = Eigen::Matrix<double, D, 1>;

  std::string name;       ///< names the element in messages and reports
  vec head = vec::Zero(); ///< head (plate) point on the rock surface [m] ((y, z) in plane strain)
  vec direction = vec::Zero(); ///< into the rock (normalised on use)
  double length = 0;           ///< [m]
  /// Grouted length at the far end [m]; equal to `length` for a fully grouted bolt, less for an
  /// end-anchored one (the free length, length - bonded_length, is a tendon from the head
  /// plate to the start of the bond, carrying tension only).
  double bonded_length = 0;
  double spacing = 1; ///< [m] between elements of a row along x (plane strain; 1 in 3D)
  /// Axial stiffness [N/m]: the force per metre of opening along the element at a joint it
  /// crosses in its bonded length, and the tendon's stiffness over its free length.
  double axial_stiffness = 0;
  double axial_capacity = 0;  ///< [N] axial (tensile and compressive) capacity
  double shear_stiffness = 0; ///< [N/m] the force per metre of slip across a joint (bond only)
  double shear_capacity = 0;  ///< [N] dowel capacity at a joint crossing
  double pretension = 0;      ///< [N] locked in the tendon at installation (end-anchored only)
  /// Installed once this stage's excavation is made (0: before the first relaxation); carries
  /// nothing from before: its forces start from the pretension.
  int install_stage = 0;
  reinforcement_failure failure = reinforcement_failure::yield;

  double free_length() const { return length - bonded_length; }

  /// Refuses bad parameters, naming the element and the key.
  void validate() const {
    const std::string who = " (element " + (name.empty() ? std::string("unnamed") : name) + ")";
    auto positive = [&](const char* key, double v) {
      detail::require(std::isfinite(v) && v > 0, key, v, ("must be finite and > 0" + who).c_str());
    };
    detail::require(head.allFinite(), "reinforcement head [m]", head.transpose(),
                    ("must be finite" + who).c_str());
    detail::require(direction.allFinite() && direction.norm() > 0, "reinforcement direction",
                    direction.transpose(), ("must be finite and nonzero" + who).c_str());
    positive("reinforcement length [m]", length);
    positive("reinforcement bonded_length [m]", bonded_length);
    detail::require(
        bonded_length <= length, "reinforcement bonded_length [m]", bonded_length,
        ("must not exceed the length, " + detail::format_number(length) + " m" + who).c_str());
    positive("reinforcement spacing [m]", spacing);
    positive("reinforcement axial_stiffness [N/m]", axial_stiffness);
    positive("reinforcement axial_capacity [N]", axial_capacity);
    positive("reinforcement shear_stiffness [N/m]", shear_stiffness);
    positive("reinforcement shear_capacity [N]", shear_capacity);
    detail::require(std::isfinite(pretension) && pretension >= 0, "reinforcement pretension [N]",
                    pretension, ("must be finite and >= 0" + who).c_str());
    detail::require(pretension <= axial_capacity, "reinforcement pretension [N]", pretension,
                    ("must not exceed the axial_capacity, " +
                     detail::format_number(axial_capacity) + " N" + who)
                        .c_str());
    detail::require(pretension == 0 || free_length() > 0, "reinforcement pretension [N]",
                    pretension,
                    ("needs a free length (bonded_length < length): a fully grouted bolt is not "
                     "tensioned" +
                     who)
                        .c_str());
    detail::require(install_stage >= 0, "reinforcement install_stage", install_stage,
                    ("must be >= 0" + who).c_str());
  }
};

/// The unit vector `plunge` below the horizontal, pointing to +y (`toward_plus_y`) or -y, in
/// the plane-strain section.
inline Eigen::Vector2d plunging_direction(double plunge, bool toward_plus_y) {
  return {toward_plus_y ? std::cos(plunge) : -std::cos(plunge), -std::sin(plunge)};
}

} // namespace fdem
