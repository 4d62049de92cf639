// Checkpoint files of long runs: a versioned header, the run's settings (as text), the
// fingerprint of the model the run belongs to, a binary payload and a checksum, written
// atomically (atomic_file.hpp) so that a run killed at any instant leaves either the previous
// checkpoint or the new one. Loading refuses a file of another version, kind, setting, model or
// machine word layout with a message naming the file and what differs. Payloads are
// native-endian: a checkpoint resumes on the machine type that wrote it.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/integrate/relax.hpp"
#include "fdem/io/atomic_file.hpp"
#include "fdem/model/model.hpp"

#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <utility>
#include <vector>

namespace fdem::io {

/// Version of the checkpoint layout; a file of another version is refused. 3: the model state
/// carries the external loads and pore pressures (effects), after the step count.
constexpr std::uint32_t checkpoint_version = 3;

/// 64-bit FNV-1a over bytes, continuing from `h`.
inline std::uint64_t fnv1a(const void* data, std::size_t n,
                           std::uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i)
    h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

/// Appends plain values, strings and vectors of plain values to a byte buffer.
class byte_writer {
public:
  template <class T> void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>, "put() takes plain values");
    buf_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void put(const std::string& s) {
    put<std::uint64_t>(s.size());
    buf_.append(s);
  }
  template <class T> void put(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>, "put() takes vectors of plain values");
    put<std::uint64_t>(v.size());
    buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  const std::string& bytes() const { return buf_; }

private:
  std::string buf_;
};

/// Reads what byte_writer wrote; a read past the end names the file as truncated or corrupt.
class byte_reader {
public:
  byte_reader(const std::string& bytes, std::string path) : buf_(bytes), path_(std::move(path)) {}
  template <class T> T get() {
    static_assert(std::is_trivially_copyable_v<T>, "get() returns plain values");
    need(sizeof(T));
    T v;
    std::memcpy(&v, buf_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s = buf_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  template <class T> std::vector<T> get_vector() {
    const auto n = get<std::uint64_t>();
    if (n > (buf_.size() - pos_) / sizeof(T)) corrupt();
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), buf_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  bool done() const { return pos_ == buf_.size(); }
  [[noreturn]] void corrupt() const {
    throw io_error("fdem: checkpoint '" + path_ +
                   "' is truncated or corrupt: delete it to start the run afresh");
  }

private:
  void need(std::uint64_t n) const {
    if (n > buf_.size() - pos_) corrupt();
  }
  const std::string& buf_;
  std::string path_;
  std::size_t pos_ = 0;
};

/// The settings a run was started with, by name, their values as text that reads back exactly
/// ("0.1", "200000", "local"): a checkpoint stores them and one written with other settings is
/// refused, naming the first setting that differs and both values.
class run_settings {
public:
  void add(const std::string& name, const std::string& value) { items_.emplace_back(name, value); }
  void add(const std::string& name, const char* value) { add(name, std::string(value)); }
  void add(const std::string& name, double value) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, value);
    add(name, std::string(buf, r.ptr));
  }
  void add(const std::string& name, long value) { add(name, std::to_string(value)); }
  void add(const std::string& name, int value) { add(name, std::to_string(value)); }
  void add(const std::string& name, bool value) { add(name, value ? "true" : "false"); }
  const std::vector<std::pair<std::string, std::string>>& items() const { return items_; }

private:
  std::vector<std::pair<std::string, std::string>> items_;
};

/// Adds a relaxation's settings as "<prefix>tolerance", "<prefix>time_step", ...
inline void add_settings(run_settings& s, const std::string& prefix, const relax_options& r) {
  s.add(prefix + "tolerance", r.tolerance);
  s.add(prefix + "kinetic_tolerance", r.kinetic_tolerance);
  s.add(prefix + "max_steps", r.max_steps);
  s.add(prefix + "check_interval", r.check_interval);
  s.add(prefix + "confirmations", r.confirmations);
  s.add(prefix + "failure_distance", r.failure_distance);
  s.add(prefix + "time_step", r.time_step);
  s.add(prefix + "time_step_factor", r.time_step_factor);
  s.add(prefix + "energy_windows", r.energy_windows);
  s.add(prefix + "energy_window_steps", r.energy_window_steps);
  s.add(prefix + "reference_force", r.reference_force);
  s.add(prefix + "moving_fraction", r.moving_fraction);
}

namespace detail {
template <class S, class = void> struct has_law_and_damping : std::false_type {};
template <class S>
struct has_law_and_damping<S, std::void_t<decltype(std::declval<const S&>().law),
                                          decltype(std::declval<const S&>().damping)>>
    : std::true_type {};
template <class D, class = void> struct has_alpha : std::false_type {};
template <class D> struct has_alpha<D, std::void_t<decltype(D::alpha)>> : std::true_type {};
template <class D, class = void> struct has_mass_coefficient : std::false_type {};
template <class D>
struct has_mass_coefficient<D, std::void_t<decltype(D::mass_coefficient)>> : std::true_type {};
template <class D, class = void> struct has_ratio : std::false_type {};
template <class D> struct has_ratio<D, std::void_t<decltype(D::ratio)>> : std::true_type {};
template <class D, class = void> struct has_beta : std::false_type {};
template <class D> struct has_beta<D, std::void_t<decltype(D::beta)>> : std::true_type {};
} // namespace detail

