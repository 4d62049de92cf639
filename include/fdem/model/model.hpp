// The block model: rigid blocks with their mass properties, contacts with lump points, boundary
// conditions (gravity, supports, external loads from effects) and the dynamic state. Hot data are
// laid out for the contact loop: block state packed per block (AoS), contact data one array per
// field (SoA), contact-major within a field.
#pragma once

#include "fdem/blocks/block_shape.hpp"
#include "fdem/blocks/space.hpp"
#include "fdem/contact/detect.hpp"
#include "fdem/contact/lump_rule.hpp"
#include "fdem/contact/patch.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/law/point_state.hpp"
#include "fdem/reinforcement/crossings.hpp"
#include "fdem/reinforcement/element.hpp"
#include "fdem/reinforcement/link_kernel.hpp"
#include "fdem/reinforcement/links.hpp"
#include "fdem/rockmass/generate.hpp"
#include "fdem/rockmass/material.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace fdem {

/// A lump point, named by its contact and its index on the patch.
struct point_ref {
  int contact;
  int point;
};

/// Everything that changes during a run; `model::save` / `model::restore` copy it whole so that
/// a stage can be rerun from its start.
template <class Space, class T> struct model_state;

template <class Space, class T = double> class model {
public:
  static constexpr int D = Space::dim, R = Space::rot, P = Space::points, NS = Space::shear,
                       NI = Space::inertia;
  using space = Space;
  using scalar = T;
  using vec = Eigen::Matrix<double, D, 1>;
  using shape_type = block_shape<Space>;

  /// Per-block kinematic state read by the contact loop; `c` is the (constant) centroid.
  struct kinematics {
    T u[D], th[R], v[D], w[R], c[D];
  };
  /// Per-block constants read by the integrator (dynamic masses may be density-scaled).
  struct constants {
    T inv_mass[D];     ///< inverse dynamic mass per translational DOF, 0 if fixed
    T inv_inertia[NI]; ///< inverse dynamic inertia over the free rotations
    T weight[D];       ///< gravity force on the real mass
    T mass;            ///< dynamic mass
    T inertia[NI];     ///< dynamic inertia tensor
  };

  /// Builds the model: mass properties from the shapes, contacts detected once on this geometry
  /// with lump points placed by `rule`; `materials[tag]` is the material of joint set `tag`
  /// (contacts between faces with no tag use the last material).
  template <class Rule = corner_rule>
  model(std::vector<shape_type> shapes, std::vector<joint_material> materials, double density,
        const Rule& rule = Rule{}, const detection_options& detection = {})
      : shapes_(std::move(shapes)) {
    detail::require_positive("density [kg/m^3]", density);
    detail::require(!shapes_.empty(), "number of blocks", shapes_.size(),
                    "the model has no blocks (an empty domain?)");
    detail::require(!materials.empty(), "number of materials", materials.size(),
                    "give at least one joint material");
    for (std::size_t k = 0; k < materials.size(); ++k) {
      try {
        materials[k].validate();
      } catch (const invalid_parameter& e) {
        throw invalid_parameter(std::string(e.what()) + " (material " + std::to_string(k) + ")");
      }
      materials_.push_back(coeffs_of(materials[k]));
    }
    material_defs_ = std::move(materials);
    check_shapes();
    init_blocks(density);
    detection_ = detection;
    init_contacts(detect_contacts(shapes_, detection), rule);
    set_gravity(Eigen::Vector3d(0, 0, -9.81));
    rebuild_lists();
  }

  /// Builds the model from generated blocks, each joint set's material at its index.
  template <class Rule = corner_rule>
  model(const rock_mass<Space>& rm, double density, const Rule& rule = Rule{},
        const detection_options& detection = {})
      : model(rm.blocks, materials_of(rm), density, rule, detection) {}

  // --- sizes and geometry
  int num_blocks() const { return static_cast<int>(shapes_.size()); }
  int num_contacts() const { return static_cast<int>(ci_.size()); }
  int num_active_contacts() const { return static_cast<int>(active_contacts_.size()); }
  int num_free_blocks() const { return static_cast<int>(free_blocks_.size()); }
  const shape_type& shape(int b) const { return shapes_[idx(b)]; }
  vec centroid(int b) const { return vec_of(kin_[idx(b)].c); }
  double measure(int b) const { return measure_[idx(b)]; } ///< area (per metre) or volume
  double real_mass(int b) const { return real_mass_[idx(b)]; }
  /// Smallest dimension of a block (its bounding box's smallest side).
  double min_dimension(int b) const { return min_dim_[idx(b)]; }
  const std::vector<joint_material>& materials() const { return material_defs_; }
  /// Replaces material k (its definition and the contact loop's coefficients) in every contact
  /// of that material, as strength reduction needs; a new stiffness also renews the blocks'
  /// frequency bounds (the time-step limit). Contact states (slip, broken bonds) are kept.
  void set_material(int k, const joint_material& m) {
    detail::require(k >= 0 && k < static_cast<int>(material_defs_.size()), "material index", k,
                    "is out of range");
    try {
      m.validate();
    } catch (const invalid_parameter& e) {
      throw invalid_parameter(std::string(e.what()) + " (material " + std::to_string(k) + ")");
    }
    auto& old = material_defs_[idx(k)];
    const bool stiffness_changed =
        old.normal_stiffness != m.normal_stiffness || old.shear_stiffness != m.shear_stiffness;
    old = m;
    materials_[idx(k)] = coeffs_of(m);
    if (stiffness_changed) compute_omega_bounds();
  }

  // --- contacts (read-only views for reports)
  int contact_block_i(int c) const { return ci_[idx(c)]; }
  int contact_block_j(int c) const { return cj_[idx(c)]; }
  int contact_material(int c) const { return cmat_[idx(c)]; }
  vec contact_normal(int c) const { return vec_at(normal_, c); }
  vec contact_centroid(int c) const { return vec_at(p0_, c); }
  /// World position of lump point k of contact c (initial geometry).
  vec point_position(int c, int k) const {
    vec p = contact_centroid(c);
    const vec n = contact_normal(c);
    const std::size_t q = idx(c) * P + idx(k);
    if constexpr (D == 2) {
      p += static_cast<double>(off_a_[q]) * vec(n.y(), -n.x());
    } else {
      const Eigen::Vector3d t1 = vec_at(tangent_, c);
      p += static_cast<double>(off_a_[q]) * t1 + static_cast<double>(off_b_[q]) * n.cross(t1);
    }
    return p;
  }
  double point_area(int c, int k) const { return static_cast<double>(area_[idx(c) * P + idx(k)]); }
  std::uint8_t point_flags(int c, int k) const { return flags_[idx(c) * P + idx(k)]; }
  /// First in-plane tangent of contact c (3D; the second is normal x tangent).
  Eigen::Vector3d contact_tangent(int c) const {
    static_assert(D == 3, "plane strain contacts have one tangent, (n_z, -n_y)");
    return vec_at(tangent_, c);
  }
  /// Stored shear force component q [N, or N/m in plane strain] of lump point k of contact c on
  /// block j, along the patch tangent q (plane strain: (n_z, -n_y); 3D: tangent, normal x tangent).
  double point_shear_force(int c, int k, int q = 0) const {
    return static_cast<double>(fs_[(idx(c) * P + idx(k)) * NS + idx(q)]);
  }
  bool contact_active(int c) const {
    return active_[idx(ci_[idx(c)])] && active_[idx(cj_[idx(c)])];
  }

  // --- boundary conditions
  /// Gravity vector (m/s^2) in (x, y, z); plane strain uses (y, z) and needs g_x = 0.
  void set_gravity(const Eigen::Vector3d& g) {
    for (int d = 0; d < 3; ++d)
      detail::require_finite("gravity component", g(d));
    if constexpr (D == 2)
      detail::require(std::abs(g.x()) <= 1e-12 * g.norm(), "gravity x component [m/s^2]", g.x(),
                      "plane strain needs gravity in the y-z plane");
    gravity_ = g;
    update_constants();
  }
  Eigen::Vector3d gravity() const { return gravity_; }
  /// The contact detection options the model was built with (effects that need the patches'
  /// outlines detect them again with these).
  const detection_options& detection() const { return detection_; }

  /// External loads on the blocks besides their weight (effects.hpp computes them: pseudo-static
  /// forces, surcharge, water): per block D forces then R moments about its centroid [N, N m; per
  /// metre in plane strain], num_blocks() * (D + R) values, added to the force sums where the
  /// weight is, in every step until replaced. Part of the saved state. All zeros clears them: a
  /// model without loads steps exactly as one that never had any.
  void set_external_loads(const std::vector<double>& per_block) {
    detail::require(per_block.size() == shapes_.size() * (D + R), "external loads size",
                    per_block.size(), "must be num_blocks * (D + R) (force, then moment)");
    bool any = false;
    for (double v : per_block) {
      detail::require_finite("external load [N, N m]", v);
      any = any || v != 0.0;
    }
    loads_.clear();
    if (any)
      for (double v : per_block)
        loads_.push_back(static_cast<T>(v));
  }
  void clear_external_loads() { loads_.clear(); }
  bool has_external_loads() const { return !loads_.empty(); }
  /// External force on block b (0 without loads).
  vec external_force(int b) const {
    check_block(b);
    vec f = vec::Zero();
    if (!loads_.empty())
      for (int d = 0; d < D; ++d)
        f(d) = static_cast<double>(loads_[idx(b) * (D + R) + idx(d)]);
    return f;
  }
  /// External moment on block b about its centroid (0 without loads).
  Eigen::Matrix<double, R, 1> external_moment(int b) const {
    check_block(b);
    Eigen::Matrix<double, R, 1> m = Eigen::Matrix<double, R, 1>::Zero();
    if (!loads_.empty())
      for (int r = 0; r < R; ++r)
        m(r) = static_cast<double>(loads_[idx(b) * (D + R) + idx(D + r)]);
    return m;
  }

  /// Pore pressure at every lump point [Pa], num_contacts() * P values (contact-major), as the
  /// joint_water effect sets it; a law that needs_context reads it in its lump_point_context. Part
  /// of the saved state; all zeros clears it.
  void set_pore_pressures(const std::vector<double>& per_point) {
    detail::require(per_point.size() == ci_.size() * P, "pore pressures size", per_point.size(),
                    "must be num_contacts * points per contact");
    bool any = false;
    for (double v : per_point) {
      detail::require(std::isfinite(v) && v >= 0, "pore pressure [Pa]", v, "must be finite, >= 0");
      any = any || v != 0.0;
    }
    pore_.clear();
    if (any)
      for (double v : per_point)
        pore_.push_back(static_cast<T>(v));
  }
  void clear_pore_pressures() { pore_.clear(); }
  bool has_pore_pressures() const { return !pore_.empty(); }
  /// Pore pressure at lump point k of contact c [Pa] (0 where none is set).
  double point_pore_pressure(int c, int k) const {
    return pore_.empty() ? 0.0 : static_cast<double>(pore_[idx(c) * P + idx(k)]);
  }
  /// Fixes every DOF of block b.
  void fix(int b) { constrain(b, dof_all); }
  /// Fixes the DOFs in `mask` (bits of fdem::dof) of block b, in addition to those fixed.
  void constrain(int b, unsigned mask) {
    check_block(b);
    fixed_[idx(b)] |= mask;
    update_constants();
    rebuild_lists();
  }
  /// Fixes the DOFs in `mask` of every block in `blocks` (one rebuild for all).
  template <class Range> void constrain_all(const Range& blocks, unsigned mask) {
    for (int b : blocks) {
      check_block(b);
      fixed_[idx(b)] |= mask;
    }
    update_constants();
    rebuild_lists();
  }
  /// Frees every DOF of block b.
  void release(int b) {
    check_block(b);
    fixed_[idx(b)] = 0;
    update_constants();
    rebuild_lists();
  }
  unsigned fixed_dofs(int b) const { return fixed_[idx(b)]; }
  bool is_fixed(int b) const { return (fixed_[idx(b)] & all_dofs()) == all_dofs(); }
  bool is_active(int b) const { return active_[idx(b)] != 0; }

  /// Removes blocks (excavation): they and their contacts drop out of every loop; the model is
  /// not rebuilt and the removal can be undone by restore().
  template <class Range> void remove(const Range& blocks) {
    for (int b : blocks) {
      check_block(b);
      active_[idx(b)] = 0;
    }
    rebuild_lists();
  }
  void remove(int b) { remove(std::vector<int>{b}); }

  // --- state
  vec displacement(int b) const {
    check_block(b);
    return vec_of(kin_[idx(b)].u);
  }
  Eigen::Matrix<double, R, 1> rotation(int b) const {
    check_block(b);
    Eigen::Matrix<double, R, 1> r;
    for (int k = 0; k < R; ++k)
      r(k) = static_cast<double>(kin_[idx(b)].th[k]);
    return r;
  }
  vec velocity(int b) const {
    check_block(b);
    return vec_of(kin_[idx(b)].v);
  }
  Eigen::Matrix<double, R, 1> angular_velocity(int b) const {
    check_block(b);
    Eigen::Matrix<double, R, 1> r;
    for (int k = 0; k < R; ++k)
      r(k) = static_cast<double>(kin_[idx(b)].w[k]);
    return r;
  }
  /// Sets a block's velocity (initial conditions for dynamics tests).
  void set_velocity(int b, const vec& v) {
    check_block(b);
    detail::require(v.allFinite(), "block velocity [m/s]", v.transpose(), "must be finite");
    for (int d = 0; d < D; ++d)
      kin_[idx(b)].v[d] = static_cast<T>(v(d));
  }
  void set_angular_velocity(int b, const Eigen::Matrix<double, R, 1>& w) {
    check_block(b);
    detail::require(w.allFinite(), "block angular velocity [rad/s]", w.transpose(),
                    "must be finite");
    for (int k = 0; k < R; ++k)
      kin_[idx(b)].w[k] = static_cast<T>(w(k));
  }
  /// Displacement of block b since the current stage began.
  vec stage_displacement(int b) const {
    vec d;
    for (int k = 0; k < D; ++k)
      d(k) = static_cast<double>(kin_[idx(b)].u[k]) -
             static_cast<double>(origin_[idx(b) * D + idx(k)]);
    return d;
  }
  /// Starts a stage: displacements are measured from here.
  void begin_stage() {
    for (std::size_t b = 0; b < kin_.size(); ++b)
      for (int k = 0; k < D; ++k)
        origin_[b * D + idx(k)] = kin_[b].u[k];
  }
  double time() const { return time_; }
  long steps() const { return steps_; }

  model_state<Space, T> save() const;
  void restore(const model_state<Space, T>& s);

  /// Lump points at the Coulomb limit in active contacts.
  std::vector<point_ref> slipping_points() const {
    std::vector<point_ref> out;
    for (int c : active_contacts_)
      for (int k = 0; k < P; ++k)
        if (flags_[idx(c) * P + idx(k)] & point_slipping) out.push_back({c, k});
    return out;
  }
  /// Lump points whose bond is broken, in active contacts.
  std::vector<point_ref> broken_points() const {
    std::vector<point_ref> out;
    for (int c : active_contacts_)
      for (int k = 0; k < P; ++k)
        if (flags_[idx(c) * P + idx(k)] & point_broken) out.push_back({c, k});
    return out;
  }

  // --- reinforcement (bolts, cables, anchors): interactions other than face contacts
  using element_type = reinforcement_element<Space>;
  /// Adds an element (validated; installed by install_reinforcement at its stage); its index.
  int add_reinforcement(const element_type& e) {
    e.validate();
    elements_.push_back(e);
    links_.installed.resize(elements_.size(), 0);
    return static_cast<int>(elements_.size()) - 1;
  }
  int num_reinforcement() const { return static_cast<int>(elements_.size()); }
  const element_type& reinforcement(int e) const { return elements_[idx(e)]; }
  bool reinforcement_installed(int e) const {
    return idx(e) < links_.installed.size() && links_.installed[idx(e)];
  }
  /// Installs every element whose install stage is <= `stage` and that is not installed yet:
  /// its links are made from its chords through the active blocks (initial geometry) and start
  /// from its pretension, so it carries nothing from before. All or nothing: an element whose
  /// head is off the rock, that leaves the rock or that crosses no joint is refused, naming it,
  /// and none is installed. Returns the number installed.
  int install_reinforcement(int stage) {
    reinforcement_links<Space, T> next = links_;
    next.installed.resize(elements_.size(), 0);
    int n = 0;
    for (std::size_t e = 0; e < elements_.size(); ++e) {
      const auto& el = elements_[e];
      if (next.installed[e] || el.install_stage > stage) continue;
      const vec a = el.direction.normalized();
      const auto chords =
          chords_along<Space>(shapes_, active_, el.head, a, 1e-9 * std::max(1.0, el.length));
      add_links(next, static_cast<int>(e), el, chords,
                [this](int bi, int bj) { return contact_between(bi, bj); });
      next.installed[e] = 1;
      ++n;
    }
    if (n > 0) {
      links_ = std::move(next);
      compute_omega_bounds();
      rebuild_lists();
    }
    return n;
  }
  /// Scales element e's capacities and pretension by `k` (> 0), and those of its links if it is
  /// installed (a tendon's force with its pretension: the anchor is locked at k times the load),
  /// as a design search trying forces does; forces past the new capacity are capped by the next
  /// step's kernel.
  void scale_reinforcement(int e, double k) {
    detail::require(e >= 0 && e < num_reinforcement(), "reinforcement element index", e,
                    "is out of range");
    detail::require(std::isfinite(k) && k > 0, "reinforcement scale", k, "must be finite and > 0");
    auto& el = elements_[idx(e)];
    el.axial_capacity *= k;
    el.shear_capacity *= k;
    el.pretension *= k;
    for (int l = 0; l < links_.size(); ++l) {
      if (links_.element[idx(l)] != e) continue;
      links_.cap_a[idx(l)] = static_cast<T>(static_cast<double>(links_.cap_a[idx(l)]) * k);
      links_.cap_s[idx(l)] = static_cast<T>(static_cast<double>(links_.cap_s[idx(l)]) * k);
      if (links_.kind[idx(l)] == static_cast<std::uint8_t>(link_kind::tendon))
        for (int d = 0; d < D; ++d)
          links_.force[idx(l) * D + idx(d)] =
              static_cast<T>(static_cast<double>(links_.force[idx(l) * D + idx(d)]) * k);
    }
  }
  /// The active contact between blocks a and b, or -1.
  int contact_between(int a, int b) const {
    for (int c : active_contacts_)
      if ((ci_[idx(c)] == a && cj_[idx(c)] == b) || (ci_[idx(c)] == b && cj_[idx(c)] == a))
        return c;
    return -1;
  }
  /// Links: where installed elements couple two blocks (see reinforcement/links.hpp).
  int num_links() const { return links_.size(); }
  int link_element(int l) const { return links_.element[idx(l)]; }
  int link_block_i(int l) const { return links_.bi[idx(l)]; } ///< the head side
  int link_block_j(int l) const { return links_.bj[idx(l)]; }
  /// The contact of the joint a crossing crosses (-1 for a tendon or where none is found).
  int link_joint(int l) const { return links_.joint[idx(l)]; }
  link_kind link_type(int l) const { return static_cast<link_kind>(links_.kind[idx(l)]); }
  double link_distance(int l) const { return static_cast<double>(links_.t[idx(l)]); }
  /// Where link l acts on its head-side block (a crossing: the crossing point).
  vec link_position(int l) const { return vec_at(links_.pi, l); }
  std::uint8_t link_flags(int l) const { return links_.flags[idx(l)]; }
  /// Force of link l on its head-side block bi [N/m in plane strain; the other block gets its
  /// opposite]; times the element's spacing for one bolt's force.
  vec link_force(int l) const { return vec_at(links_.force, l); }
  /// Axial force of one element at link l [N] (tension > 0).
  double link_axial_force(int l) const {
    return link_force(l).dot(vec_at(links_.axis, l)) *
           elements_[idx(links_.element[idx(l)])].spacing;
  }
  /// Shear force of one element at link l [N] (its magnitude across the element).
  double link_shear_force(int l) const {
    const vec a = vec_at(links_.axis, l), f = link_force(l);
    return (f - f.dot(a) * a).norm() * elements_[idx(links_.element[idx(l)])].spacing;
  }

  // --- time step
  /// Upper bound of omega^2 for block b from its springs (Gershgorin-type bound over the
  /// mass-normalised stiffness, docs/MODEL.md sect. 5): 2 sum k (1/m + (r x e)^T I^-1 (r x e)).
  double omega_squared_bound(int b) const { return omega2_[idx(b)]; }
  /// The stable step f * 2 / omega_max over the free blocks (infinite with no springs).
  double stable_time_step(double factor = 0.8) const {
    detail::require(std::isfinite(factor) && factor > 0 && factor <= 1, "time step factor", factor,
                    "must be in (0, 1]");
    double w2 = 0.0;
    for (int b : free_blocks_)
      w2 = std::max(w2, omega2_[idx(b)] / mass_scale_[idx(b)]);
    return w2 > 0 ? factor * 2.0 / std::sqrt(w2) : HUGE_VAL;
  }
  /// Density scaling: raises the dynamic mass and inertia of each block whose own limit is
  /// below `dt` so that `dt` is stable with `factor`; gravity stays on the real mass, so the
  /// equilibrium is unchanged. Returns the largest scale applied.
  double scale_density_for(double dt, double factor = 0.8) {
    detail::require_positive("density scaling time step [s]", dt);
    detail::require(std::isfinite(factor) && factor > 0 && factor <= 1,
                    "density scaling time step factor", factor, "must be in (0, 1]");
    double worst = 1.0;
    for (std::size_t b = 0; b < shapes_.size(); ++b) {
      const double need = omega2_[b] * dt * dt / (4.0 * factor * factor);
      mass_scale_[b] = std::max(1.0, need);
      worst = std::max(worst, mass_scale_[b]);
    }
    update_constants();
    return worst;
  }
  void clear_density_scaling() {
    std::fill(mass_scale_.begin(), mass_scale_.end(), 1.0);
    update_constants();
  }

  // --- energy
  struct energy_terms {
    /// `gravity`: the potential of gravity and of the external loads (constant forces: -F.u -
    /// M.theta, small rotations as the model's kinematics).
    double kinetic = 0, strain = 0, gravity = 0;
    double total() const { return kinetic + strain + gravity; }
  };
  /// Kinetic energy (dynamic masses), elastic energy stored in the springs and the potential of
  /// gravity and the external loads relative to the initial configuration, over active blocks
  /// and contacts.
  /// During a run the terms are not all of one instant: the kinetic energy is that of the
  /// half-step velocities, the normal springs are at the current displacements, and the shear
  /// springs (stored incrementally) at the displacements of the last force evaluation, one step
  /// earlier. Each offset is O(omega dt) of the energy in motion, and none accumulates; at rest
  /// all three agree.
  energy_terms energy() const {
    energy_terms e;
    for (int b : free_blocks_)
      e.kinetic += kinetic_energy(b);
    for (std::size_t b = 0; b < kin_.size(); ++b)
      if (active_[b])
        for (int d = 0; d < D; ++d)
          e.gravity -= static_cast<double>(cst_[b].weight[d]) * static_cast<double>(kin_[b].u[d]);
    if (!loads_.empty())
      for (std::size_t b = 0; b < kin_.size(); ++b)
        if (active_[b]) {
          const T* l = loads_.data() + b * (D + R);
          for (int d = 0; d < D; ++d)
            e.gravity -= static_cast<double>(l[d]) * static_cast<double>(kin_[b].u[d]);
          for (int r = 0; r < R; ++r)
            e.gravity -= static_cast<double>(l[D + r]) * static_cast<double>(kin_[b].th[r]);
        }
    for (int c : active_contacts_) {
      const auto& m = materials_[idx(cmat_[idx(c)])];
      for (int k = 0; k < P; ++k) {
        const std::size_t q = idx(c) * P + idx(k);
        const double s = static_cast<double>(area_[q]);
        if (s <= 0) continue;
        const double dun = normal_opening(c, k);
        const bool carries = !(flags_[q] & point_broken) || dun <= 0;
        if (carries) e.strain += 0.5 * static_cast<double>(m.kn) * s * dun * dun;
        for (int t = 0; t < NS; ++t) {
          const double f = static_cast<double>(fs_[q * NS + idx(t)]);
          e.strain += 0.5 * f * f / (static_cast<double>(m.ks) * s);
        }
      }
    }
    return e;
  }
  double kinetic_energy(int b) const {
    const auto& k = kin_[idx(b)];
    const auto& c = cst_[idx(b)];
    double e = 0;
    for (int d = 0; d < D; ++d)
      e += 0.5 * static_cast<double>(c.mass) * sq(k.v[d]);
    if constexpr (D == 2) {
      e += 0.5 * static_cast<double>(c.inertia[0]) * sq(k.w[0]);
    } else {
      const Eigen::Matrix3d I = tensor(c.inertia);
      const Eigen::Vector3d w(k.w[0], k.w[1], k.w[2]);
      e += 0.5 * w.dot(I * w);
    }
    return e;
  }
  /// Normal opening at lump point k of contact c from the current state (positive = open).
  double normal_opening(int c, int k) const {
    const vec p = point_position(c, k);
    return (point_displacement(cj_[idx(c)], p) - point_displacement(ci_[idx(c)], p))
        .dot(contact_normal(c));
  }
  /// Displacement of the material point at `p` (initial position) of block b.
  vec point_displacement(int b, const vec& p) const {
    const auto& k = kin_[idx(b)];
    const vec r = p - vec_of(k.c);
    vec u = vec_of(k.u);
    if constexpr (D == 2) {
      u += static_cast<double>(k.th[0]) * vec(-r.y(), r.x());
    } else {
      u += Eigen::Vector3d(k.th[0], k.th[1], k.th[2]).cross(r);
    }
    return u;
  }

  // --- hot arrays, for the stepper and benchmarks (not for scene code)
  struct hot {
    kinematics* kin;
    const constants* cst;
    const std::int32_t *ci, *cj, *cmat;
    const T *normal, *tangent, *p0, *off_a, *off_b, *area;
    T* fs;
    std::uint8_t* flags;
    /// Per contact, from the last step of the last do_steps call (and from contact_forces): the
    /// force on block j (D) and its moment about the patch centroid (R).
    T *out_f, *out_m;
    T* acc; ///< per block: force and moment sums (the stepper's scratch), D + R per block
    /// Per block: external force and moment (D + R), added with the weight; null without loads.
    const T* load;
    /// Per lump point: pore pressure [Pa] for laws that need_context; null where none is set.
    const T* pore;
    const material_coeffs<T>* materials;
    const std::int32_t *active_contacts, *free_blocks, *list_offset, *list_entry;
    /// The sweep: active contacts [own_offset[b], own_offset[b + 1]) are those whose earlier
    /// block is b; reach[b] is the largest block index that blocks 0..b share a contact with.
    const std::int32_t *own_offset, *reach;
    int n_active_contacts, n_free_blocks, n_blocks;
    detail::links_hot<T> links; ///< the reinforcement's links (n_live 0: none to step)
  };
  hot hot_view() {
    hot h;
    h.kin = kin_.data();
    h.cst = cst_.data();
    h.ci = ci_.data();
    h.cj = cj_.data();
    h.cmat = cmat_.data();
    h.normal = normal_.data();
    h.tangent = tangent_.data();
    h.p0 = p0_.data();
    h.off_a = off_a_.data();
    h.off_b = off_b_.data();
    h.area = area_.data();
    h.fs = fs_.data();
    h.flags = flags_.data();
    h.out_f = out_f_.data();
    h.out_m = out_m_.data();
    h.acc = acc_.data();
    h.load = loads_.empty() ? nullptr : loads_.data();
    h.pore = pore_.empty() ? nullptr : pore_.data();
    h.materials = materials_.data();
    h.active_contacts = active_contacts_.data();
    h.free_blocks = free_blocks_.data();
    h.list_offset = list_offset_.data();
    h.list_entry = list_entry_.data();
    h.own_offset = own_offset_.data();
    h.reach = reach_.data();
    h.n_active_contacts = num_active_contacts();
    h.n_free_blocks = num_free_blocks();
    h.n_blocks = num_blocks();
    auto& l = h.links;
    l.bi = links_.bi.data();
    l.bj = links_.bj.data();
    l.kind = links_.kind.data();
    l.pi = links_.pi.data();
    l.pj = links_.pj.data();
    l.axis = links_.axis.data();
    l.ka = links_.ka.data();
    l.ks = links_.ks.data();
    l.cap_a = links_.cap_a.data();
    l.cap_s = links_.cap_s.data();
    l.force = links_.force.data();
    l.moment = link_moment_.data();
    l.flags = links_.flags.data();
    l.live = link_live_.data();
    l.offset = link_offset_.data();
    l.entry = link_entry_.data();
    l.n_live = static_cast<int>(link_live_.size());
    return h;
  }
  /// Mean weight of the free blocks (the unbalanced-force ratio's reference).
  double mean_free_weight() const { return mean_weight_; }
  /// Advances the clock (the stepper calls this).
  void advance(long steps, double dt) {
    steps_ += steps;
    time_ += static_cast<double>(steps) * dt;
  }
  const std::vector<int>& free_blocks() const { return free_blocks_; }
  const std::vector<int>& active_contacts() const { return active_contacts_; }

private:
  template <class, class> friend struct model_state;
  static std::size_t idx(int i) { return static_cast<std::size_t>(i); }
  static double sq(T x) { return static_cast<double>(x) * static_cast<double>(x); }
  static vec vec_of(const T* p) {
    vec v;
    for (int d = 0; d < D; ++d)
      v(d) = static_cast<double>(p[d]);
    return v;
  }
  static vec vec_at(const std::vector<T>& a, int c) { return vec_of(a.data() + idx(c) * D); }
  static Eigen::Matrix3d tensor(const T* s) {
    Eigen::Matrix3d m;
    m << s[0], s[3], s[4], s[3], s[1], s[5], s[4], s[5], s[2];
    return m;
  }
  static unsigned all_dofs() { return D == 2 ? (dof_uy | dof_uz | dof_rx) : dof_all; }
  void check_block(int b) const {
    detail::require(b >= 0 && b < num_blocks(), "block index", b, "is out of range");
  }
  static material_coeffs<T> coeffs_of(const joint_material& m) {
    return {static_cast<T>(m.normal_stiffness), static_cast<T>(m.shear_stiffness),
            static_cast<T>(std::tan(m.friction_angle)), static_cast<T>(m.cohesion),
            static_cast<T>(m.tensile_strength)};
  }
  static std::vector<joint_material> materials_of(const rock_mass<Space>& rm) {
    std::vector<joint_material> m;
    for (const auto& s : rm.sets)
      m.push_back(s.material);
    return m;
  }

  /// Shapes must be finite, plane-strain outlines counter-clockwise with one tag per edge, and
  /// every tag -1 (untagged: the last material) or a material index. Messages are only built
  /// for a bad shape (this runs over every vertex of large models).
  void check_shapes() const {
    const int nm = static_cast<int>(materials_.size());
    for (std::size_t b = 0; b < shapes_.size(); ++b) {
      auto where = [b](const std::string& what) {
        return what + " (block " + std::to_string(b) + ")";
      };
      auto check_tag = [&](int tag) {
        if (tag < -1 || tag >= nm)
          detail::require(
              false, "face tag", tag,
              where("must be -1 (untagged) or a material index in [0, " + std::to_string(nm) + ")")
                  .c_str());
      };
      if constexpr (D == 2) {
        const auto& s = shapes_[b];
        for (const auto& v : s.outline)
          if (!v.allFinite())
            detail::require(false, "block vertex (y, z)", v.transpose(),
                            where("must be finite").c_str());
        if (s.edge_tag.size() != s.outline.size())
          detail::require(
              false, "number of edge tags", s.edge_tag.size(),
              where("must equal the number of vertices, " + std::to_string(s.outline.size()))
                  .c_str());
        // Clockwise outlines would turn every edge normal inward: no contact would be found.
        const double a = geometry::signed_area(s.outline);
        if (s.outline.size() < 3 || !(a > 0))
          detail::require(false, "block outline signed area [m^2]", a,
                          where("must be > 0: at least 3 vertices, counter-clockwise").c_str());
        for (int t : s.edge_tag)
          check_tag(t);
      } else {
        const auto& faces = shapes_[b].body.faces;
        if (faces.size() < 4)
          detail::require(false, "block face count", faces.size(),
                          where("a polyhedron needs >= 4 faces").c_str());
        for (const auto& f : faces) {
          for (const auto& v : f.loop)
            if (!v.allFinite())
              detail::require(false, "block vertex (x, y, z)", v.transpose(),
                              where("must be finite").c_str());
          check_tag(f.tag);
        }
      }
    }
  }

  void init_blocks(double density) {
    const std::size_t n = shapes_.size();
    kin_.assign(n, kinematics{});
    acc_.assign(n * (D + R), T(0));
    cst_.assign(n, constants{});
    origin_.assign(n * D, T(0));
    fixed_.assign(n, 0u);
    active_.assign(n, 1);
    mass_scale_.assign(n, 1.0);
    real_mass_.resize(n);
    real_inertia_.resize(n * NI);
    measure_.resize(n);
    min_dim_.resize(n);
    for (std::size_t b = 0; b < n; ++b) {
      const auto p = properties(shapes_[b]);
      if (!(std::isfinite(p.measure) && p.measure > 0))
        detail::require(false, "block measure (area or volume)", p.measure,
                        ("a block is degenerate (block " + std::to_string(b) + ")").c_str());
      measure_[b] = p.measure;
      real_mass_[b] = density * p.measure;
      for (int k = 0; k < NI; ++k)
        real_inertia_[b * NI + idx(k)] = density * p.inertia[k];
      for (int d = 0; d < D; ++d)
        kin_[b].c[d] = static_cast<T>(p.centroid(d));
      const auto bb = shape_bounds(shapes_[b]);
      min_dim_[b] = (bb.hi - bb.lo).minCoeff();
    }
  }

  template <class Rule>
  void init_contacts(const std::vector<contact_patch<Space>>& patches, const Rule& rule) {
    const std::size_t m = patches.size();
    ci_.resize(m);
    cj_.resize(m);
    cmat_.resize(m);
    normal_.resize(m * D);
    tangent_.resize(D == 3 ? m * 3 : 0);
    p0_.resize(m * D);
    off_a_.resize(m * P);
    off_b_.resize(D == 3 ? m * P : 0);
    area_.resize(m * P);
    fs_.assign(m * P * NS, T(0));
    flags_.assign(m * P, 0);
    out_f_.assign(m * D, T(0));
    out_m_.assign(m * R, T(0));
    const int untagged = static_cast<int>(materials_.size()) - 1;
    for (std::size_t c = 0; c < m; ++c) {
      const auto& p = patches[c];
      ci_[c] = p.a;
      cj_[c] = p.b;
      cmat_[c] = p.tag >= 0 && p.tag < static_cast<int>(materials_.size()) ? p.tag : untagged;
      for (int d = 0; d < D; ++d) {
        normal_[c * D + idx(d)] = static_cast<T>(p.normal(d));
        p0_[c * D + idx(d)] = static_cast<T>(p.centroid(d));
        if constexpr (D == 3) tangent_[c * 3 + idx(d)] = static_cast<T>(p.tangent(d));
      }
      const lump_points<Space> lp = rule(p);
      for (int k = 0; k < P; ++k) {
        off_a_[c * P + idx(k)] = static_cast<T>(lp.a[idx(k)]);
        if constexpr (D == 3) off_b_[c * P + idx(k)] = static_cast<T>(lp.b[idx(k)]);
        area_[c * P + idx(k)] = static_cast<T>(lp.area[idx(k)]);
      }
    }
    compute_omega_bounds();
  }

  void compute_omega_bounds() {
    // sum over a block's springs of k (r x e)-weighted, in mass-normalised form.
    std::vector<double> kt(shapes_.size(), 0.0); // sum of k
    std::vector<Eigen::Matrix<double, R, R>> kr(shapes_.size(),
                                                Eigen::Matrix<double, R, R>::Zero());
    for (int c = 0; c < num_contacts(); ++c) {
      const auto& mat = materials_[idx(cmat_[idx(c)])];
      const vec n = contact_normal(c);
      for (int k = 0; k < P; ++k) {
        const double s = point_area(c, k);
        const vec p = point_position(c, k);
        const double kn = static_cast<double>(mat.kn) * s, ks = static_cast<double>(mat.ks) * s;
        for (int side = 0; side < 2; ++side) {
          const int b = side ? cj_[idx(c)] : ci_[idx(c)];
          const vec r = p - centroid(b);
          kt[idx(b)] += kn + (D - 1) * ks;
          if constexpr (D == 2) {
            // Rotation about x moves the point by th (-r_z, r_y): lever arms r.t and r.n.
            const vec t(n.y(), -n.x());
            const double ln = -r.y() * n.x() + r.x() * n.y(); // (e_x x r) . n
            const double lt = -r.y() * t.x() + r.x() * t.y();
            kr[idx(b)](0, 0) += kn * ln * ln + ks * lt * lt;
          } else {
            const Eigen::Vector3d t1 = vec_at(tangent_, c), t2 = n.cross(t1);
            const Eigen::Vector3d a = r.cross(n), b1 = r.cross(t1), b2 = r.cross(t2);
            kr[idx(b)] += kn * a * a.transpose() + ks * (b1 * b1.transpose() + b2 * b2.transpose());
          }
        }
      }
    }
    for (int l = 0; l < links_.size(); ++l) {
      const vec a = vec_at(links_.axis, l);
      const double ka = static_cast<double>(links_.ka[idx(l)]),
                   ks = static_cast<double>(links_.ks[idx(l)]);
      for (int side = 0; side < 2; ++side) {
        const int b = side ? links_.bj[idx(l)] : links_.bi[idx(l)];
        const vec r = (side ? vec_at(links_.pj, l) : vec_at(links_.pi, l)) - centroid(b);
        kt[idx(b)] += ka + (D - 1) * ks;
        if constexpr (D == 2) {
          const vec t(a.y(), -a.x());
          const double ln = -r.y() * a.x() + r.x() * a.y();
          const double lt = -r.y() * t.x() + r.x() * t.y();
          kr[idx(b)](0, 0) += ka * ln * ln + ks * lt * lt;
        } else {
          const auto basis = geometry::plane_basis(a);
          const Eigen::Vector3d x = r.cross(a), y1 = r.cross(basis[0]), y2 = r.cross(basis[1]);
          kr[idx(b)] += ka * x * x.transpose() + ks * (y1 * y1.transpose() + y2 * y2.transpose());
        }
      }
    }
    omega2_.assign(shapes_.size(), 0.0);
    for (std::size_t b = 0; b < shapes_.size(); ++b) {
      Eigen::Matrix<double, R, R> inv_i;
      if constexpr (D == 2)
        inv_i(0, 0) = 1.0 / real_inertia_[b];
      else
        inv_i = tensor_d(&real_inertia_[b * NI]).inverse();
      // trace(I^-1 K_r) bounds sum over springs of (r x e)^T I^-1 (r x e) k.
      omega2_[b] = 2.0 * (kt[b] / real_mass_[b] + (inv_i * kr[b]).trace());
    }
  }
  static Eigen::Matrix3d tensor_d(const double* s) {
    Eigen::Matrix3d m;
    m << s[0], s[3], s[4], s[3], s[1], s[5], s[4], s[5], s[2];
    return m;
  }

  void update_constants() {
    for (std::size_t b = 0; b < shapes_.size(); ++b) {
      const double scale = mass_scale_[b];
      const double m = real_mass_[b] * scale;
      auto& c = cst_[b];
      c.mass = static_cast<T>(m);
      const unsigned fx = fixed_[b];
      static constexpr unsigned tbits3[3] = {dof_ux, dof_uy, dof_uz};
      for (int d = 0; d < D; ++d) {
        const unsigned bit = D == 2 ? tbits3[d + 1] : tbits3[d];
        c.inv_mass[d] = (fx & bit) ? T(0) : static_cast<T>(1.0 / m);
        const double g = D == 2 ? gravity_(d + 1) : gravity_(d);
        c.weight[d] = static_cast<T>(real_mass_[b] * g);
      }
      for (int k = 0; k < NI; ++k)
        c.inertia[k] = static_cast<T>(real_inertia_[b * NI + idx(k)] * scale);
      if constexpr (D == 2) {
        c.inv_inertia[0] = (fx & dof_rx) ? T(0) : static_cast<T>(1.0 / (real_inertia_[b] * scale));
      } else {
        // Inverse over the free rotations only: a constrained axis takes no part.
        const Eigen::Matrix3d I = tensor_d(&real_inertia_[b * NI]) * scale;
        const unsigned rbits[3] = {dof_rx, dof_ry, dof_rz};
        int freeax[3], nf = 0;
        for (int a = 0; a < 3; ++a)
          if (!(fx & rbits[a])) freeax[nf++] = a;
        Eigen::Matrix3d inv = Eigen::Matrix3d::Zero();
        if (nf > 0) {
          Eigen::MatrixXd sub(nf, nf);
          for (int i = 0; i < nf; ++i)
            for (int j = 0; j < nf; ++j)
              sub(i, j) = I(freeax[i], freeax[j]);
          const Eigen::MatrixXd si = sub.inverse();
          for (int i = 0; i < nf; ++i)
            for (int j = 0; j < nf; ++j)
              inv(freeax[i], freeax[j]) = si(i, j);
        }
        c.inv_inertia[0] = static_cast<T>(inv(0, 0));
        c.inv_inertia[1] = static_cast<T>(inv(1, 1));
        c.inv_inertia[2] = static_cast<T>(inv(2, 2));
        c.inv_inertia[3] = static_cast<T>(inv(0, 1));
        c.inv_inertia[4] = static_cast<T>(inv(0, 2));
        c.inv_inertia[5] = static_cast<T>(inv(1, 2));
      }
    }
    update_mean_weight();
  }
  void update_mean_weight() {
    double s = 0;
    for (int b : free_blocks_) {
      double w2 = 0;
      for (int d = 0; d < D; ++d)
        w2 += sq(cst_[idx(b)].weight[d]);
      s += std::sqrt(w2);
    }
    mean_weight_ = free_blocks_.empty() ? 0.0 : s / static_cast<double>(free_blocks_.size());
  }

  /// Active contacts, free blocks and each block's contact list (entry = 2 contact + side,
  /// side 1 = the block is j), in a fixed order so sums never depend on the thread count.
  void rebuild_lists() {
    active_contacts_.clear();
    for (int c = 0; c < num_contacts(); ++c)
      if (contact_active(c)) active_contacts_.push_back(c);
    // The stepper sweeps blocks in index order and computes each contact at its earlier block;
    // detection already orders contacts that way (by block pair), so this sort never moves any.
    auto earlier = [this](int c) { return std::min(ci_[idx(c)], cj_[idx(c)]); };
    if (!std::is_sorted(active_contacts_.begin(), active_contacts_.end(),
                        [&](int a, int b) { return earlier(a) < earlier(b); }))
      std::stable_sort(active_contacts_.begin(), active_contacts_.end(),
                       [&](int a, int b) { return earlier(a) < earlier(b); });
    free_blocks_.clear();
    for (int b = 0; b < num_blocks(); ++b)
      if (active_[idx(b)] && !is_fixed(b)) free_blocks_.push_back(b);
    const std::size_t n = shapes_.size();
    list_offset_.assign(n + 1, 0);
    for (int c : active_contacts_) {
      ++list_offset_[idx(ci_[idx(c)]) + 1];
      ++list_offset_[idx(cj_[idx(c)]) + 1];
    }
    for (std::size_t b = 0; b < n; ++b)
      list_offset_[b + 1] += list_offset_[b];
    list_entry_.assign(static_cast<std::size_t>(list_offset_[n]), 0);
    std::vector<std::int32_t> fill(list_offset_.begin(), list_offset_.end() - 1);
    for (int c : active_contacts_) {
      list_entry_[idx(fill[idx(ci_[idx(c)])]++)] = 2 * c;
      list_entry_[idx(fill[idx(cj_[idx(c)])]++)] = 2 * c + 1;
    }
    own_offset_.assign(n + 1, 0);
    reach_.assign(n, 0);
    for (int c : active_contacts_) {
      const std::size_t e = idx(earlier(c));
      ++own_offset_[e + 1];
      reach_[e] = std::max(reach_[e], std::max(ci_[idx(c)], cj_[idx(c)]));
    }
    for (std::size_t b = 0; b < n; ++b) {
      own_offset_[b + 1] += own_offset_[b];
      reach_[b] = std::max({reach_[b], static_cast<std::int32_t>(b), b ? reach_[b - 1] : 0});
    }
    rebuild_link_lists();
    update_mean_weight();
  }

  /// Live links (both blocks active) and each block's list of them, ascending, so that a block
  /// adds its links in the same order whatever the thread count.
  void rebuild_link_lists() {
    const std::size_t n = shapes_.size();
    link_live_.clear();
    link_offset_.assign(n + 1, 0);
    link_moment_.assign(idx(links_.size()) * 2 * R, T(0));
    for (int l = 0; l < links_.size(); ++l) {
      const int i = links_.bi[idx(l)], j = links_.bj[idx(l)];
      if (!active_[idx(i)] || !active_[idx(j)]) continue;
      link_live_.push_back(l);
      ++link_offset_[idx(i) + 1];
      ++link_offset_[idx(j) + 1];
    }
    for (std::size_t b = 0; b < n; ++b)
      link_offset_[b + 1] += link_offset_[b];
    link_entry_.assign(static_cast<std::size_t>(link_offset_[n]), 0);
    std::vector<std::int32_t> fill(link_offset_.begin(), link_offset_.end() - 1);
    for (int l : link_live_) {
      link_entry_[idx(fill[idx(links_.bi[idx(l)])]++)] = 2 * l;
      link_entry_[idx(fill[idx(links_.bj[idx(l)])]++)] = 2 * l + 1;
    }
  }

  std::vector<shape_type> shapes_;
  std::vector<joint_material> material_defs_;
  std::vector<material_coeffs<T>> materials_;
  // blocks
  std::vector<kinematics> kin_;
  std::vector<constants> cst_;
  std::vector<T> origin_;
  std::vector<unsigned> fixed_;
  std::vector<std::uint8_t> active_;
  std::vector<double> mass_scale_, real_mass_, real_inertia_, measure_, min_dim_, omega2_;
  Eigen::Vector3d gravity_ = Eigen::Vector3d(0, 0, -9.81);
  detection_options detection_{};
  std::vector<T> loads_; ///< external loads, D + R per block; empty = none
  std::vector<T> pore_;  ///< pore pressure per lump point; empty = none
  double mean_weight_ = 0.0;
  // contacts
  std::vector<std::int32_t> ci_, cj_, cmat_;
  std::vector<T> normal_, tangent_, p0_, off_a_, off_b_, area_;
  std::vector<T> fs_;
  std::vector<std::uint8_t> flags_;
  std::vector<T> out_f_, out_m_;
  std::vector<T> acc_;
  // lists
  std::vector<std::int32_t> active_contacts_, free_blocks_, list_offset_, list_entry_;
  std::vector<std::int32_t> own_offset_, reach_;
  // reinforcement: definitions, links (saved state), the stepper's scratch and lists
  std::vector<element_type> elements_;
  reinforcement_links<Space, T> links_;
  std::vector<T> link_moment_;
  std::vector<std::int32_t> link_live_, link_offset_, link_entry_;
  double time_ = 0.0;
  long steps_ = 0;
};

