// Undamped dynamics against closed forms (elastic law, so no point fails):
// - normal and shear oscillation periods 2 pi sqrt(m/k) of a block on its springs;
// - the rocking and twisting stiffness of a face (rotational stiffness k_theta = kn int a^2 dA for
//   the Gauss rule, 3x that for the corner rule, docs/MODEL.md sect. 3) from the rocking frequency;
// - energy: the total of m.energy() is bounded with no drift, and leapfrog's exact invariant is
//   conserved to round-off on a multi-block 3D and plane-strain model with gravity, rotations and
//   shear, which only holds if the contact kernel's forces and moments are the exact gradient of
//   the spring energy (a wrong lever arm or sign would show as drift).
//
// Leapfrog as the stepper runs it (v += dt F/m, then u += dt v) has, for a mode of angular
// frequency omega, the discrete frequency omega_d = (2/dt) asin(omega dt/2): its period is
// 2 pi/omega_d, shorter than 2 pi/omega by about (omega dt)^2/24. Both are closed forms; the
// measured period is checked against the discrete one to round-off and against the continuous
// one within the leapfrog bound.
#include "core_scenes.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace core_scenes;

namespace {

const fdem::joint_material elastic_joint = joint(30 * pi / 180, 0.0, 0.0, 10e9, 4e9);

// Period from the upward zero crossings of x sampled at t_k = k dt, linearly interpolated.
double period_from_crossings(const std::vector<double>& x, double dt, int* count = nullptr) {
  std::vector<double> t;
  for (std::size_t k = 1; k < x.size(); ++k)
    if (x[k - 1] < 0 && x[k] >= 0)
      t.push_back(dt * (static_cast<double>(k - 1) + x[k - 1] / (x[k - 1] - x[k])));
  if (count) *count = static_cast<int>(t.size());
  if (t.size() < 2) return 0.0;
  return (t.back() - t.front()) / static_cast<double>(t.size() - 1);
}

// Runs n undamped elastic steps recording signal(m) after each.
template <class Model, class Signal>
std::vector<double> record(Model& m, double dt, long n, Signal signal) {
  fdem::dynamic_relaxation<fdem::linear_elastic_law, fdem::no_damping> st;
  std::vector<double> x;
  x.reserve(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k) {
    st.do_step(m, dt);
    x.push_back(signal(m));
  }
  return x;
}

// Checks a measured period against 2 pi/omega_d and against 2 pi/omega within the leapfrog
// shift (omega dt)^2/24 (plus 10 % of it for the next term of the series). The samples of the
// discrete solution lie exactly on a sinusoid of frequency omega_d; what the measurement adds is
// the linear interpolation of each crossing, off by at most (dt^2/8) |x''|/|x'| <= (omega dt)^2
// dt/8 (within a step of the root |x''| <= omega^2 |x| <= omega^3 A dt), at each end of the span.
void check_period(double measured, double omega, double dt, int crossings) {
  const double exact = 2 * pi / omega;
  const double discrete = 2 * pi * dt / (2 * std::asin(0.5 * omega * dt));
  const double shift = (omega * dt) * (omega * dt) / 24;
  const double interpolation = 2 * (omega * dt) * (omega * dt) * dt / 8 / (crossings - 1);
  INFO("period " << measured << " s over " << crossings << " crossings; closed form " << exact
                 << " s, leapfrog " << discrete << " s (omega dt = " << omega * dt
                 << "); measured / leapfrog - 1 = " << measured / discrete - 1);
  REQUIRE(crossings >= 50);
  CHECK(std::abs(measured - discrete) <= interpolation + 1e-12 * discrete);
  CHECK(std::abs(measured / exact - 1) <= 1.1 * shift + interpolation / exact);
}

template <class Space> std::vector<fdem::block_shape<Space>> on_base(double b, double h) {
  if constexpr (Space::dim == 2)
    return block_on_base_2d(b, h);
  else
    return block_on_base_3d(b, h, 1.0);
}

// Block (1) between a fixed base (0) and a fixed lid (2): a shear displacement loads both faces
// and their moments about the centroid cancel, so the shear mode is pure.
template <class Space> std::vector<fdem::block_shape<Space>> sandwich(double b, double h) {
  auto s = on_base<Space>(b, h);
  if constexpr (Space::dim == 2)
    s.push_back(rect(-5 * b, h, 5 * b, h + 1.0));
  else
    s.push_back(box(vec3(-5, -5 * b, h), vec3(5, 5 * b, h + 1.0)));
  return s;
}

template <class Space> void check_normal_period() {
  const serial_threads serial;
  const double b = 1.5, h = 0.8;
  fdem::model<Space> m(on_base<Space>(b, h), {elastic_joint}, density);
  m.fix(0);
  m.set_gravity(Eigen::Vector3d::Zero());
  typename fdem::model<Space>::vec v = fdem::model<Space>::vec::Zero();
  v(Space::dim - 1) = 1e-3;
  m.set_velocity(1, v);
  const double mass = density * b * h, k = 10e9 * b;
  const double dt = m.stable_time_step(0.8);
  const auto x =
      record(m, dt, 20000, [](const auto& mm) { return mm.displacement(1)(Space::dim - 1); });
  int n = 0;
  const double T = period_from_crossings(x, dt, &n);
  INFO(Space::name << " normal mode");
  check_period(T, std::sqrt(k / mass), dt, n);
  CHECK(std::abs(m.rotation(1)(0)) < 1e-15); // symmetric: no rocking
}

template <class Space> void check_shear_period() {
  const serial_threads serial;
  const double b = 1.5, h = 0.8;
  fdem::model<Space> m(sandwich<Space>(b, h), {elastic_joint}, density);
  m.fix(0);
  m.fix(2);
  m.set_gravity(Eigen::Vector3d::Zero());
  const int axis = Space::dim == 2 ? 0 : 1; // y
  typename fdem::model<Space>::vec v = fdem::model<Space>::vec::Zero();
  v(axis) = 1e-3;
  m.set_velocity(1, v);
  const double mass = density * b * h, k = 2 * 4e9 * b; // two faces, ks A each
  const double dt = m.stable_time_step(0.8);
  const auto x = record(m, dt, 20000, [axis](const auto& mm) { return mm.displacement(1)(axis); });
  int n = 0;
  const double T = period_from_crossings(x, dt, &n);
  INFO(Space::name << " shear mode (sandwich)");
  check_period(T, std::sqrt(k / mass), dt, n);
  // The two faces' moments cancel: the block does not rock (round-off only).
  CHECK(std::abs(m.rotation(1)(0)) < 1e-12 * 1e-3 * T / h);
}

// Rocking about x of a block b x h (depth L = 1 in 3D) with its translations held: the base
// turns about the block's centroid, so the face rocks (normal springs at lever arm a) and shears
// by theta h/2 (every point): k_theta = kn sum S a^2 + ks A (h/2)^2, with sum S a^2 = A b^2/12
// (Gauss: the face's exact second moment) or A b^2/4 (corner: 3x). I = m (b^2 + h^2)/12.
template <class Space, class Rule> void check_rocking(const Rule& rule, double face_factor) {
  const serial_threads serial;
  // h = 0.4: the shear term is then 12 % of the Gauss face term, which dominates.
  const double b = 1.2, h = 0.4, kn = 10e9, ks = 4e9;
  fdem::model<Space> m(on_base<Space>(b, h), {elastic_joint}, density, rule);
  m.fix(0);
  m.constrain(1, Space::dim == 2 ? (fdem::dof_uy | fdem::dof_uz)
                                 : (fdem::dof_ux | fdem::dof_uy | fdem::dof_uz));
  m.set_gravity(Eigen::Vector3d::Zero());
  Eigen::Matrix<double, Space::rot, 1> w = Eigen::Matrix<double, Space::rot, 1>::Zero();
  w(0) = 1e-4;
  m.set_angular_velocity(1, w);
  const double A = b, mass = density * b * h, I = mass * (b * b + h * h) / 12;
  const double k_face = face_factor * kn * A * b * b / 12;
  const double k_theta = k_face + ks * A * h * h / 4;
  const double dt = m.stable_time_step(0.8);
  const auto x = record(m, dt, 20000, [](const auto& mm) { return mm.rotation(1)(0); });
  int n = 0;
  const double T = period_from_crossings(x, dt, &n);
  INFO(Space::name << ", " << Rule::name << " rule: rocking, k_theta(face) = " << k_face
                   << " N m/rad = " << face_factor << " kn int a^2 dA");
  check_period(T, std::sqrt(k_theta / I), dt, n);
}

// Twist about the face normal (z) in 3D, translations held: shear springs only,
// k = ks sum S r^2 = ks A (L^2 + b^2)/12 (Gauss) or ks A (L^2 + b^2)/4 (corner); I = m (L^2 +
// b^2)/12.
template <class Rule> void check_twist(const Rule& rule, double factor) {
  const serial_threads serial;
  const double b = 1.2, h = 0.9, L = 1.0, ks = 4e9;
  fdem::model<fdem::space_3d> m(block_on_base_3d(b, h, L), {elastic_joint}, density, rule);
  m.fix(0);
  m.constrain(1, fdem::dof_ux | fdem::dof_uy | fdem::dof_uz);
  m.set_gravity(Eigen::Vector3d::Zero());
  m.set_angular_velocity(1, Eigen::Vector3d(0, 0, 1e-4));
  const double A = b * L, mass = density * b * h * L, I = mass * (L * L + b * b) / 12;
  const double k = factor * ks * A * (L * L + b * b) / 12;
  const double dt = m.stable_time_step(0.8);
  const auto x = record(m, dt, 20000, [](const auto& mm) { return mm.rotation(1)(2); });
  int n = 0;
  const double T = period_from_crossings(x, dt, &n);
  INFO(Rule::name << " rule: twist about the face normal");
  check_period(T, std::sqrt(k / I), dt, n);
}

} // namespace

