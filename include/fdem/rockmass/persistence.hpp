// How much of each plane of a joint set is open joint: traces alternating with rock bridges along
// the plane's dip line, laid out regularly or at random. The general cutter
// (fdem/rockmass/cut.hpp) splits faces by it; a scene's joint sets carry one each.
#pragma once

#include <cstdint>

namespace fdem {

/// How much of each plane of a set is open joint: traces of `trace_length` along the plane's
/// dip line alternate with rock bridges of intact rock (a scene's `intact_rock`), so that a
/// fraction `fraction` of the plane is open. `fraction` 1 is a persistent (through-going) set.
struct persistence_spec {
  enum layout_type { regular, random };
  double fraction = 1.0;      ///< open fraction of each plane, (0, 1]
  double trace_length = 10.0; ///< [m] length of one open trace along the dip line (fraction < 1)
  layout_type layout = regular;
  /// regular: shift of the trace pattern from one plane to the next, as a fraction of the
  /// period trace / fraction (0.5 staggers the traces as bricks are laid)
  double stagger = 0.5;
  std::uint64_t seed = 1; ///< random: seed of the trace positions (each plane its own stream)

  bool persistent() const { return fraction >= 1.0; }
};

} // namespace fdem
