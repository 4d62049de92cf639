// Small scenes shared by the core physics tests: rectangular blocks in both spaces, a fixed base,
// tilted gravity and a joint material with chosen strength.
#pragma once

#include <fdem/fdem.hpp>

#include <Eigen/Core>

#include <cmath>
#include <vector>

namespace core_scenes {

using fdem::geometry::vec2;
using fdem::geometry::vec3;
using shape2 = fdem::block_shape<fdem::plane_strain>;
using shape3 = fdem::block_shape<fdem::space_3d>;

constexpr double pi = 3.14159265358979323846;
constexpr double g = 9.81;
constexpr double density = 2650.0;

/// Runs the enclosing scope on one thread. The scenes here have one to a few dozen blocks, where
/// a step costs a microsecond and an OpenMP barrier on a loaded machine costs far more (the
/// 2-thread run of these tests is 100x slower on 2 shared cores); determinism across thread
/// counts has its own test on a model big enough to split.
struct serial_threads {
  int saved = fdem::parallel::max_threads();
  serial_threads() { fdem::parallel::set_threads(1); }
  ~serial_threads() { fdem::parallel::set_threads(saved); }
  serial_threads(const serial_threads&) = delete;
  serial_threads& operator=(const serial_threads&) = delete;
};

/// The rectangle [y0, y1] x [z0, z1] as a plane-strain block, every edge tagged `tag`.
inline shape2 rect(double y0, double z0, double y1, double z1, int tag = 0) {
  return {fdem::rectangle(y0, z0, y1, z1), {tag, tag, tag, tag}};
}

/// The box lo..hi as a 3D block, every face tagged `tag`.
inline shape3 box(const vec3& lo, const vec3& hi, int tag = 0) {
  return {fdem::geometry::parallelepiped({vec3::UnitX(), vec3::UnitY(), vec3::UnitZ()},
                                         {lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()},
                                         {tag, tag, tag})};
}

/// Gravity of a table tilted by beta about x: the table stays horizontal in the model and
/// gravity turns, so "down the slope" is -y.
inline Eigen::Vector3d tilted_gravity(double beta, double gm = g) {
  return Eigen::Vector3d(0.0, -gm * std::sin(beta), -gm * std::cos(beta));
}

/// A joint with the given strength (radians, Pa) and the docs/MODEL.md default stiffnesses.
inline fdem::joint_material joint(double phi, double cohesion, double tensile, double kn = 10e9,
                                  double ks = 4e9) {
  fdem::joint_material m;
  m.friction_angle = phi;
  m.cohesion = cohesion;
  m.tensile_strength = tensile;
  m.normal_stiffness = kn;
  m.shear_stiffness = ks;
  return m;
}

/// One block of width b (along y) and height h on a wide fixed base (block 0); the block's base
/// is centred at y = 0, z = 0.
inline std::vector<shape2> block_on_base_2d(double b, double h) {
  return {rect(-5 * b, -1.0, 5 * b, 0.0), rect(-b / 2, 0.0, b / 2, h)};
}
/// The same in 3D with depth `lx` along x.
inline std::vector<shape3> block_on_base_3d(double b, double h, double lx = 1.0) {
  return {box(vec3(-5 * lx, -5 * b, -1.0), vec3(5 * lx, 5 * b, 0.0)),
          box(vec3(-lx / 2, -b / 2, 0.0), vec3(lx / 2, b / 2, h))};
}

} // namespace core_scenes