TEST_CASE("undamped normal oscillation: T = 2 pi sqrt(m / (kn A))", "[oscillation]") {
  SECTION("plane strain") { check_normal_period<fdem::plane_strain>(); }
  SECTION("3D") { check_normal_period<fdem::space_3d>(); }
}

TEST_CASE("undamped shear oscillation: T = 2 pi sqrt(m / (2 ks A))", "[oscillation]") {
  SECTION("plane strain") { check_shear_period<fdem::plane_strain>(); }
  SECTION("3D") { check_shear_period<fdem::space_3d>(); }
}

TEST_CASE("rotational stiffness of a face: Gauss kn int a^2 dA, corner 3x", "[oscillation]") {
  SECTION("plane strain, Gauss") { check_rocking<fdem::plane_strain>(fdem::gauss_rule{}, 1.0); }
  SECTION("plane strain, corner") { check_rocking<fdem::plane_strain>(fdem::corner_rule{}, 3.0); }
  SECTION("3D, Gauss") { check_rocking<fdem::space_3d>(fdem::gauss_rule{}, 1.0); }
  SECTION("3D, corner") { check_rocking<fdem::space_3d>(fdem::corner_rule{}, 3.0); }
  SECTION("3D twist, Gauss") { check_twist(fdem::gauss_rule{}, 1.0); }
  SECTION("3D twist, corner") { check_twist(fdem::corner_rule{}, 3.0); }
}

