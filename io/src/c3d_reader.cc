#include "opticap/io/c3d_reader.h"

#include <string>

#include "c3d_byte_source.h"
#include "c3d_frame_decoder.h"
#include "c3d_preamble.h"

namespace opticap::io {
namespace {

void WarnAboutWord4(const internal::C3dWord4Tally& tally, const C3dReadOptions& options,
                    std::vector<C3dWarning>& warnings) {
  if (tally.unsigned_minus_one > 0) {
    warnings.push_back(
        {std::to_string(tally.unsigned_minus_one) +
         " float samples carry a fourth word whose low 16 bits are 0x8000 or more (-1 stored as "
         "65535.0 by some writers); " +
         (options.lenient_missing ? std::string("read as missing (lenient_missing)")
                                  : std::string("the C3D rule keeps them valid; lenient_missing "
                                                "reads them as missing"))});
  }
  if (options.lenient_missing && tally.lenient_missing > tally.unsigned_minus_one) {
    warnings.push_back({std::to_string(tally.lenient_missing) +
                        " samples valid by the C3D rule were read as missing (lenient_missing)"});
  }
  if (tally.not_integral > 0) {
    warnings.push_back({std::to_string(tally.not_integral) +
                        " valid float samples have a fourth word that is no integer in "
                        "-32768..65535; their residual is unknown (-1) and camera mask 0"});
  }
}

C3dFile ReadFromSource(internal::C3dByteSource& source, const C3dReadOptions& options) {
  internal::C3dPreamble preamble = internal::ReadC3dPreamble(source);
  C3dFile file = std::move(preamble.file);
  const internal::C3dFrameDecoder decoder(preamble.layout, file.processor, options);

  // The layout only counts frames that lie wholly in the file, so these
  // sizes are bounded by the file size.
  const std::size_t frames = static_cast<std::size_t>(file.data.frame_count);
  const std::size_t frame_bytes = decoder.FrameBytes();
  file.data.points.resize(frames * decoder.PointCount());
  file.data.analog.resize(frames * decoder.AnalogValueCount());
  if (frames == 0 || frame_bytes == 0) return file;

  std::vector<std::uint8_t> scratch;
  const std::span<const std::uint8_t> data =
      source.Read(preamble.layout.data_start, frames * frame_bytes, scratch);
  internal::C3dWord4Tally tally;
  const std::span<C3dPointSample> points(file.data.points);
  const std::span<float> analog(file.data.analog);
  for (std::size_t i = 0; i < frames; ++i) {
    decoder.Decode(data.subspan(i * frame_bytes, frame_bytes),
                   points.subspan(i * decoder.PointCount(), decoder.PointCount()),
                   analog.subspan(i * decoder.AnalogValueCount(), decoder.AnalogValueCount()),
                   &tally);
  }
  WarnAboutWord4(tally, options, file.warnings);
  return file;
}

}  // namespace

C3dFile ReadC3d(const std::filesystem::path& path, const C3dReadOptions& options) {
  const std::vector<std::uint8_t> bytes = internal::ReadWholeFile(path);
  internal::C3dMemorySource source(bytes, path);
  return ReadFromSource(source, options);
}

C3dFile ReadC3dFromBytes(std::span<const std::uint8_t> bytes, std::string_view display_name,
                         const C3dReadOptions& options) {
  internal::C3dMemorySource source(bytes, std::filesystem::path(display_name));
  return ReadFromSource(source, options);
}

}  // namespace opticap::io
