#include <fdem/fdem.hpp>

#include <catch2/catch.hpp>

#include <string>

TEST_CASE("version() matches the FDEM_VERSION_* macros", "[version]") {
  const std::string expected = std::to_string(FDEM_VERSION_MAJOR) + "." +
                               std::to_string(FDEM_VERSION_MINOR) + "." +
                               std::to_string(FDEM_VERSION_PATCH);
  CHECK(std::string(fdem::version()) == expected);
  CHECK(std::string(FDEM_VERSION_STRING) == expected);
}

TEST_CASE("version() is a constant expression", "[version]") {
  constexpr const char* v = fdem::version();
  static_assert(v[0] >= '0' && v[0] <= '9', "version() starts with a digit");
  CHECK(std::string(v).find('.') != std::string::npos);
}
