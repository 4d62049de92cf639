// Argument checks that throw with a message naming the bad value, so that bad input never turns
// into a NaN, a hang or a silent wrong answer deep inside a run.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fdem {

/// Thrown for a parameter that is out of its domain; what() names the parameter and its value.
class invalid_parameter : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

namespace detail {

template <class T> std::string describe(const char* name, const T& value, const char* expected) {
  std::ostringstream os;
  os.precision(17);
  os << "fdem: " << name << " = " << value << " is invalid: " << expected;
  return os.str();
}

/// Throws invalid_parameter unless `ok`; the message names `name`, `value` and what was expected.
template <class T> void require(bool ok, const char* name, const T& value, const char* expected) {
  if (!ok) throw invalid_parameter(describe(name, value, expected));
}

inline void require_finite(const char* name, double v) {
  require(std::isfinite(v), name, v, "must be finite");
}
inline void require_positive(const char* name, double v) {
  require(std::isfinite(v) && v > 0.0, name, v, "must be finite and > 0");
}
inline void require_non_negative(const char* name, double v) {
  require(std::isfinite(v) && v >= 0.0, name, v, "must be finite and >= 0");
}

} // namespace detail
} // namespace fdem
