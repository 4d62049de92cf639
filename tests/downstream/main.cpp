// Consumer check: prints fdem::version() and exits 0 only if it matches the expected version
// (the FDEM_VERSION_* macros, and FDEM_DOWNSTREAM_EXPECTED_VERSION when the build passes it).
#include <fdem/fdem.hpp>

#include <cstdio>
#include <cstring>

int main() {
  const char* v = fdem::version();
  std::printf("fdem %s\n", v);
  if (std::strcmp(v, FDEM_VERSION_STRING) != 0) {
    std::printf("mismatch: the FDEM_VERSION_* macros say %s\n", FDEM_VERSION_STRING);
    return 1;
  }
#ifdef FDEM_DOWNSTREAM_EXPECTED_VERSION
  if (std::strcmp(v, FDEM_DOWNSTREAM_EXPECTED_VERSION) != 0) {
    std::printf("mismatch: expected %s\n", FDEM_DOWNSTREAM_EXPECTED_VERSION);
    return 1;
  }
#endif
  return 0;
}
