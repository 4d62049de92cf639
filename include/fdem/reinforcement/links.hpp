// The model's reinforcement as interactions of their own, one array per field (SoA): a link
// couples two blocks where an installed element crosses a joint (a grouted crossing: axial and
// shear springs at the crossing point) or over its free length (a tendon from the head plate to
// the start of the bond: tension only). Links are made from an element's chords at installation.
#pragma once

#include "fdem/blocks/space.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/reinforcement/crossings.hpp"
#include "fdem/reinforcement/element.hpp"

#include <Eigen/Dense>

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace fdem {

/// A link's state bits.
enum link_flag : std::uint8_t {
  link_yielding = 1, ///< at its axial or shear capacity this step
  link_ruptured = 2, ///< broken for good (rupture option): carries nothing
  link_slack = 4,    ///< a tendon that has gone slack (no compression in a cable)
  link_ruptures = 8, ///< the element breaks at its capacity instead of yielding
};

/// Link kinds: a grouted joint crossing or an end-anchored element's free length.
enum class link_kind : std::uint8_t { crossing = 0, tendon = 1 };

/// How far [m] an element's head may lie off the rock surface (a head point rounded to the mm on
/// a drawn face is accepted).
constexpr double reinforcement_head_tolerance = 0.01;

/// Every link of a model, its definition and its state; the whole is part of the model's saved
/// state (links appear at installation, so a state from before it has none). Stiffnesses,
/// capacities and forces are per metre along x in plane strain (per element / spacing).
template <class Space, class T> struct reinforcement_links {
  static constexpr int D = Space::dim, R = Space::rot;
  std::vector<std::int32_t> element, bi, bj; ///< bi on the head side, bj beyond
  std::vector<std::int32_t> joint;           ///< the contact of the joint crossed (-1: tendon)
  std::vector<std::uint8_t> kind;
  std::vector<T> t;            ///< position along the element [m] (crossing; tendon: its end)
  std::vector<T> pi, pj;       ///< where the link acts on bi and bj (D each, initial geometry)
  std::vector<T> axis;         ///< the element's unit direction (D)
  std::vector<T> ka, ks;       ///< [N/m per m]
  std::vector<T> cap_a, cap_s; ///< [N/m]
  std::vector<T> force;        ///< force on bi (D); bj gets its opposite
  std::vector<std::uint8_t> flags;
  std::vector<std::uint8_t> installed; ///< per element of the model

  int size() const { return static_cast<int>(bi.size()); }
};

namespace detail {

template <class Vec> std::string format_point(const Vec& p) {
  std::ostringstream os;
  os << "(";
  for (int d = 0; d < p.size(); ++d)
    os << (d ? ", " : "") << p(d);
  os << ")";
  return os.str();
}

/// The blocks an element runs through, head first, and the positions of the joints between
/// them; throws naming the element when its head is off the rock or it leaves the rock.
template <class Space>
void blocks_along(const reinforcement_element<Space>& e, const std::vector<chord>& chords,
                  std::vector<int>& blocks, std::vector<double>& joints_at) {
  const std::string who = "reinforcement element " + (e.name.empty() ? "unnamed" : e.name);
  const double tol = 1e-9 * std::max(1.0, e.length);
  const chord* cur = nullptr;
  for (const auto& c : chords)
    if (c.t_in <= reinforcement_head_tolerance && c.t_out > reinforcement_head_tolerance) {
      cur = &c;
      break;
    }
  if (!cur)
    throw invalid_parameter("fdem: " + who + ": head " + format_point(e.head) +
                            " is outside the rock (no block there or within " +
                            detail::format_number(reinforcement_head_tolerance) +
                            " m of it along the element)");
  blocks.assign(1, cur->block);
  joints_at.clear();
  while (cur->t_out < e.length - tol) {
    const chord* next = nullptr;
    for (const auto& c : chords)
      if (std::abs(c.t_in - cur->t_out) <= 1e3 * tol && c.t_out > cur->t_out + tol) {
        next = &c;
        break;
      }
    if (!next) {
      const auto dir = e.direction.normalized();
      throw invalid_parameter("fdem: " + who + " leaves the rock at " +
                              format_point((e.head + cur->t_out * dir).eval()) + ", " +
                              format_number(cur->t_out) + " m from its head (length " +
                              format_number(e.length) + " m): shorten it or move its head");
    }
    joints_at.push_back(0.5 * (cur->t_out + next->t_in));
    blocks.push_back(next->block);
    cur = next;
  }
}

} // namespace detail

/// Appends the links of element `index` to `links`, from its chords through the active blocks;
/// `joint_of(a, b)` gives the contact between two blocks (-1 if none). Throws, naming the
/// element, for a head off the rock, an element that leaves the rock, or one that crosses no
/// joint (in its bonded length, or over its free length when it has one).
template <class Space, class T, class JointOf>
void add_links(reinforcement_links<Space, T>& links, int index,
               const reinforcement_element<Space>& e, const std::vector<chord>& chords,
               const JointOf& joint_of) {
  constexpr int D = Space::dim;
  std::vector<int> blocks;
  std::vector<double> at;
  detail::blocks_along(e, chords, blocks, at);
  const auto a = e.direction.normalized().eval();
  const double lf = e.free_length(), s = e.spacing;
  auto push = [&](link_kind kind, int bi, int bj, double t, const auto& pi, const auto& pj) {
    links.element.push_back(index);
    links.bi.push_back(bi);
    links.bj.push_back(bj);
    links.joint.push_back(kind == link_kind::crossing ? joint_of(bi, bj) : -1);
    links.kind.push_back(static_cast<std::uint8_t>(kind));
    links.t.push_back(static_cast<T>(t));
    for (int d = 0; d < D; ++d) {
      links.pi.push_back(static_cast<T>(pi(d)));
      links.pj.push_back(static_cast<T>(pj(d)));
      links.axis.push_back(static_cast<T>(a(d)));
      // A tendon starts at its pretension: a pull on the head block toward the anchor.
      links.force.push_back(
          static_cast<T>(kind == link_kind::tendon ? e.pretension / s * a(d) : 0.0));
    }
    links.ka.push_back(static_cast<T>(e.axial_stiffness / s));
    links.ks.push_back(static_cast<T>(kind == link_kind::crossing ? e.shear_stiffness / s : 0.0));
    links.cap_a.push_back(static_cast<T>(e.axial_capacity / s));
    links.cap_s.push_back(static_cast<T>(e.shear_capacity / s));
    links.flags.push_back(e.failure == reinforcement_failure::rupture ? link_ruptures : 0);
  };
  const int before = links.size();
  if (lf > 0) {
    // The bond starts in the block after the last joint at or before the free length's end.
    std::size_t k = 0;
    while (k < at.size() && at[k] <= lf)
      ++k;
    if (blocks[k] != blocks[0]) {
      const auto anchor = (e.head + lf * a).eval();
      push(link_kind::tendon, blocks[0], blocks[k], lf, e.head, anchor);
    }
  }
  for (std::size_t k = 0; k < at.size(); ++k)
    if (at[k] >= lf) {
      const auto p = (e.head + at[k] * a).eval();
      push(link_kind::crossing, blocks[k], blocks[k + 1], at[k], p, p);
    }
  if (links.size() == before) {
    const std::string who = "reinforcement element " + (e.name.empty() ? "unnamed" : e.name);
    throw invalid_parameter("fdem: " + who + " crosses no joint" +
                            (lf > 0 ? " (neither its free length, 0 to " +
                                          detail::format_number(lf) + " m, nor its bonded length)"
                                    : std::string()) +
                            ": it lies in block " + std::to_string(blocks[0]) +
                            " over its whole length of " + detail::format_number(e.length) +
                            " m, so it holds nothing; lengthen it or move it");
  }
}

} // namespace fdem
