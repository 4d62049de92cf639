// Observers in the style of Boost.Odeint: callables that `relax` hands the model and a summary
// at each convergence check. A null observer costs nothing; several compose into one.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <tuple>
#include <utility>
#include <vector>

namespace fdem {

/// What a relaxation looks like at a convergence check.
struct observation {
  long step = 0;               ///< steps taken in this relaxation
  double time = 0.0;           ///< model time [s]
  double ratio = 0.0;          ///< unbalanced-force ratio R
  double kinetic_energy = 0;   ///< [J] (per metre in plane strain)
  double max_displacement = 0; ///< largest block displacement since the stage began [m]
};

/// Does nothing and is skipped at compile time.
struct null_observer {
  template <class Model> void operator()(const Model&, const observation&) const {}
};

template <class T> struct is_null_observer : std::false_type {};
template <> struct is_null_observer<null_observer> : std::true_type {};

/// Records the kinetic-energy history (step, energy).
struct kinetic_energy_history {
  std::vector<std::pair<long, double>> samples;
  template <class Model> void operator()(const Model&, const observation& o) {
    samples.emplace_back(o.step, o.kinetic_energy);
  }
};

/// Records one block's displacement at each check.
struct block_monitor {
  int block = 0;
  std::vector<std::pair<double, Eigen::VectorXd>> samples; ///< (time, displacement)
  explicit block_monitor(int b) : block(b) {}
  template <class Model> void operator()(const Model& m, const observation& o) {
    samples.emplace_back(o.time, Eigen::VectorXd(m.displacement(block)));
  }
};

/// Calls a user function f(model, observation) at each check.
template <class F> struct callback_observer {
  F f;
  template <class Model> void operator()(const Model& m, const observation& o) { f(m, o); }
};
template <class F> callback_observer<F> make_callback(F f) { return {std::move(f)}; }

/// Several observers called in order; hold references so the caller keeps the records.
template <class... Obs> struct observer_list {
  std::tuple<Obs&...> list;
  template <class Model> void operator()(const Model& m, const observation& o) {
    std::apply([&](auto&... ob) { (ob(m, o), ...); }, list);
  }
};
template <class... Obs> observer_list<Obs...> observers(Obs&... obs) { return {{obs...}}; }

} // namespace fdem
