// Writes the VTK files of small scenes (plane strain and 3D, float and double, ASCII and binary,
// removed blocks, a slope through vtk_writer's stages) into DIR, with DIR/manifest.json: what
// every file must hold, taken from the model's own API. tests/vtk/check_vtk.py reads every file
// with VTK's XML readers and compares. Usage: write_vtk_cases DIR
#include "../core_scenes.hpp"

#include <fdem/io/vtk.hpp>

#include <charconv>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

using namespace core_scenes;
namespace io = fdem::io;

namespace {

std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string vec_json(const Eigen::Vector3d& v) {
  return "[" + num(v.x()) + "," + num(v.y()) + "," + num(v.z()) + "]";
}
Eigen::Vector3d world(const Eigen::Vector2d& v) { return {0, v.x(), v.y()}; }
Eigen::Vector3d world(const Eigen::Vector3d& v) { return v; }
Eigen::Vector3d rot_world(const Eigen::Matrix<double, 1, 1>& r) { return {r(0), 0, 0}; }
Eigen::Vector3d rot_world(const Eigen::Vector3d& r) { return r; }
/// A value as the file stores it: rounded to the model's scalar.
template <class T> Eigen::Vector3d as_t(const Eigen::Vector3d& v) {
  return v.cast<T>().template cast<double>();
}
template <class T> double as_t(double v) { return static_cast<double>(static_cast<T>(v)); }

template <class List, class F> std::string json_list(const List& items, F f) {
  std::string s = "[";
  bool first = true;
  for (const auto& x : items) {
    s += (first ? "" : ",") + f(x);
    first = false;
  }
  return s + "]";
}

struct manifest {
  std::vector<std::string> entries;
  void add(const std::string& json) { entries.push_back(json); }
  std::string text() const {
    std::string s = "{\"files\": [\n";
    for (std::size_t i = 0; i < entries.size(); ++i)
      s += entries[i] + (i + 1 < entries.size() ? ",\n" : "\n");
    return s + "]}\n";
  }
};

template <class T> const char* scalar_name() {
  return std::is_same_v<T, float> ? "Float32" : "Float64";
}

/// What the block file of `m` must hold (every shown block).
template <class Space, class T>
std::string blocks_entry(const fdem::model<Space, T>& m, const std::string& path,
                         const io::vtk_options& opt) {
  std::vector<int> shown;
  std::size_t points = 0;
  for (int b = 0; b < m.num_blocks(); ++b)
    if (opt.removed == io::vtk_removed::flag || m.is_active(b)) {
      shown.push_back(b);
      if constexpr (Space::dim == 2) {
        points += m.shape(b).outline.size();
      } else {
        std::vector<vec3> distinct;
        for (const auto& f : m.shape(b).body.faces)
          for (const auto& v : f.loop)
            if (std::none_of(distinct.begin(), distinct.end(),
                             [&](const vec3& d) { return (d - v).norm() < 1e-9; }))
              distinct.push_back(v);
        points += distinct.size();
      }
    }
  auto state = [&](int b) {
    return !m.is_active(b) ? 3 : m.is_fixed(b) ? 2 : m.fixed_dofs(b) ? 1 : 0;
  };
  std::string s = "{\"path\": \"" + path + "\", \"kind\": \"blocks\", \"space\": \"" + Space::name +
                  "\", \"scalar\": \"" + scalar_name<T>() +
                  "\", \"binary\": " + (opt.binary_for(m.num_blocks()) ? "true" : "false") +
                  ", \"cells\": " + std::to_string(shown.size()) +
                  ", \"points\": " + std::to_string(points) +
                  ", \"cell_type\": " + (Space::dim == 2 ? "7" : "42");
  s += ",\n \"block_id\": " + json_list(shown, [](int b) { return std::to_string(b); });
  s += ",\n \"state\": " + json_list(shown, [&](int b) { return std::to_string(state(b)); });
  s += ",\n \"measure\": " + json_list(shown, [&](int b) { return num(m.measure(b)); });
  s += ",\n \"centroid\": " +
       json_list(shown, [&](int b) { return vec_json(world(m.centroid(b))); });
  s += ",\n \"displacement_m\": " +
       json_list(shown, [&](int b) { return vec_json(as_t<T>(world(m.displacement(b)))); });
  s += ",\n \"velocity_m_per_s\": " +
       json_list(shown, [&](int b) { return vec_json(as_t<T>(world(m.velocity(b)))); });
  s += ",\n \"rotation_rad\": " +
       json_list(shown, [&](int b) { return vec_json(as_t<T>(rot_world(m.rotation(b)))); });
  return s + "}";
}

/// What the lump-point file must hold, and the weight the fixed base carries (the sum of the
/// weights of the free blocks, all of which rest on it directly or through others).
template <class Space, class T>
std::string points_entry(const fdem::model<Space, T>& m, const std::string& path,
                         const io::vtk_options& opt, int base, bool at_rest) {
  std::vector<std::pair<int, int>> pts;
  for (int c : m.active_contacts())
    for (int k = 0; k < Space::points; ++k)
      pts.emplace_back(c, k);
  Eigen::Vector3d weight = Eigen::Vector3d::Zero();
  for (int b : m.free_blocks())
    weight += m.real_mass(b) * m.gravity();
  std::string s = "{\"path\": \"" + path + "\", \"kind\": \"points\", \"space\": \"" + Space::name +
                  "\", \"scalar\": \"" + scalar_name<T>() +
                  "\", \"binary\": " + (opt.binary_for(m.num_blocks()) ? "true" : "false") +
                  ", \"points\": " + std::to_string(pts.size());
  s += ",\n \"at_rest\": " + std::string(at_rest ? "true" : "false") +
       ", \"base_block\": " + std::to_string(base) + ", \"free_weight_N\": " + vec_json(weight);
  s += ",\n \"contact_id\": " +
       json_list(pts, [](const auto& p) { return std::to_string(p.first); });
  s += ",\n \"point_index\": " +
       json_list(pts, [](const auto& p) { return std::to_string(p.second); });
  s += ",\n \"slipping\": " + json_list(pts, [&](const auto& p) {
         return std::to_string((m.point_flags(p.first, p.second) & fdem::point_slipping) ? 1 : 0);
       });
  s += ",\n \"broken\": " + json_list(pts, [&](const auto& p) {
         return std::to_string((m.point_flags(p.first, p.second) & fdem::point_broken) ? 1 : 0);
       });
  s += ",\n \"area_m2\": " +
       json_list(pts, [&](const auto& p) { return num(as_t<T>(m.point_area(p.first, p.second))); });
  s += ",\n \"position\": " + json_list(pts, [&](const auto& p) {
         return vec_json(world(m.point_position(p.first, p.second)));
       });
  return s + "}";
}

template <class Space, class T>
std::string faces_entry(const fdem::model<Space, T>& m, const std::string& path,
                        const io::vtk_options& opt) {
  std::vector<int> tags, ids;
  for (int b = 0; b < m.num_blocks(); ++b) {
    if (opt.removed == io::vtk_removed::omit && !m.is_active(b)) continue;
    if constexpr (Space::dim == 2)
      for (int t : m.shape(b).edge_tag) {
        tags.push_back(t);
        ids.push_back(b);
      }
    else
      for (const auto& f : m.shape(b).body.faces) {
        tags.push_back(f.tag);
        ids.push_back(b);
      }
  }
  return "{\"path\": \"" + path + "\", \"kind\": \"faces\", \"space\": \"" + Space::name +
         "\", \"binary\": " + (opt.binary_for(m.num_blocks()) ? "true" : "false") +
         ", \"cells\": " + std::to_string(tags.size()) +
         ",\n \"joint_set\": " + json_list(tags, [](int t) { return std::to_string(t); }) +
         ",\n \"block_id\": " + json_list(ids, [](int b) { return std::to_string(b); }) + "}";
}

/// Writes the three files of `m` under DIR/name and records them.
template <class Space, class T>
void write_all(const fdem::model<Space, T>& m, const std::string& dir, const std::string& name,
               const io::vtk_options& opt, manifest& out, bool at_rest = false, int base = 0) {
  io::write_blocks_vtu(m, dir + "/" + name + ".vtu", opt);
  io::write_points_vtp(m, dir + "/" + name + "_points.vtp", opt);
  io::write_faces_vtp(m, dir + "/" + name + "_faces.vtp", opt);
  out.add(blocks_entry(m, name + ".vtu", opt));
  out.add(points_entry(m, name + "_points.vtp", opt, base, at_rest));
  out.add(faces_entry(m, name + "_faces.vtp", opt));
}

std::vector<shape2> small_scene_2d() {
  // A base, two stacked blocks and a pentagon beside them, edges of two joint sets.
  std::vector<shape2> s{rect(-5, -1, 5, 0, 0), rect(-0.5, 0, 0.5, 1, 0), rect(-0.5, 1, 0.5, 2, 1)};
  s.push_back({{{1.5, 0}, {2.5, 0}, {2.5, 1}, {2, 1.5}, {1.5, 1}}, {0, 1, -1, -1, 1}});
  return s;
}
std::vector<shape3> small_scene_3d() {
  std::vector<shape3> s{box(vec3(-5, -5, -1), vec3(5, 5, 0), 0),
                        box(vec3(-0.5, -0.5, 0), vec3(0.5, 0.5, 1), 0),
                        box(vec3(-0.5, -0.5, 1), vec3(0.5, 0.5, 2), 1)};
  // A box with an oblique cut through its top: a polyhedron with a pentagonal face.
  auto cut = box(vec3(1.5, -0.5, 0), vec3(2.5, 0.5, 1), 1);
  cut.body = fdem::geometry::clip(cut.body, vec3(1, 1, 2).normalized(),
                                  vec3(1, 1, 2).normalized().dot(vec3(2.4, 0.4, 0.9)), -1, 1e-12);
  s.push_back(cut);
  return s;
}

/// The small scene in Space with scalar T, relaxed on its fixed base under gravity tilted 10 deg
/// (below the 30 deg friction angle: it comes to rest with every point in compression).
template <class Space, class T> fdem::model<Space, T> small_model() {
  std::vector<fdem::joint_material> mats{joint(30 * pi / 180, 0, 0), joint(35 * pi / 180, 0, 0)};
  auto shapes = [] {
    if constexpr (Space::dim == 2)
      return small_scene_2d();
    else
      return small_scene_3d();
  }();
  fdem::model<Space, T> m(shapes, mats, density);
  m.fix(0);
  if constexpr (Space::dim == 3) m.constrain(2, fdem::dof_ux); // state "constrained"
  m.set_gravity(tilted_gravity(10 * pi / 180));
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
  const auto r = fdem::relax(st, m);
  if (r.verdict != fdem::verdict::stable)
    throw std::runtime_error(std::string("small ") + Space::name +
                             " scene did not come to rest: " + r.reason);
  return m;
}

template <class Space, class T>
void small_cases(const std::string& dir, const std::string& name, manifest& out) {
  auto m = small_model<Space, T>();
  write_all(m, dir, name, {}, out, true);
  io::vtk_options bin;
  bin.encoding = io::vtk_encoding::binary;
  write_all(m, dir, name + "_binary", bin, out, true);
  // Excavated: the top block gone, omitted or flagged.
  m.remove(2);
  write_all(m, dir, name + "_removed_omit", {}, out);
  io::vtk_options flag;
  flag.removed = io::vtk_removed::flag;
  write_all(m, dir, name + "_removed_flag", flag, out);
}

fdem::slope_scene small_slope(double length_x) {
  fdem::slope_scene s;
  s.geometry = fdem::slope_geometry{fdem::deg(45), 30.0, 20.0, 4.0, length_x};
  s.spacing = {1.5, 1.5, 1.5};
  return s;
}

/// A slope of a few hundred blocks after some steps under gravity, in binary.
template <class Space>
void slope_case(const std::string& dir, const std::string& name, double length_x, manifest& out) {
  auto sm = fdem::make_slope_model<Space>(small_slope(length_x));
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
  st.do_steps(sm.model, sm.model.stable_time_step(), 200);
  io::vtk_options bin;
  bin.encoding = io::vtk_encoding::binary;
  write_all(sm.model, dir, name, bin, out);
}

/// Four stages of a small plane-strain slope through vtk_writer: depth 0, two cuts, then a
/// rerun of the 4 m stage from its saved state (it replaces that entry of the collections).
void writer_case(const std::string& dir, manifest& out) {
  auto sm = fdem::make_slope_model<fdem::plane_strain>(small_slope(1.0));
  auto& m = sm.model;
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
  const double dt = m.stable_time_step();
  io::vtk_writer w(dir + "/stages", "slope");
  std::vector<std::pair<double, std::string>> files; // timestep, blocks file of the entry
  std::vector<int> blocks_at;
  auto stage = [&](double depth, const std::string& label) {
    st.do_steps(m, dt, 50);
    const auto f = w.write_stage(m, depth, label);
    int shown = 0;
    for (int b = 0; b < m.num_blocks(); ++b)
      shown += m.is_active(b);
    return std::make_pair(std::filesystem::path(f.blocks).filename().string(), shown);
  };
  auto cut = [&](double depth) {
    const double face = depth; // remove the rock within `depth` of the toe, above the floor
    for (int b = 0; b < m.num_blocks(); ++b)
      if (sm.section_centroid[static_cast<std::size_t>(b)].x() < face &&
          sm.section_centroid[static_cast<std::size_t>(b)].y() > 4.0 && m.is_active(b))
        m.remove(b);
  };
  const auto s0 = stage(0.0, "initial");
  cut(4.0);
  const auto saved = m.save();
  stage(4.0, "cut 4 m");
  cut(8.0);
  const auto s2 = stage(8.0, "cut 8 m");
  m.restore(saved);
  const auto s3 = stage(4.0, "cut 4 m, rerun");
  const std::vector<std::pair<double, std::pair<std::string, int>>> entries{
      {0.0, s0}, {4.0, s3}, {8.0, s2}};
  std::string s = "{\"path\": \"stages/slope_blocks.pvd\", \"kind\": \"pvd\", \"entries\": [";
  for (std::size_t i = 0; i < entries.size(); ++i)
    s += std::string(i ? "," : "") + "{\"timestep\": " + num(entries[i].first) + ", \"file\": \"" +
         entries[i].second.first + "\", \"cells\": " + std::to_string(entries[i].second.second) +
         "}";
  s += "], \"stages\": " + std::to_string(w.stages()) + "}";
  out.add(s);
  for (const char* kind : {"points", "faces"})
    out.add(std::string("{\"path\": \"stages/slope_") + kind +
            ".pvd\", \"kind\": \"pvd\", \"entries\": null, \"stages\": " +
            std::to_string(w.stages()) + "}");
}

} // namespace

int main(int argc, char** argv) try {
  if (argc != 2) {
    std::cerr << "usage: write_vtk_cases DIR\n";
    return 2;
  }
  const serial_threads one;
  const std::string dir = argv[1];
  std::filesystem::remove_all(dir);
  io::make_directories(dir);
  manifest out;
  small_cases<fdem::plane_strain, double>(dir, "ps_double", out);
  small_cases<fdem::plane_strain, float>(dir, "ps_float", out);
  small_cases<fdem::space_3d, double>(dir, "3d_double", out);
  small_cases<fdem::space_3d, float>(dir, "3d_float", out);
  slope_case<fdem::plane_strain>(dir, "slope_ps", 1.0, out);
  slope_case<fdem::space_3d>(dir, "slope_3d", 3.0, out);
  writer_case(dir, out);
  io::write_file_atomic(dir + "/manifest.json", out.text());
  std::cout << "write_vtk_cases: " << out.entries.size() << " files described in " << dir
            << "/manifest.json\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "write_vtk_cases: " << e.what() << "\n";
  return 1;
}