namespace {

// Mass-weighted dot product of two velocity snapshots, sum m v.v' + w^T I w' over free blocks
// (real masses and inertias from the shapes).
struct velocities {
  std::vector<Eigen::VectorXd> v, w;
};
template <class Model> velocities snapshot(const Model& m) {
  velocities s;
  for (int b = 0; b < m.num_blocks(); ++b) {
    s.v.emplace_back(m.velocity(b));
    s.w.emplace_back(m.angular_velocity(b));
  }
  return s;
}
template <class Model>
double cross_kinetic(const Model& m, const velocities& a, const velocities& c) {
  double e = 0;
  for (int b : m.free_blocks()) {
    const auto q = static_cast<std::size_t>(b);
    e += 0.5 * m.real_mass(b) * a.v[q].dot(c.v[q]);
    const auto p = fdem::properties(m.shape(b));
    if constexpr (Model::D == 2) {
      e += 0.5 * density * p.inertia[0] * a.w[q](0) * c.w[q](0);
    } else {
      Eigen::Matrix3d I;
      I << p.inertia[0], p.inertia[3], p.inertia[4], p.inertia[3], p.inertia[1], p.inertia[5],
          p.inertia[4], p.inertia[5], p.inertia[2];
      e += 0.5 * density * a.w[q].dot(I * c.w[q]);
    }
  }
  return e;
}

struct energy_run {
  double invariant_drift = 0; ///< max |E* - E*_0| over the run
  double measured_swing = 0;  ///< max |E - E_0| of m.energy().total()
  double first_window = 0;    ///< max |E - E_0| over the first tenth of the run
  double last_window = 0;     ///< ... and over the last tenth
  double scale = 0;           ///< energy scale: max kinetic energy seen
  double omega_dt = 0;        ///< omega_max dt from the model's frequency bound
};

// Elastic energy of the shear springs, (1/2) sum Fs^2 / (ks S): what m.energy() reports as
// strain beyond the normal springs' (1/2) kn S dun^2 (public API only; no point is broken here).
template <class Model> double shear_energy(const Model& m) {
  double normal = 0;
  for (int c : m.active_contacts()) {
    const double kn =
        m.materials()[static_cast<std::size_t>(m.contact_material(c))].normal_stiffness;
    for (int k = 0; k < Model::P; ++k) {
      const double dun = m.normal_opening(c, k);
      normal += 0.5 * kn * m.point_area(c, k) * dun * dun;
    }
  }
  return m.energy().strain - normal;
}

// Undamped elastic run of n steps with time-step factor f. The leapfrog invariant
// E*_n = (1/2) v_{n-1/2}^T M v_{n+1/2} + U(u_n) is exactly conserved by the central-difference
// update for any linear system with a symmetric stiffness and constant loads (sum the update
// over one step: the cross terms cancel when K = K^T), so its drift is round-off; the total of
// m.energy(), with the kinetic energy of the half-step velocity v_{n-1/2}, differs from it by
// (1/2) v_{n-1/2}^T M (v_{n-1/2} - v_{n+1/2}) = (dt/2) v^T (K u - f): an oscillation of
// relative size omega dt / 2, first order in dt (not second), that never grows.
//
// U(u_n) needs the shear springs at u_n: the stored shear forces are those of the last force
// evaluation, which after step n was at u_{n-1} (the step computes forces, then moves the
// blocks), so m.energy() after step n pairs normal springs at u_n with shear springs at
// u_{n-1}. The invariant takes the shear part from the stored forces one step later.
template <class Model> energy_run run_energy(Model& m, double f, long n) {
  fdem::dynamic_relaxation<fdem::linear_elastic_law, fdem::no_damping> st;
  const double dt = m.stable_time_step(f);
  energy_run r;
  r.omega_dt = f * 2.0;
  const double e0 = m.energy().total();
  velocities prev = snapshot(m);
  auto e_prev = m.energy();
  double normal_prev = e_prev.strain - shear_energy(m) + e_prev.gravity; // at u_0
  double inv0 = 0;
  for (long k = 0; k < n; ++k) {
    st.do_step(m, dt); // after step k + 1: velocities v_{k+1/2}, shear forces at u_k
    const velocities now = snapshot(m);
    const double inv = cross_kinetic(m, prev, now) + normal_prev + shear_energy(m);
    if (k == 0) inv0 = inv;
    r.invariant_drift = std::max(r.invariant_drift, std::abs(inv - inv0));
    const auto e = m.energy();
    const double swing = std::abs(e.total() - e0);
    r.measured_swing = std::max(r.measured_swing, swing);
    if (k < n / 10) r.first_window = std::max(r.first_window, swing);
    if (k >= n - n / 10) r.last_window = std::max(r.last_window, swing);
    r.scale = std::max(r.scale, e.kinetic);
    prev = now;
    normal_prev = e.strain - shear_energy(m) + e.gravity;
  }
  return r;
}

// Blocks with seeded random velocities and spins on a fixed base, under gravity.
template <class Space> fdem::model<Space> shaken_lattice() {
  std::vector<fdem::block_shape<Space>> s;
  if constexpr (Space::dim == 2) {
    s.push_back(rect(-1, -1, 4, 0));
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        s.push_back(rect(j * 1.0, k * 0.7, (j + 1) * 1.0, (k + 1) * 0.7));
  } else {
    s.push_back(box(vec3(-1, -1, -1), vec3(3, 3, 0)));
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i)
          s.push_back(box(vec3(i * 0.8, j * 1.0, k * 0.7),
                          vec3((i + 1) * 0.8, (j + 1) * 1.0, (k + 1) * 0.7)));
  }
  fdem::model<Space> m(s, {elastic_joint}, density);
  m.fix(0);
  std::mt19937 gen(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int b = 1; b < m.num_blocks(); ++b) {
    typename fdem::model<Space>::vec v;
    for (int d = 0; d < Space::dim; ++d)
      v(d) = 1e-3 * u(gen);
    Eigen::Matrix<double, Space::rot, 1> w;
    for (int d = 0; d < Space::rot; ++d)
      w(d) = 1e-3 * u(gen);
    m.set_velocity(b, v);
    m.set_angular_velocity(b, w);
  }
  return m;
}

