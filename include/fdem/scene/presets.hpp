// The paper's scenes as presets of fdem::scene, with the DEM settings every paper example uses
// (docs/REPRODUCTION.md), and the shipped example scenes beyond the paper (a benched slope with
// four joint sets in 3D, a 3D wedge). A preset run through fdem::critical_depth(scene) gives the
// examples' Ds: the model is the one make_slope_model builds and the search the one the examples
// run.
#pragma once

#include "fdem/lem/plane_failure.hpp"
#include "fdem/rockmass/material.hpp"
#include "fdem/scene/scene.hpp"
#include "fdem/scene/slope.hpp"

#include <cmath>
#include <string>

namespace fdem::presets {

/// The unit weight of Sect. 4.1 [N/m^3].
constexpr double unit_weight = 26.46e3;

/// How the slope examples build and search their models: boundary cells clipped to the section
/// (smooth natural face, crest and bottom: the sliding plane meets the face where the LEM's
/// does), the clipped slivers density-scaled to the median block's time step, and the
/// critical-depth search (coarse step, resolution, march).
struct dem_settings {
  bool clip = true;
  bool density_scaling = true;
  double step = 4.0;       ///< coarse depth step of the critical-depth search [m]
  double resolution = 1.0; ///< final bracket width [m]
  /// Refine by marching at the resolution from `march_back` coarse stages before the last
  /// stable one (finds the failure windows a coarse step jumps over; see docs/REPRODUCTION.md),
  /// or bisect. Three stages back (12 m) the slope is still elastic, so the march retraces the
  /// progressive excavation's path where slip begins.
  bool march = true;
  int march_back = 3;
  double spacing = 2.0; ///< joint spacing of every set [m] (the paper's 2 m)
  /// Shift of the set-1 planes normal to themselves, as a fraction of the spacing, from the
  /// default position (a plane through the toe): where the planes cross the cut's floor.
  double set1_shift = 0.0;
  /// How the unexcavated slope reaches equilibrium (docs/MODEL_CHOICES.md).
  initial_state start{};
  /// Steps per window of the energy failure criterion (relax_options::energy_window_steps, whose
  /// library default is 2000): a stage fails when the kinetic energy rises over 4 windows while
  /// the ratio stays above 1e-2. With 1000 a sliding wedge is called failed after 5000 steps
  /// instead of 10000: 5-10 % of the steps of a Fig. 13 or Figs. 7-12 depth. Measured against
  /// 2000: the same critical depths, brackets and stage counts for all of Table 1, Fig. 13 and
  /// the 54 points of Figs. 7-12 (docs/REPRODUCTION.md).
  long energy_window_steps = 1000;
  /// Adaptive dynamic relaxation (fdem/damping/adaptive_damping.hpp: viscous damping at twice a
  /// Rayleigh-quotient estimate of the lowest frequency) instead of local damping 0.8. A knob:
  /// fewer steps per stable stage, but not every critical depth the same (docs/PERFORMANCE.md).
  bool adaptive_damping = false;
};

/// The paper's joint (Sect. 4.1: phi 30 deg, sigma_t 0.6 MPa; docs/MODEL.md stiffnesses) with the
/// given cohesion [MPa], friction angle [deg] and tensile strength [MPa].
inline joint_material joint(double c_mpa, double phi_deg = 30, double sigma_t_mpa = 0.6) {
  joint_material j = paper_joint();
  j.cohesion = c_mpa * 1e6;
  j.friction_angle = deg(phi_deg);
  j.tensile_strength = sigma_t_mpa * 1e6;
  return j;
}

/// A slope at joint inclination theta [deg] whose first `joint_sets` sets (in the order of
/// Sect. 3.1) are `j` and the others the paper's intact rock (the examples' scene()).
inline slope_scene slope(const slope_geometry& g, double theta_deg, const joint_material& j,
                         int joint_sets, const dem_settings& d = {}) {
  slope_scene s;
  s.geometry = g;
  s.theta = deg(theta_deg);
  for (int k = 0; k < 3; ++k)
    s.materials[static_cast<std::size_t>(k)] = k < joint_sets ? j : paper_intact_rock();
  s.unit_weight = unit_weight;
  s.clip = d.clip;
  s.spacing = {d.spacing, d.spacing, d.spacing};
  if (d.set1_shift != 0) s.offsets[0] = s.joint_sets()[0].offset + d.set1_shift * d.spacing;
  return s;
}

/// The scene of a slope with the examples' solver and search settings: vertical columns, the
/// search of `d`, density scaling and the energy window of `d`.
inline scene with_settings(scene s, const dem_settings& d) {
  s.solver.density_scaling = d.density_scaling;
  s.solver.start = d.start;
  s.solver.relax.energy_window_steps = d.energy_window_steps;
  s.search.step = d.step;
  s.search.resolution = d.resolution;
  s.search.march = d.march;
  s.search.march_back = d.march_back;
  s.excavation.kind = excavation_spec::vertical_columns;
  s.excavation.step = d.step;
  return s;
}

/// The Sect. 4.1 case (Figs. 3-6): the Fig. 2 slope at alpha 45 deg, theta 65 deg, set 1 the
/// paper's joint with cohesion `c_mpa`, sets 2 and 3 intact rock.
inline scene sect41(const dem_settings& d = {}, double c_mpa = 0.13) {
  scene s = with_settings(
      to_scene(slope(slope_geometry::paper_fig2(deg(45)), 65, joint(c_mpa), 1, d)), d);
  s.name = "sect41";
  return s;
}

/// The slope at alpha 45 deg that holds Eq. 9's triangular wedge for joint `j` at theta [deg]
/// (slope_geometry::holding_triangle), its first `joint_sets` sets `j`, with the settings `d`.
inline scene holding_triangle_scene(const std::string& name, double theta_deg,
                                    const joint_material& j, int joint_sets,
                                    const dem_settings& d) {
  const double alpha = deg(45);
  const auto eq9 = lem::critical_depth_triangle(alpha, deg(theta_deg),
                                                {j.cohesion, j.friction_angle}, unit_weight);
  detail::require(eq9.exists, (name + " theta [deg]").c_str(), theta_deg,
                  "gives no triangular wedge (Eq. 9)");
  const auto g = slope_geometry::holding_triangle(alpha, deg(theta_deg), eq9.depth);
  scene s = with_settings(to_scene(slope(g, theta_deg, j, joint_sets, d)), d);
  s.name = name + "_theta" + std::to_string(static_cast<int>(std::lround(theta_deg)));
  return s;
}

/// Table 1 at theta [deg]: three sets of joints (c 0.2 MPa, phi 30 deg, sigma_t `tensile_mpa`),
/// alpha 45 deg, on the slope that holds Eq. 9's triangular wedge; stages every `resolution`
/// metres (the table1 example's default: no coarse stages, so no march).
inline scene table1(double theta_deg, double resolution = 1.0, double tensile_mpa = 0.6) {
  dem_settings d;
  d.resolution = resolution;
  d.step = resolution;
  return holding_triangle_scene("table1", theta_deg, joint(0.2, 30, tensile_mpa), 3, d);
}

/// Fig. 13 at theta [deg]: one set of joints (set 1: c `c_mpa`, phi 30 deg), sets 2 and 3 intact
/// rock, on the slope that holds Eq. 9's wedge; the fig13 example's search (coarse 4 m, march
/// back 3 at `resolution`).
inline scene fig13(double theta_deg, double resolution = 0.5, double c_mpa = 0.13) {
  dem_settings d;
  d.resolution = resolution;
  return holding_triangle_scene("fig13", theta_deg, joint(c_mpa), 1, d);
}

/// A joint set from geology's angles in degrees.
inline scene_joint_set joint_set_deg(const std::string& name, double dip_deg,
                                     double dip_direction_deg, double spacing,
                                     const joint_material& m) {
  scene_joint_set j;
  j.name = name;
  j.dip = deg(dip_deg);
  j.dip_direction = deg(dip_direction_deg);
  j.spacing = spacing;
  j.material = m;
  return j;
}

/// The excavation and search of the shipped 3D scenes: vertical columns every 2 m, coarse
/// stages 4 m apart, a 2 m bracket by marching from one coarse stage back; the Sect. 4.1 unit
/// weight.
inline scene with_coarse_search(scene s) {
  s.excavation.kind = excavation_spec::vertical_columns;
  s.excavation.step = 2.0;
  s.search.step = 4.0;
  s.search.resolution = 2.0;
  s.search.march_back = 1;
  s.unit_weight = unit_weight;
  return s;
}

/// A benched cut beyond the paper, in 3D: two 10 m benches at 60 deg faces with a 4 m berm over
/// a 6 m base, 30 m along x, four joint sets: bedding dipping 55 deg out of the face but
/// striking 20 deg off the face (so not uniform along x), a set dipping 70 deg into the slope,
/// a steep cross joint striking across the face and a flat set with 60 % persistence. Sized to
/// run to a verdict on 2 cores in about a minute (docs/MODEL_CHOICES.md: measured).
inline scene benched_four_sets() {
  scene s;
  s.name = "benched_four_sets";
  const double t = std::tan(deg(60));
  // Toe at (0, 6); face 1 up to 16 m, berm 4 m, face 2 up to 26 m, plateau to y = 40.
  const double y1 = 10 / t, y2 = y1 + 4, y3 = y2 + 10 / t;
  s.section = {{0, 0}, {40, 0}, {40, 26}, {y3, 26}, {y2, 16}, {y1, 16}, {0, 6}};
  s.length_x = 30;
  const auto j = joint(0.05, 30, 0.1);
  s.sets = {joint_set_deg("bedding", 55, 250, 3.0, j), joint_set_deg("back", 70, 90, 4.0, j),
            joint_set_deg("cross", 85, 0, 6.0, j), joint_set_deg("flat", 5, 270, 4.0, j)};
  s.sets[3].persistence.fraction = 0.6;
  s.sets[3].persistence.trace_length = 6.0;
  return with_coarse_search(s);
}

/// A 3D wedge beyond the paper: two joint sets dipping 55 deg with dip directions 40 deg either
/// side of the face's (270 deg), so that their intersection line plunges 47 deg toward the face;
/// a flat set of intact rock bounds the blocks below. The natural slope (35 deg, 20 m high)
/// is flatter than the plunge, so no wedge daylights before the excavation; the vertical cut
/// exposes the intersection lines and the wedges slide out of it along them.
inline scene wedge_3d() {
  scene s;
  s.name = "wedge_3d";
  const double run = 20 / std::tan(deg(35));
  s.section = {{0, 0}, {run + 10, 0}, {run + 10, 25}, {run, 25}, {0, 5}};
  s.length_x = 24;
  const auto j = joint(0.03, 30, 0.05);
  s.sets = {joint_set_deg("left", 55, 230, 4.0, j), joint_set_deg("right", 55, 310, 4.0, j),
            joint_set_deg("flat", 0, 270, 5.0, paper_intact_rock())};
  return with_coarse_search(s);
}

} // namespace fdem::presets
