// What the sweep tests share: a scratch directory per test case, whole-file reads, line counts,
// and the tiny real slope whose critical depth is a cheap but genuine sweep point.
#pragma once

#include "fdem/excavation/staged.hpp"
#include "fdem/sweep/point.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace sweep_test {

namespace fs = std::filesystem;

/// A fresh directory per test case, removed at the end.
struct temp_dir {
  fs::path path;
  explicit temp_dir(const std::string& name)
      : path(fs::temp_directory_path() /
             ("fdem_test_sweep_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~temp_dir() { fs::remove_all(path); }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

inline std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

inline std::size_t lines(const std::string& text) {
  std::size_t n = 0;
  for (char c : text)
    n += c == '\n';
  return n;
}

/// The critical depth of an 80-block slope (14 m x 10 m, theta 65 deg) whose two joint sets have
/// the point's `cohesion_mpa`: Ds, the failed depth and the time steps it took.
inline std::vector<double> tiny_slope_depth(const fdem::sweep::point& p) {
  fdem::slope_scene s;
  s.geometry = fdem::slope_geometry{fdem::deg(45), 14.0, 10.0, 2.0, 50.0};
  s.theta = fdem::deg(65);
  s.materials[0].cohesion = p.get("cohesion_mpa") * 1e6;
  s.materials[1] = s.materials[0];
  auto sm = fdem::make_slope_model<fdem::plane_strain>(s);
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
  fdem::critical_depth_options o;
  o.step = 2;
  o.resolution = 1;
  const auto r = fdem::find_critical_depth(sm, st, o);
  return {r.found ? r.depth : NAN, r.failed_depth, double(r.steps)};
}

} // namespace sweep_test
