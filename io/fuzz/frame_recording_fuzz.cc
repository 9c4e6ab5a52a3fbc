// libFuzzer target for the frame recording reader: any input must give its
// records or a core::FileError, never a crash, hang, undefined behaviour or
// a huge allocation; what reads holds the reader's invariants.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_require.h"
#include "opticap/core/error.h"
#include "opticap/io/frame_recording.h"

using opticap::fuzz::Require;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace opticap;
  auto stream = std::make_unique<std::istringstream>(std::string(reinterpret_cast<const char*>(data), size));
  try {
    io::FrameRecordingReader reader(std::move(stream), "fuzz.ocfr");
    const io::FrameRecordingHeader& header = reader.Header();
    Require(!header.cameras.empty());
    std::vector<std::int64_t> last(header.cameras.size(), -1);
    io::FrameRecord record;
    while (reader.Next(record)) {
      Require(record.camera_index >= 0 && static_cast<std::size_t>(record.camera_index) < header.cameras.size());
      const io::FrameRecordingCamera& camera = header.cameras[static_cast<std::size_t>(record.camera_index)];
      Require(record.frame_index > last[static_cast<std::size_t>(record.camera_index)]);
      last[static_cast<std::size_t>(record.camera_index)] = record.frame_index;
      Require(record.timestamp_ns >= -1);
      Require(record.dropped ? record.image.Empty()
                             : record.image.Size() == camera.image_size && record.image.Format() == camera.pixel_format);
      Require(reader.Offset() <= static_cast<std::int64_t>(size));
    }
    Require(reader.Offset() == static_cast<std::int64_t>(size));
  } catch (const core::FileError&) {
    // A rejected recording: the expected outcome for most inputs.
  }
  return 0;
}
