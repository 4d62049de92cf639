// Library version. CMakeLists.txt parses the three FDEM_VERSION_* macros below, so keep each on
// its own line in the form `#define FDEM_VERSION_<PART> <number>`.
#pragma once

#define FDEM_VERSION_MAJOR 0
#define FDEM_VERSION_MINOR 1
#define FDEM_VERSION_PATCH 0

#define FDEM_DETAIL_STRINGIZE_IMPL(x) #x
#define FDEM_DETAIL_STRINGIZE(x) FDEM_DETAIL_STRINGIZE_IMPL(x)

/// The version as a string literal, e.g. "0.1.0", built from the three macros above.
#define FDEM_VERSION_STRING                                                                        \
  FDEM_DETAIL_STRINGIZE(FDEM_VERSION_MAJOR)                                                        \
  "." FDEM_DETAIL_STRINGIZE(FDEM_VERSION_MINOR) "." FDEM_DETAIL_STRINGIZE(FDEM_VERSION_PATCH)

namespace fdem {

/// The library version, "MAJOR.MINOR.PATCH".
constexpr const char* version() noexcept { return FDEM_VERSION_STRING; }

} // namespace fdem
