// libFuzzer target for the body template file reader. Any input must give a
// template or a core::FileError, never a crash, hang or undefined behaviour;
// a template that reads must pass its own checks, and what the writer makes
// of it must read back to the same text.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_require.h"
#include "opticap/core/error.h"
#include "opticap/io/body_template_file.h"

using opticap::fuzz::Require;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace opticap;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  core::BodyTemplate body;
  try {
    body = io::ParseBodyTemplateToml(text, "fuzz.toml");
  } catch (const core::FileError&) {
    return 0;
  }
  Require(body.skeleton.JointCount() > 0);
  body.Check();  // throws (and so fails the run) when the reader let a bad template through
  const std::string written = io::FormatBodyTemplateToml(body);
  const core::BodyTemplate again = io::ParseBodyTemplateToml(written, "rewritten.toml");
  Require(io::FormatBodyTemplateToml(again) == written);
  return 0;
}