template <class Space, class T> struct model_state {
  std::vector<typename model<Space, T>::kinematics> kin;
  std::vector<T> origin, fs;
  std::vector<std::uint8_t> flags, active;
  std::vector<unsigned> fixed;
  reinforcement_links<Space, T> links; ///< installed elements and their links' state
  double time = 0.0;
  long steps = 0;
  std::vector<T> loads; ///< external loads (empty = none), as model::set_external_loads
  std::vector<T> pore;  ///< pore pressures (empty = none), as model::set_pore_pressures
};

template <class Space, class T> model_state<Space, T> model<Space, T>::save() const {
  return {kin_, origin_, fs_, flags_, active_, fixed_, links_, time_, steps_, loads_, pore_};
}

template <class Space, class T> void model<Space, T>::restore(const model_state<Space, T>& s) {
  detail::require(s.kin.size() == kin_.size() && s.fs.size() == fs_.size(),
                  "saved state block count", s.kin.size(), "does not belong to this model");
  detail::require(s.loads.empty() || s.loads.size() == kin_.size() * (D + R),
                  "saved state external loads size", s.loads.size(),
                  "does not belong to this model");
  detail::require(s.pore.empty() || s.pore.size() == ci_.size() * P,
                  "saved state pore pressures size", s.pore.size(),
                  "does not belong to this model");
  kin_ = s.kin;
  origin_ = s.origin;
  fs_ = s.fs;
  flags_ = s.flags;
  active_ = s.active;
  fixed_ = s.fixed;
  // Links differ when the state is from before an installation (or after): the time-step
  // bound counts their springs.
  const bool links_changed = s.links.size() != links_.size();
  links_ = s.links;
  links_.installed.resize(elements_.size(), 0);
  if (links_changed) compute_omega_bounds();
  time_ = s.time;
  steps_ = s.steps;
  loads_ = s.loads;
  pore_ = s.pore;
  update_constants();
  rebuild_lists();
}

} // namespace fdem
