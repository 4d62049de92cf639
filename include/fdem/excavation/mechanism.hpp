// What failed at a stage, read off the model at the stage's end: the moving blocks (each with its
// measure, centroid and displacement in the stage), the moving mass's measure, centroid and
// bounds, and the slipping lump points counted by the material (joint set) they slip on.
#pragma once

#include "fdem/integrate/relax.hpp"
#include "fdem/model/model.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

namespace fdem {

/// One moving block of a mechanism.
struct mechanism_block {
  int block = -1;
  double measure = 0.0;      ///< area per metre (plane strain) or volume [m^2 or m^3]
  Eigen::Vector3d centroid;  ///< (x, y, z) at the stage's end [m]; x NaN in plane strain
  double displacement = 0.0; ///< in the stage [m]
};

/// Slipping lump points on one material (material k < number of sets: joint set k).
struct mechanism_slip {
  int material = -1;
  int points = 0;
};

/// The mechanism of a stage that did not stand (empty for a stable one).
struct failure_mechanism {
  std::vector<mechanism_block> blocks;
  double measure = 0.0;                                 ///< sum of the blocks' measures
  Eigen::Vector3d centroid{NAN, NAN, NAN};              ///< of the moving mass (measure-weighted)
  Eigen::Vector3d lo{NAN, NAN, NAN}, hi{NAN, NAN, NAN}; ///< bounds of the moving blocks' centroids
  int slipping_points = 0;
  std::vector<mechanism_slip> slips; ///< by material, in material order
  bool empty() const { return blocks.empty() && slipping_points == 0; }
};

/// The mechanism of relaxation `r` on `m` at its end state: r.moving_blocks and
/// r.slipping_points with what the model says of them.
template <class Space, class T>
failure_mechanism mechanism_of(const model<Space, T>& m, const relax_result& r) {
  failure_mechanism out;
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  for (const int b : r.moving_blocks) {
    mechanism_block e;
    e.block = b;
    e.measure = m.measure(b);
    const auto c = m.centroid(b);
    if constexpr (Space::dim == 2)
      e.centroid = {NAN, static_cast<double>(c(0)), static_cast<double>(c(1))};
    else
      e.centroid = {static_cast<double>(c(0)), static_cast<double>(c(1)),
                    static_cast<double>(c(2))};
    e.displacement = static_cast<double>(m.stage_displacement(b).norm());
    out.measure += e.measure;
    weighted += e.measure * e.centroid;
    if (out.blocks.empty()) {
      out.lo = out.hi = e.centroid;
    } else {
      out.lo = out.lo.cwiseMin(e.centroid);
      out.hi = out.hi.cwiseMax(e.centroid);
    }
    out.blocks.push_back(e);
  }
  if (out.measure > 0) out.centroid = weighted / out.measure;
  if constexpr (Space::dim == 2) out.lo.x() = out.hi.x() = out.centroid.x() = NAN; // no x
  std::map<int, int> by_material;
  for (const auto& p : r.slipping_points)
    ++by_material[m.contact_material(p.contact)];
  for (const auto& [mat, n] : by_material)
    out.slips.push_back({mat, n});
  out.slipping_points = static_cast<int>(r.slipping_points.size());
  return out;
}

} // namespace fdem
