// The options a scene file may carry, registered once and in order (read, validated, described
// and dispatched in this order): a new option is its own type (fdem/io/scene_option.hpp) in its
// own header, added to this list.
#pragma once

#include "fdem/io/options/bolts.hpp"
#include "fdem/io/options/core.hpp"
#include "fdem/io/options/effects.hpp"
#include "fdem/io/scene_option.hpp"

namespace fdem::io {

/// Every option of a scene file.
using scene_options = option_list<preset_option, top_level_option, reference_option, section_option,
                                  intact_rock_option, sets_option, boundaries_option,
                                  excavation_option, solver_option, search_option, water_option,
                                  seismic_option, loads_option, bolts_option>;

} // namespace fdem::io