// A generated rock mass with oblique sets, clipped to a slope section: parallelogram and
// clipped (trapezoid, pentagon, triangle) faces, full inertia tensors with products of inertia.
template <class Space> fdem::model<Space> shaken_rock_mass() {
  auto set = [](double dd, double dip, double spacing, double offset) {
    fdem::joint_set s;
    s.dip_direction = dd;
    s.dip = dip;
    s.spacing = spacing;
    s.offset = offset;
    s.material = elastic_joint;
    return s;
  };
  const std::vector<fdem::joint_set> sets{set(3 * pi / 2 + 0.3, 50 * pi / 180, 0.9, 0.1),
                                          set(pi / 2, 40 * pi / 180, 0.8, 0.2),
                                          set(0.2, 80 * pi / 180, 0.9, 0.0)};
  const fdem::prism_domain dom{{{0, 0}, {4, 0}, {4, 3}, {2, 3}, {0, 0.5}}, 2.0};
  fdem::generation_options opt;
  opt.clip = true;
  opt.min_fraction = 0.1;
  fdem::rock_mass<Space> rm;
  if constexpr (Space::dim == 2) {
    // Plane strain needs sets that strike along x: use the same dips, no tilt of the strike.
    std::vector<fdem::joint_set> ps{set(3 * pi / 2, 50 * pi / 180, 0.6, 0.1),
                                    set(pi / 2, 40 * pi / 180, 0.5, 0.2)};
    rm = fdem::generate_plane_strain(ps, dom, opt);
  } else {
    rm = fdem::generate_3d(sets, dom, opt);
  }
  fdem::model<Space> m(rm, density);
  std::mt19937 gen(777);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int b = 0; b < m.num_blocks(); ++b) {
    if (m.centroid(b)(Space::dim - 1) < 0.4) {
      m.fix(b);
      continue;
    }
    typename fdem::model<Space>::vec v;
    for (int d = 0; d < Space::dim; ++d)
      v(d) = 1e-3 * u(gen);
    Eigen::Matrix<double, Space::rot, 1> w;
    for (int d = 0; d < Space::rot; ++d)
      w(d) = 1e-3 * u(gen);
    m.set_velocity(b, v);
    m.set_angular_velocity(b, w);
  }
  return m;
}

} // namespace

