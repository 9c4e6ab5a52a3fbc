// libFuzzer entry point for the C3D reader: any input must give a C3dFile
// or a core::Error, never a crash, hang, undefined behaviour or a huge
// allocation.

#include <cstddef>
#include <cstdint>
#include <span>

#include "opticap/core/error.h"
#include "opticap/io/c3d_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  opticap::io::C3dReadOptions options;
  options.lenient_missing = size % 2 == 1;
  try {
    const opticap::io::C3dFile file =
        opticap::io::ReadC3dFromBytes(std::span<const std::uint8_t>(data, size), "fuzz.c3d", options);
    // The derived accessors walk the parameters too.
    (void)file.PointLabels();
    (void)file.PointDescriptions();
    (void)file.AnalogLabels();
    (void)file.PointUnits();
    (void)file.PointRateHz();
    (void)file.AnalogRateHz();
    (void)file.FirstFrame();
  } catch (const opticap::core::Error&) {
    // A rejected file: the expected outcome for most inputs.
  }
  return 0;
}
