// What the limit-equilibrium tests share: degrees, and the message of the invalid_parameter a
// call throws.
#pragma once

#include "fdem/detail/require.hpp"

#include <string>

namespace lem_test {

constexpr double deg = 3.14159265358979323846 / 180.0;

/// what() of the invalid_parameter that f() throws, or a marker saying it threw none.
template <class F> std::string thrown_message(F&& f) {
  try {
    f();
  } catch (const fdem::invalid_parameter& e) {
    return e.what();
  }
  return "<no invalid_parameter thrown>";
}

} // namespace lem_test