TEST_CASE("energy: a block dropped on its springs, undamped", "[oscillation][energy]") {
  const serial_threads serial;
  // From rest on unloaded springs under gravity: it oscillates about the closure W/(kn A) with
  // kinetic energy up to W^2/(2 kn A). Two time steps show the measured total's swing is first
  // order in dt and stays put over 1e5 steps (about 8000 periods at f = 0.8).
  double swing[2] = {0, 0};
  const double factors[2] = {0.4, 0.2};
  for (int i = 0; i < 2; ++i) {
    fdem::model<fdem::plane_strain> m(block_on_base_2d(1.0, 1.0), {elastic_joint}, density);
    m.fix(0);
    const auto r = run_energy(m, factors[i], 50000);
    const double W = density * g, e_motion = W * W / (2 * 10e9);
    INFO("f = " << factors[i] << ": invariant drift " << r.invariant_drift / e_motion
                << ", measured swing " << r.measured_swing / e_motion << " (first tenth "
                << r.first_window / e_motion << ", last tenth " << r.last_window / e_motion
                << ") of W^2/(2 kn A)");
    CHECK(r.scale == Approx(e_motion).epsilon(0.05)); // the drop's kinetic energy, for scale
    // Round-off: ~1e-16 per step over 5e4 steps is ~1e-14; 1e-10 leaves room.
    CHECK(r.invariant_drift < 1e-10 * e_motion);
    // omega dt / 2 of the energy in motion; omega dt <= 2 f by the model's frequency bound.
    CHECK(r.measured_swing <= factors[i] * e_motion);
    // No drift: the last tenth of the run swings no more than the first (within 10 %).
    CHECK(r.last_window <= 1.1 * r.first_window);
    swing[i] = r.measured_swing;
  }
  // Halving dt halves the swing (first order; second order would quarter it).
  CHECK(swing[0] / swing[1] == Approx(2.0).epsilon(0.1));
}

