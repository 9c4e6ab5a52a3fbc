// libFuzzer target for the rig file reader. Any input must give a rig or a
// core::FileError, never a crash, hang or undefined behaviour; a rig that
// reads must pass its own checks, and what the writer makes of it must read
// back to the same text.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_require.h"
#include "opticap/core/error.h"
#include "opticap/io/rig_file.h"

using opticap::fuzz::Require;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace opticap;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  core::Rig rig;
  try {
    rig = io::ParseRigToml(text, "fuzz.toml");
  } catch (const core::FileError&) {
    return 0;
  }
  Require(!rig.cameras.empty());
  rig.Check();  // throws (and so fails the run) when the reader let a bad rig through
  const std::string written = io::FormatRigToml(rig);
  const core::Rig again = io::ParseRigToml(written, "rewritten.toml");
  Require(io::FormatRigToml(again) == written);
  return 0;
}