/// Adds a stepper's settings: its damping policy and coefficients (local_damping's alpha,
/// viscous_damping's mass coefficient, adaptive_damping's ratio), the contact law's dashpot beta,
/// and last its type (law, damping and slots by their mangled names). The instruction set and the
/// thread count are left out: every choice gives bitwise the same steps.
template <class Stepper> void add_settings(run_settings& s, const Stepper& st) {
  if constexpr (detail::has_law_and_damping<Stepper>::value) {
    using damping = std::decay_t<decltype(st.damping)>;
    using law_damping = std::decay_t<decltype(st.law.damping)>;
    s.add("damping", damping::name);
    if constexpr (detail::has_alpha<damping>::value) s.add("damping.alpha", st.damping.alpha);
    if constexpr (detail::has_mass_coefficient<damping>::value)
      s.add("damping.mass_coefficient", st.damping.mass_coefficient);
    if constexpr (detail::has_ratio<damping>::value) s.add("damping.ratio", st.damping.ratio);
    if constexpr (detail::has_beta<law_damping>::value)
      s.add("contact_damping.beta", st.law.damping.beta);
  }
  s.add("stepper type", typeid(Stepper).name());
}

namespace detail {
constexpr char checkpoint_magic[8] = {'F', 'D', 'E', 'M', 'C', 'K', 'P', 'T'};

/// Word layout of this build: a checkpoint from a machine with other sizes cannot be read.
inline std::uint32_t layout_tag() {
  const std::uint32_t one = 1;
  unsigned char little = 0;
  std::memcpy(&little, &one, 1);
  return static_cast<std::uint32_t>(sizeof(long) | (sizeof(double) << 8) | (little << 16));
}
} // namespace detail

/// Writes a checkpoint of `kind` (a run type, e.g. "critical_depth") for the run with
/// `settings` on the model with `fingerprint` atomically to `path`.
inline void write_checkpoint(const std::string& path, const std::string& kind,
                             const run_settings& settings, std::uint64_t fingerprint,
                             const std::string& payload) {
  byte_writer w;
  for (char c : detail::checkpoint_magic)
    w.put(c);
  w.put(checkpoint_version);
  w.put(detail::layout_tag());
  w.put(kind);
  w.put<std::uint64_t>(settings.items().size());
  for (const auto& [name, value] : settings.items()) {
    w.put(name);
    w.put(value);
  }
  w.put(fingerprint);
  w.put(payload);
  w.put(fnv1a(payload.data(), payload.size()));
  write_file_atomic(path, w.bytes());
}

/// The payload of the checkpoint at `path`, or nothing when there is no file. Throws
/// invalid_parameter, naming the file and what differs, for a checkpoint of another version,
/// kind, setting (the first that differs, with both values) or fingerprint (another model or
/// scene), and io_error for a damaged one.
inline std::optional<std::string> read_checkpoint(const std::string& path, const std::string& kind,
                                                  const run_settings& settings,
                                                  std::uint64_t fingerprint) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream all;
  all << in.rdbuf();
  const std::string bytes = all.str();
  byte_reader r(bytes, path);
  char magic[8];
  for (char& c : magic)
    c = r.get<char>();
  auto refuse = [&](const std::string& why) {
    throw invalid_parameter("fdem: checkpoint '" + path + "' " + why +
                            ": delete it, or give this run another checkpoint path");
  };
  if (std::memcmp(magic, detail::checkpoint_magic, 8) != 0) refuse("is not an fdem checkpoint");
  const auto version = r.get<std::uint32_t>();
  if (version != checkpoint_version)
    refuse("has layout version " + std::to_string(version) + ", this fdem reads version " +
           std::to_string(checkpoint_version));
  if (r.get<std::uint32_t>() != detail::layout_tag())
    refuse("was written on a machine with another word size or byte order");
  const std::string file_kind = r.get_string();
  if (file_kind != kind) refuse("is a '" + file_kind + "' checkpoint, not a '" + kind + "' one");
  const auto n_settings = r.get<std::uint64_t>();
  if (n_settings > bytes.size()) r.corrupt();
  std::vector<std::pair<std::string, std::string>> file_settings(n_settings);
  for (auto& [name, value] : file_settings) {
    name = r.get_string();
    value = r.get_string();
  }
  for (std::size_t k = 0; k < settings.items().size(); ++k) {
    const auto& [name, value] = settings.items()[k];
    if (k >= file_settings.size() || file_settings[k].first != name)
      refuse("was written by a run without the setting " + name);
    if (file_settings[k].second != value)
      refuse("was written with " + name + " = " + file_settings[k].second + ", this run has " +
             name + " = " + value);
  }
  if (file_settings.size() != settings.items().size())
    refuse("was written by a run with the setting " + file_settings[settings.items().size()].first +
           ", which this run does not have");
  const auto file_print = r.get<std::uint64_t>();
  if (file_print != fingerprint) {
    std::ostringstream os;
    os << std::hex << "belongs to another model or scene (fingerprint " << file_print
       << ", this run's " << fingerprint << ")";
    refuse(os.str());
  }
  std::string payload = r.get_string();
  if (r.get<std::uint64_t>() != fnv1a(payload.data(), payload.size()) || !r.done()) r.corrupt();
  return payload;
}

