// libFuzzer target of the scene-file reader (scripts/fuzz_scene.sh): any bytes are parsed as a
// scene file and, when they parse, the scene is validated and its blocks estimated as `fdem check`
// would before building; bytes with a [tilt] table are also read as a tilt file (`fdem tilt`). A
// refusal (scene_file_error, invalid_parameter) is the right answer to bad input; any other
// exception, a crash, a sanitizer report, a leak or a hang is a defect. FDEM_FUZZ_VERBOSE=1 prints
// each refusal (to check that a corpus file parses).
#include "fdem/io/scene_file.hpp"
#include "fdem/io/tilt_file.hpp"
#include "fdem/scene/resolve.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

namespace {
template <class F> void refused_or_fine(F&& f) {
  try {
    f();
  } catch (const fdem::invalid_parameter& e) { // scene_file_error is one
    if (std::getenv("FDEM_FUZZ_VERBOSE")) std::fprintf(stderr, "refused: %s\n", e.what());
  }
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  refused_or_fine([&] {
    const auto doc = fdem::io::parse_scene_string(text, "fuzz.toml");
    fdem::validate(doc.scene);
    (void)fdem::runs_plane_strain(doc.scene);
  });
  if (text.find("[tilt]") != std::string_view::npos)
    refused_or_fine([&] { (void)fdem::io::parse_tilt_string(text, "fuzz.toml"); });
  return 0;
}
