// libFuzzer target for the observation recording reader: any input must give
// its camera frames or a core::FileError, never a crash, hang, undefined
// behaviour or a huge allocation; what reads holds the reader's invariants,
// and its CSV export runs on it.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_require.h"
#include "opticap/core/error.h"
#include "opticap/io/observation_recording.h"

using opticap::fuzz::Require;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace opticap;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    io::ObservationRecordingReader reader(std::make_unique<std::istringstream>(bytes), "fuzz.ocob");
    const io::ObservationRecordingHeader& header = reader.Header();
    Require(!header.cameras.empty());
    std::vector<std::int64_t> last(header.cameras.size(), -1);
    core::CameraFrame frame;
    while (reader.Next(frame)) {
      const std::int32_t camera = frame.camera.value();
      Require(camera >= 0 && static_cast<std::size_t>(camera) < header.cameras.size());
      Require(frame.frame > last[static_cast<std::size_t>(camera)]);
      last[static_cast<std::size_t>(camera)] = frame.frame;
      Require(frame.timestamp_ns >= -1);
      Require(!frame.dropped || frame.centroids.empty());
      for (const core::Centroid& centroid : frame.centroids) {
        Require(std::isfinite(centroid.position_px.x()) && std::isfinite(centroid.position_px.y()));
        Require(centroid.diameter_px >= 0.0 && centroid.intensity >= 0.0);
        Require(centroid.roundness >= 0.0 && centroid.roundness <= 1.0);
      }
      Require(reader.Offset() <= static_cast<std::int64_t>(size));
    }
    Require(reader.Offset() == static_cast<std::int64_t>(size));

    // A recording that reads also exports.
    io::ObservationRecordingReader again(std::make_unique<std::istringstream>(bytes), "fuzz.ocob");
    std::ostringstream csv;
    io::WriteObservationCsv(again, csv);
    Require(csv.str().rfind("camera,frame,", 0) == 0);
  } catch (const core::FileError&) {
    // A rejected recording: the expected outcome for most inputs.
  }
  return 0;
}