TEST_CASE("energy: leapfrog invariant on a shaken multi-block model", "[oscillation][energy]") {
  const serial_threads serial;
  // Random translations and spins, gravity, normal and shear springs, both lump-point offsets:
  // the invariant is conserved only if every force and moment the kernel applies is the exact
  // gradient of the spring energy the model reports.
  SECTION("plane strain") {
    auto m = shaken_lattice<fdem::plane_strain>();
    const auto r = run_energy(m, 0.8, 20000);
    INFO("invariant drift " << r.invariant_drift / r.scale << ", measured swing "
                            << r.measured_swing / r.scale << " (first tenth "
                            << r.first_window / r.scale << ", last tenth "
                            << r.last_window / r.scale << ") of the largest kinetic energy");
    CHECK(r.invariant_drift < 1e-9 * r.scale);
    CHECK(r.last_window <= 1.5 * r.first_window + 1e-9 * r.scale);
  }
  SECTION("plane strain, generated and clipped") {
    auto m = shaken_rock_mass<fdem::plane_strain>();
    REQUIRE(m.num_free_blocks() >= 15);
    const auto r = run_energy(m, 0.8, 5000);
    INFO(m.num_blocks() << " blocks: invariant drift " << r.invariant_drift / r.scale);
    CHECK(r.invariant_drift < 1e-9 * r.scale);
  }
  SECTION("3D, generated and clipped (oblique blocks, products of inertia)") {
    auto m = shaken_rock_mass<fdem::space_3d>();
    REQUIRE(m.num_free_blocks() >= 15);
    const auto r = run_energy(m, 0.8, 5000);
    INFO(m.num_blocks() << " blocks: invariant drift " << r.invariant_drift / r.scale);
    CHECK(r.invariant_drift < 1e-9 * r.scale);
  }
  SECTION("3D") {
    auto m = shaken_lattice<fdem::space_3d>();
    const auto r = run_energy(m, 0.8, 20000);
    INFO("invariant drift " << r.invariant_drift / r.scale << ", measured swing "
                            << r.measured_swing / r.scale << " (first tenth "
                            << r.first_window / r.scale << ", last tenth "
                            << r.last_window / r.scale << ") of the largest kinetic energy");
    CHECK(r.invariant_drift < 1e-9 * r.scale);
    CHECK(r.last_window <= 1.5 * r.first_window + 1e-9 * r.scale);
  }
}

