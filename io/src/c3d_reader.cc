#include "opticap/io/c3d_reader.h"

#include <algorithm>
#include <string>

#include "c3d_byte_source.h"
#include "c3d_frame_decoder.h"
#include "c3d_preamble.h"

namespace opticap::io {
namespace {

// Frames are decoded in chunks of about this many bytes of the data block.
constexpr std::size_t kDecodeChunkBytes = 8 * 1024;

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
  const std::size_t point_count = decoder.PointCount();
  const std::size_t analog_count = decoder.AnalogValueCount();
  std::vector<C3dPointSample>& points = file.data.points;
  std::vector<float>& analog = file.data.analog;
  if (frames == 0 || frame_bytes == 0) {
    points.resize(frames * point_count);
    analog.resize(frames * analog_count);
    return file;
  }
  points.reserve(frames * point_count);
  analog.reserve(frames * analog_count);

  std::vector<std::uint8_t> scratch;
  const std::span<const std::uint8_t> data =
      source.Read(preamble.layout.data_start, frames * frame_bytes, scratch);
  // A few frames at a time, decoded into buffers that stay in the cache and
  // then appended: a copy costs less than constructing the samples in place
  // before decoding over them.
  const std::size_t chunk_frames = std::max<std::size_t>(1, kDecodeChunkBytes / frame_bytes);
  std::vector<C3dPointSample> chunk_points(chunk_frames * point_count);
  std::vector<float> chunk_analog(chunk_frames * analog_count);
  internal::C3dWord4Tally tally;
  for (std::size_t first = 0; first < frames; first += chunk_frames) {
    const std::size_t count = std::min(chunk_frames, frames - first);
    const std::span<C3dPointSample> decoded_points(chunk_points.data(), count * point_count);
    const std::span<float> decoded_analog(chunk_analog.data(), count * analog_count);
    decoder.Decode(data.subspan(first * frame_bytes, count * frame_bytes), decoded_points,
                   decoded_analog, &tally);
    points.insert(points.end(), decoded_points.begin(), decoded_points.end());
    analog.insert(analog.end(), decoded_analog.begin(), decoded_analog.end());
  }
  WarnAboutWord4(tally, options, file.warnings);
  return file;
}

}  // namespace

C3dFile ReadC3d(const std::filesystem::path& path, const C3dReadOptions& options) {
  // One read of the whole file (fewer, larger reads cost less than a
  // bounded buffer refilled chunk by chunk), decoded from memory.
  const internal::C3dFileBytes bytes = internal::ReadWholeFile(path);
  internal::C3dMemorySource source(bytes.span(), path);
  return ReadFromSource(source, options);
}

C3dFile ReadC3dFromBytes(std::span<const std::uint8_t> bytes, std::string_view display_name,
                         const C3dReadOptions& options) {
  internal::C3dMemorySource source(bytes, std::filesystem::path(display_name));
  return ReadFromSource(source, options);
}

}  // namespace opticap::io
