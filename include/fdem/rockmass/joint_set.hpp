// Joint sets: families of parallel planes {dip direction, dip, spacing, offset, material}.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/rockmass/material.hpp"

#include <Eigen/Core>

#include <cmath>
#include <string>

namespace fdem {

/// A family of parallel planes n . p = offset + k spacing. Angles in radians (docs/MODEL.md sect.
/// 1): the dip direction is the azimuth of steepest descent from +x toward +y, the dip is from the
/// horizontal; n = (cos psi sin theta, sin psi sin theta, cos theta) is the upward normal.
struct joint_set {
  double dip_direction = 0.0;
  double dip = 0.0;
  double spacing = 1.0;
  double offset = 0.0;
  joint_material material{};
  std::string name = "set";

  Eigen::Vector3d normal() const {
    return {std::cos(dip_direction) * std::sin(dip), std::sin(dip_direction) * std::sin(dip),
            std::cos(dip)};
  }

  /// The offset that puts one plane of this set through the point `p`: n . p (the other planes
  /// follow every `spacing` from it). Any offset a multiple of the spacing away gives the same
  /// planes; this one is the plane through `p` itself, to rounding.
  double offset_through(const Eigen::Vector3d& p) const { return normal().dot(p); }

  /// Throws invalid_parameter naming the first bad value.
  void validate() const {
    detail::require_finite("joint_set.dip_direction [rad]", dip_direction);
    detail::require(std::isfinite(dip) && dip >= 0 && dip <= 3.14159265358979323846 / 2 + 1e-12,
                    "joint_set.dip [rad]", dip, "must be in [0, pi/2]");
    detail::require_positive("joint_set.spacing [m]", spacing);
    detail::require_finite("joint_set.offset [m]", offset);
    material.validate();
  }
};

} // namespace fdem
