// Effects as types: each computes its blocks' loads for a stage from the model (pseudo_static,
// surcharge, joint_water, or a type of one's own), and apply_effects sets their sum as the
// model's external loads and pore pressures, replacing the last stage's. The loads are constant
// through a stage: the stepper pays one add per block and step for them, and nothing without.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/effects/block_loads.hpp"

#include <optional>
#include <vector>

namespace fdem {

namespace detail {
template <class Model, class Effect>
void add_effect(const Model& m, int stage, const Effect& e, block_loads<typename Model::space>& out,
                effects_report& report) {
  e.add_loads(m, stage, out, report);
}
/// An effect the scene may not call for.
template <class Model, class Effect>
void add_effect(const Model& m, int stage, const std::optional<Effect>& e,
                block_loads<typename Model::space>& out, effects_report& report) {
  if (e) add_effect(m, stage, *e, out, report);
}
/// Several of one kind, in order.
template <class Model, class Effect>
void add_effect(const Model& m, int stage, const std::vector<Effect>& es,
                block_loads<typename Model::space>& out, effects_report& report) {
  for (const auto& e : es)
    add_effect(m, stage, e, out, report);
}
} // namespace detail

/// The loads of `effects` at `stage` on `m` as it stands (its active blocks and contacts), without
/// touching `m`. An effect is any type with
///   template <class Model> void add_loads(const Model& m, int stage,
///                                         block_loads<typename Model::space>& out,
///                                         effects_report& report) const;
/// that adds its forces (and pore pressures) to `out` and one note per load item to `report`;
/// std::optional<E> (absent: nothing) and std::vector<E> (each in order) are taken too.
template <class Model, class... Effects>
block_loads<typename Model::space> effect_loads(const Model& m, int stage, effects_report& report,
                                                const Effects&... effects) {
  detail::require(stage >= 0, "effects stage", stage, "must be >= 0");
  block_loads<typename Model::space> loads(m);
  (detail::add_effect(m, stage, effects, loads, report), ...);
  return loads;
}

/// Sets the loads of `effects` at `stage` as `m`'s external loads and pore pressures, replacing
/// what was set before (none acting: none set, and the model steps as a dry one). Call it at the
/// start of each stage, after the stage's excavation (the loads depend on which blocks remain),
/// before relaxing; strength-reduction trials and restore() keep them with the state.
template <class Model, class... Effects>
effects_report apply_effects(Model& m, int stage, const Effects&... effects) {
  effects_report report;
  const auto loads = effect_loads(m, stage, report, effects...);
  m.set_external_loads(loads.values());
  m.set_pore_pressures(loads.pore_pressures());
  return report;
}

/// Removes every external load and pore pressure from `m`.
template <class Model> void clear_effects(Model& m) {
  m.clear_external_loads();
  m.clear_pore_pressures();
}

} // namespace fdem
