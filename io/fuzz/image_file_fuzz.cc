// libFuzzer target for the image file readers (PNG, PGM, JPEG; monochrome
// and colour-to-grey): any input must give an image or a core::FileError,
// never a crash, hang, undefined behaviour, a huge allocation or an exit()
// from inside libpng or libjpeg. The readers take a path, so each input is
// written to one file of this process first.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_require.h"
#include "opticap/core/error.h"
#include "opticap/core/image.h"
#include "opticap/io/image_file.h"

using opticap::fuzz::Require;

namespace {

const std::filesystem::path& InputPath() {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("opticap_image_file_fuzz_" + std::to_string(getpid()));
  return path;
}

// What a read image must hold: pixels of its format, within its sides.
void RequireWellFormed(const opticap::core::Image& image) {
  Require(!image.Empty());
  Require(image.Width() > 0 && image.Height() > 0 && image.Width() <= 32768 && image.Height() <= 32768);
  Require(image.Bytes().size() == static_cast<std::size_t>(image.Width()) * static_cast<std::size_t>(image.Height()) *
                                      static_cast<std::size_t>(opticap::core::BytesPerPixel(image.Format())));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace opticap;
  {
    std::ofstream out(InputPath(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  bool monochrome = false;
  core::Image image;
  try {
    image = io::ReadImageFile(InputPath());
    monochrome = true;
    RequireWellFormed(image);
  } catch (const core::FileError&) {
    // A rejected file: the expected outcome for most inputs.
  }
  try {
    const core::Image grey = io::ReadGreyImageFile(InputPath());
    RequireWellFormed(grey);
    // A file read as monochrome reads the same as grey.
    if (monochrome) Require(grey == image);
  } catch (const core::FileError&) {
    Require(!monochrome);  // the grey reader accepts whatever the monochrome one does
  }
  return 0;
}