namespace {

// Decay rate of the oscillation x(t): a straight-line fit of ln |x| at the sampled extremes
// (parabolic refinement of each extreme) against their times. Returns the rate in 1/s.
double decay_rate(const std::vector<double>& x, double dt) {
  std::vector<double> t, l;
  for (std::size_t k = 1; k + 1 < x.size(); ++k) {
    const double a = std::abs(x[k - 1]), b = std::abs(x[k]), c = std::abs(x[k + 1]);
    if (b > a && b >= c) {
      const double den = a - 2 * b + c;
      const double off = den != 0 ? 0.5 * (a - c) / den : 0.0; // vertex of the parabola
      t.push_back(dt * (static_cast<double>(k) + off));
      l.push_back(std::log(b - 0.25 * (a - c) * off));
    }
  }
  const double n = static_cast<double>(t.size());
  double st = 0, sl = 0, stt = 0, stl = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    st += t[i];
    sl += l[i];
    stt += t[i] * t[i];
    stl += t[i] * l[i];
  }
  return -(n * stl - st * sl) / (n * stt - st * st);
}

template <class Law, class Damping>
std::vector<double> ring_down(const Law& law, const Damping& damping, double f, long n,
                              double* dt) {
  fdem::model<fdem::plane_strain> m(block_on_base_2d(1.5, 0.8), {elastic_joint}, density);
  m.fix(0);
  m.set_gravity(Eigen::Vector3d::Zero());
  m.set_velocity(1, Eigen::Vector2d(0, 1e-3));
  *dt = m.stable_time_step(f);
  fdem::dynamic_relaxation<Law, Damping> st(law, damping);
  std::vector<double> x;
  for (long k = 0; k < n; ++k) {
    st.do_step(m, *dt);
    x.push_back(m.displacement(1).y());
  }
  return x;
}

} // namespace

TEST_CASE("damped normal oscillation: decay rates of the dashpot and viscous policies",
          "[oscillation][damping]") {
  const serial_threads serial;
  const double mass = density * 1.5 * 0.8, k = 10e9 * 1.5, omega = std::sqrt(k / mass);
  const double zeta = 0.02;
  // Each policy's discrete decay per step is a closed form (the product of the two roots of the
  // recurrence is |z|^2); against the continuous rate zeta omega it differs by O(zeta omega dt).
  // The fit over ~130 periods of sampled extremes is good to ~1e-3 of the rate (the extremes'
  // parabolic refinement leaves an O((omega dt)^4) ripple).
  SECTION("contact dashpot: c = beta kn S per point, zeta = beta omega / 2") {
    // Force on step n from v_{n-1/2}: u_{n+1} - 2 u_n + u_{n-1} = -w^2 dt^2 u_n
    // - 2 zeta w dt (u_n - u_{n-1}), so |z|^2 = 1 - 2 zeta w dt.
    fdem::contact_law<fdem::elastic, fdem::contact_dashpot> law;
    law.damping.beta = 2 * zeta / omega;
    double dt = 0;
    const auto x = ring_down(law, fdem::no_damping{}, 0.2, 6000, &dt);
    const double discrete = -0.5 * std::log(1 - 2 * zeta * omega * dt) / dt;
    INFO("rate " << decay_rate(x, dt) << " 1/s; discrete " << discrete << ", continuous "
                 << zeta * omega << " (omega dt = " << omega * dt << ")");
    CHECK(decay_rate(x, dt) == Approx(discrete).epsilon(1e-3));
    CHECK(decay_rate(x, dt) == Approx(zeta * omega).epsilon(1e-3 + 2 * zeta * omega * dt));
  }
  SECTION("viscous mass-proportional: c = 2 zeta omega") {
    // Semi-implicit: v_{n+1/2} (1 + h) = (1 - h) v_{n-1/2} + dt F/m, h = c dt/2, so
    // |z|^2 = (1 - h)/(1 + h).
    const auto damping = fdem::viscous_damping::for_mode(omega, zeta);
    double dt = 0;
    const auto x = ring_down(fdem::linear_elastic_law{}, damping, 0.2, 6000, &dt);
    const double h = zeta * omega * dt;
    const double discrete = -0.5 * std::log((1 - h) / (1 + h)) / dt;
    INFO("rate " << decay_rate(x, dt) << " 1/s; discrete " << discrete << ", continuous "
                 << zeta * omega << " (omega dt = " << omega * dt << ")");
    CHECK(decay_rate(x, dt) == Approx(discrete).epsilon(1e-3));
    CHECK(decay_rate(x, dt) == Approx(zeta * omega).epsilon(1e-3 + h * h));
  }
}
