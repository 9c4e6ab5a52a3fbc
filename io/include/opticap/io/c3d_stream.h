#pragma once
// Reading a C3D file frame by frame. The header and parameter section are
// read on opening; frames are then decoded on demand from the open file, a
// bounded chunk at a time, so memory does not grow with the file. The
// samples are exactly those ReadC3d gives (both use one frame decoder).

#include <filesystem>
#include <memory>
#include <vector>

#include "opticap/io/c3d_file.h"
#include "opticap/io/c3d_reader.h"

namespace opticap::io {

// One frame of the data block.
struct C3dFrame {
  int index = 0;         // 0-based position in the data block
  int frame_number = 0;  // C3dFile::FirstFrame() + index
  std::vector<C3dPointSample> points;  // one per point, POINT:LABELS order
  std::vector<float> analog;           // samples per frame × channels, channels inner
};

class C3dStreamReader {
 public:
  // Opens `path` and reads everything before the data block. Throws
  // core::FileError as ReadC3d does.
  explicit C3dStreamReader(const std::filesystem::path& path, const C3dReadOptions& options = {});
  ~C3dStreamReader();
  C3dStreamReader(C3dStreamReader&&) noexcept;
  C3dStreamReader& operator=(C3dStreamReader&&) noexcept;

  // Header, parameters, events and warnings; data holds the counts but no
  // samples.
  const C3dFile& Metadata() const;
  int FrameCount() const;
  int NextFrame() const;  // index of the frame ReadFrame gives next

  // Decodes the next frame into `frame` (reusing its storage); false, with
  // `frame` untouched, once every frame has been read. Throws
  // core::FileError when the file cannot be read.
  bool ReadFrame(C3dFrame& frame);
  // Makes `frame_index` (0 .. FrameCount()) the next frame to read. Throws
  // core::FileError for an index outside that range.
  void Seek(int frame_index);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace opticap::io
