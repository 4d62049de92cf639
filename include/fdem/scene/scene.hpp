// General scenes: any cross-section (benched or irregular, convex or not), 1-8 joint sets given as
// dip / dip direction / spacing / offset with their own materials and persistence, boundary
// conditions by side, an excavation plan, and the solver a scene asks for. A scene file (TOML,
// fdem/io/scene_file.hpp) parses into this plain description; the paper's slopes are presets of
// it (fdem/scene/presets.hpp). Data and validation only: building the model is
// fdem/scene/build.hpp.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/geometry/polygon.hpp"
#include "fdem/integrate/initial_state.hpp"
#include "fdem/integrate/relax.hpp"
#include "fdem/reinforcement/element.hpp"
#include "fdem/reinforcement/pattern.hpp"
#include "fdem/rockmass/joint_set.hpp"
#include "fdem/rockmass/material.hpp"
#include "fdem/rockmass/persistence.hpp"
#include "fdem/scene/option_values.hpp"
#include "fdem/scene/slope_geometry.hpp"

#include <Eigen/Core>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace fdem {

/// One joint set of a scene. Angles in radians in the docs/MODEL.md frame (dip direction: azimuth
/// of steepest descent from +x toward +y; dip from the horizontal).
struct scene_joint_set {
  std::string name = "set";
  double dip = 0.0;           ///< [rad], [0, pi/2]
  double dip_direction = 0.0; ///< [rad]
  double spacing = 2.0;       ///< [m]
  double offset = NAN;        ///< [m] n . p of one plane; NaN = a plane through scene::reference
  joint_material material = paper_joint();
  persistence_spec persistence{};
};

/// What holds a side of the domain's bounding box. `fixed`: every DOF of a block touching (or,
/// for whole lattice cells, resting on) the side; `roller`: the displacement normal to the side;
/// `free`: nothing.
enum class boundary_kind { free, fixed, roller };

struct boundary_spec {
  boundary_kind bottom = boundary_kind::fixed; ///< z = z_min
  boundary_kind back = boundary_kind::fixed;   ///< y = y_max
  boundary_kind front = boundary_kind::free;   ///< y = y_min (the slope face side)
  boundary_kind sides = boundary_kind::roller; ///< x = 0 and x = length_x (3D only)
};

/// 3D or plane strain: `automatic` takes plane strain when the scene is uniform along x (every
/// set normal to x or containing the x axis), 3D otherwise.
enum class dimension_choice { automatic, plane_strain, three_d };

/// The excavation plan. Vertical columns (Fig. 5a) advance a vertical face from the toe, the
/// floor at the toe level, the depth being the face's height; horizontal layers (Fig. 5b) lower
/// the floor from the top in front of the face of `final_depth`; `polygons` removes, at stage k,
/// the blocks whose centroid lies in any of polygons 0..k (depth label `stage_depths[k]`).
struct excavation_spec {
  enum kind_type { none, vertical_columns, horizontal_layers, polygons };
  kind_type kind = vertical_columns;
  double step = 1.0;        ///< [m] depth between stages (columns, layers)
  double max_depth = 0.0;   ///< [m] deepest stage; 0 = as deep as the procedure goes
  double final_depth = 0.0; ///< [m] horizontal layers: the depth whose face position is used
  std::vector<geometry::polygon> stage_polygons; ///< polygons: (y, z), counter-clockwise
  std::vector<double> stage_depths;              ///< polygons: depth label of each stage [m]
};

/// The contact law, damping and lump rule a scene asks for; the runner maps them onto a fixed
/// set of compiled combinations and says which it runs.
struct solver_spec {
  enum law_type { mohr_coulomb, elastic };
  enum damping_type { local, kinetic, viscous, none, adaptive };
  enum lump_type { corner, gauss, centre };
  law_type law = mohr_coulomb;
  damping_type damping = local;
  /// local: Cundall's alpha; viscous: [1/s]; adaptive: the fraction of critical damping of the
  /// estimated lowest mode (adaptive_damping::ratio)
  double damping_coefficient = 0.8;
  lump_type lump_rule = corner;
  bool density_scaling = true; ///< clipped slivers scaled to the median block's time step
  initial_state start{};       ///< how the unexcavated scene (depth 0) reaches equilibrium
  relax_options relax = [] {
    relax_options r;
    r.energy_window_steps = 1000; // what every slope example uses (docs/REPRODUCTION.md)
    return r;
  }();
};

/// The critical-depth search (fdem::critical_depth_options in scene terms).
struct search_spec {
  double step = 1.0;       ///< [m] coarse stage step
  double resolution = 1.0; ///< [m] final bracket width
  bool march = true;       ///< refine by marching at the resolution (else bisect)
  int march_back = 3;      ///< coarse stable stages to back off before marching
  /// A stage whose moving blocks measure less than this in all [m^3; plane strain: m^3 per metre
  /// of x, the blocks' area] is not a failure of the slope: the loose blocks are taken out and
  /// the stage relaxes on (stage_record::ignored). 0: every failure counts.
  double min_failure_volume = 0.0;
};

/// One kind of reinforcement element of a scene (a `[[bolts]]` table, plane strain): its
/// properties, placed once at `head` (when `placed`) and in rows down faces by its patterns.
struct scene_bolt {
  reinforcement_element<plane_strain> element; ///< with head and direction when `placed`
  bool placed = false;
  std::vector<reinforcement_pattern> patterns; ///< each with a copy of `element`
};

/// A whole scene.
struct scene {
  std::string name = "scene";
  geometry::polygon section; ///< (y, z), counter-clockwise; convex or not
  double length_x = 50.0;    ///< [m] extent along x (3D)
  std::vector<scene_joint_set> sets;
  /// Rock bridges of non-persistent sets, and the construction cuts that split a non-convex
  /// section into convex pieces, are contacts of this material.
  joint_material intact_rock = paper_intact_rock();
  /// Where the planes of a set with a NaN offset pass; NaN components = the toe (the section's
  /// front vertex at the lowest ground level of the slope face) in (x, y, z).
  Eigen::Vector3d reference{0.0, NAN, NAN};
  double unit_weight = 26.46e3; ///< gamma [N/m^3]
  double gravity = 9.81;        ///< [m/s^2]
  bool clip = true;             ///< clip boundary cells to the section (else keep by centroid)
  double min_fraction = 0.05;   ///< clipped pieces below this fraction of a cell are dropped
  dimension_choice dimension = dimension_choice::automatic;
  boundary_spec boundaries{};
  excavation_spec excavation{};
  solver_spec solver{};
  search_spec search{};
  /// Rock bolts, cables and anchors (plane strain), installed at their stages.
  std::vector<scene_bolt> bolts;
  /// Set by the paper presets: the Fig. 2 / Fig. 10 geometry the scene came from, so that the
  /// excavation regions and the LEM are computed exactly as the paper examples compute them.
  std::optional<slope_geometry> slope;
  /// The options beyond this description (water, earthquake, loads, bolts), by option name.
  option_values options;
};

} // namespace fdem