/// Appends a model state (model::save()) to `w`.
template <class Space, class T> void put_state(byte_writer& w, const model_state<Space, T>& s) {
  w.put(s.kin);
  w.put(s.origin);
  w.put(s.fs);
  w.put(s.flags);
  w.put(s.active);
  w.put(s.fixed);
  w.put(s.time);
  w.put(s.steps);
  w.put(s.loads);
  w.put(s.pore);
}

/// Reads a model state written by put_state().
template <class Space, class T> model_state<Space, T> get_state(byte_reader& r) {
  model_state<Space, T> s;
  s.kin = r.get_vector<typename model<Space, T>::kinematics>();
  s.origin = r.get_vector<T>();
  s.fs = r.get_vector<T>();
  s.flags = r.get_vector<std::uint8_t>();
  s.active = r.get_vector<std::uint8_t>();
  s.fixed = r.get_vector<unsigned>();
  s.time = r.get<double>();
  s.steps = r.get<long>();
  s.loads = r.get_vector<T>();
  s.pore = r.get_vector<T>();
  return s;
}

/// A fingerprint of what a model is and where it stands: its blocks (measure, centroid, fixed
/// DOFs, activity), contacts (blocks, material, lump-point areas), materials, gravity, scalar
/// type and its whole dynamic state (model::save()). Two models built from the same scene and
/// driven the same way agree; any change of geometry, material, support or state changes it.
template <class Space, class T> std::uint64_t fingerprint(const model<Space, T>& m) {
  std::uint64_t h = fnv1a(Space::name, std::strlen(Space::name));
  auto mix = [&h](const auto& v) { h = fnv1a(&v, sizeof(v), h); };
  mix(sizeof(T));
  mix(m.num_blocks());
  mix(m.num_contacts());
  for (int b = 0; b < m.num_blocks(); ++b) {
    mix(m.measure(b));
    mix(m.fixed_dofs(b));
    mix(m.is_active(b));
    for (int d = 0; d < Space::dim; ++d)
      mix(m.centroid(b)(d));
  }
  for (int c = 0; c < m.num_contacts(); ++c) {
    mix(m.contact_block_i(c));
    mix(m.contact_block_j(c));
    mix(m.contact_material(c));
    for (int k = 0; k < Space::points; ++k)
      mix(m.point_area(c, k));
  }
  for (const auto& mat : m.materials()) {
    mix(mat.normal_stiffness);
    mix(mat.shear_stiffness);
    mix(mat.friction_angle);
    mix(mat.cohesion);
    mix(mat.tensile_strength);
  }
  const Eigen::Vector3d g = m.gravity();
  for (int d = 0; d < 3; ++d)
    mix(g(d));
  byte_writer state;
  put_state(state, m.save());
  return fnv1a(state.bytes().data(), state.bytes().size(), h);
}

/// Appends a relaxation's result to `w`.
inline void put_relax(byte_writer& w, const relax_result& r) {
  w.put(r.verdict);
  w.put(r.reason);
  w.put(r.steps);
  w.put(r.dt);
  w.put(r.ratio);
  w.put(r.kinetic_ratio);
  w.put(r.kinetic_energy);
  w.put(r.max_displacement);
  w.put(r.wall_seconds);
  w.put(r.diverged);
  w.put(r.moving_blocks);
  w.put(r.slipping_points);
}

/// Reads a relaxation's result written by put_relax().
inline relax_result get_relax(byte_reader& r) {
  relax_result x;
  x.verdict = r.get<fdem::verdict>();
  x.reason = r.get_string();
  x.steps = r.get<long>();
  x.dt = r.get<double>();
  x.ratio = r.get<double>();
  x.kinetic_ratio = r.get<double>();
  x.kinetic_energy = r.get<double>();
  x.max_displacement = r.get<double>();
  x.wall_seconds = r.get<double>();
  x.diverged = r.get<bool>();
  x.moving_blocks = r.get_vector<int>();
  x.slipping_points = r.get_vector<point_ref>();
  return x;
}

} // namespace fdem::io
