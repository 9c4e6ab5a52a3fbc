#include "opticap/io/c3d_stream.h"

#include <algorithm>
#include <string>

#include "c3d_byte_source.h"
#include "c3d_frame_decoder.h"
#include "c3d_preamble.h"
#include "opticap/core/error.h"

namespace opticap::io {
namespace {

// Frames are read from the file in chunks of about this many bytes.
constexpr std::size_t kReadChunkBytes = 256 * 1024;

}  // namespace

struct C3dStreamReader::State {
  State(const std::filesystem::path& path, const C3dReadOptions& options)
      : source(path),
        preamble(internal::ReadC3dPreamble(source)),
        decoder(preamble.layout, preamble.file.processor, options),
        first_frame(preamble.file.FirstFrame()) {}

  internal::C3dFileSource source;
  internal::C3dPreamble preamble;
  internal::C3dFrameDecoder decoder;
  int first_frame;
  int next = 0;
  // The chunk in memory: frames [chunk_first, chunk_first + chunk_frames).
  int chunk_first = 0;
  int chunk_frames = 0;
  std::span<const std::uint8_t> chunk;
  std::vector<std::uint8_t> scratch;
};

C3dStreamReader::C3dStreamReader(const std::filesystem::path& path, const C3dReadOptions& options)
    : state_(std::make_unique<State>(path, options)) {}

C3dStreamReader::~C3dStreamReader() = default;
C3dStreamReader::C3dStreamReader(C3dStreamReader&&) noexcept = default;
C3dStreamReader& C3dStreamReader::operator=(C3dStreamReader&&) noexcept = default;

const C3dFile& C3dStreamReader::Metadata() const { return state_->preamble.file; }

int C3dStreamReader::FrameCount() const { return state_->preamble.file.data.frame_count; }

int C3dStreamReader::NextFrame() const { return state_->next; }

bool C3dStreamReader::ReadFrame(C3dFrame& frame) {
  State& s = *state_;
  if (s.next >= FrameCount()) return false;
  const std::size_t frame_bytes = s.decoder.FrameBytes();
  if (frame_bytes > 0 && (s.next < s.chunk_first || s.next >= s.chunk_first + s.chunk_frames)) {
    const int per_chunk = static_cast<int>(std::max<std::size_t>(1, kReadChunkBytes / frame_bytes));
    s.chunk_first = s.next;
    s.chunk_frames = std::min(per_chunk, FrameCount() - s.next);
    s.chunk = s.source.Read(
        s.preamble.layout.data_start + static_cast<std::uint64_t>(s.next) * frame_bytes,
        static_cast<std::size_t>(s.chunk_frames) * frame_bytes, s.scratch);
  }
  frame.index = s.next;
  frame.frame_number = s.first_frame + s.next;
  frame.points.resize(s.decoder.PointCount());
  frame.analog.resize(s.decoder.AnalogValueCount());
  if (frame_bytes > 0) {
    const std::size_t offset = static_cast<std::size_t>(s.next - s.chunk_first) * frame_bytes;
    s.decoder.Decode(s.chunk.subspan(offset, frame_bytes), frame.points, frame.analog);
  }
  ++s.next;
  return true;
}

void C3dStreamReader::Seek(int frame_index) {
  if (frame_index < 0 || frame_index > FrameCount()) {
    throw core::FileError(state_->source.Name(), "cannot seek to frame index " +
                                                     std::to_string(frame_index) + " of " +
                                                     std::to_string(FrameCount()) + " frames");
  }
  state_->next = frame_index;
}

}  // namespace opticap::io
