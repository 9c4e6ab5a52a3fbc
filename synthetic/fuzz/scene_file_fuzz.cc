// libFuzzer target for the scene file parser. Any input must give a scene
// or a core::FileError naming the file, never a crash, hang or undefined
// behaviour; a scene that reads must pass its own checks, and what the
// writer makes of it must read back to the same text.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_require.h"
#include "opticap/core/error.h"
#include "opticap/synthetic/scene_file.h"

using opticap::fuzz::Require;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace opticap;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  synthetic::Scene scene;
  try {
    scene = synthetic::ParseSceneToml(text, "fuzz.toml");
  } catch (const core::FileError& error) {
    Require(std::string_view(error.what()).find("fuzz.toml") != std::string_view::npos);
    return 0;
  }
  scene.Check();  // throws (and so fails the run) when the reader let a bad scene through
  const std::string written = synthetic::FormatSceneToml(scene);
  const synthetic::Scene again = synthetic::ParseSceneToml(written, "rewritten.toml");
  Require(synthetic::FormatSceneToml(again) == written);
  return 0;
}
