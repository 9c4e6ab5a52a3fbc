#pragma once
// Writing a file so that it is never seen half-written: the content goes to a
// temporary file beside the target, which is then renamed over it. A reader
// (or a crash) sees either the old file or the complete new one.

#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <string_view>

namespace opticap::io {

// Calls `write` with a binary stream onto "<path>.tmp-<random>" in the folder
// of `path`, flushes it to disk and renames it to `path`, replacing any file
// of that name. When `write` throws, the stream fails or the rename fails,
// the temporary file is removed and the old file at `path` (if any) is left
// as it was. Errors: core::FileError naming `path`; anything else `write`
// throws becomes one (a core::FileError it throws is passed on unchanged).
void WriteFileAtomically(const std::filesystem::path& path,
                         std::function<void(std::ostream&)> write);

// The same for a file written bit by bit over a longer run (a CSV filled
// frame after frame): Stream() writes to the temporary file, Commit() flushes
// it and renames it to `path`. Destroyed without Commit (an exception on the
// way), it removes the temporary file and leaves `path` as it was.
class AtomicFileStream {
 public:
  // Throws core::FileError naming `path` when the folder is missing, `path`
  // is a folder, or the temporary file cannot be created.
  explicit AtomicFileStream(std::filesystem::path path);
  // The same with the temporary file "<path><temporary_suffix>", for a
  // format whose documentation names it (frame recordings: "<path>.tmp").
  AtomicFileStream(std::filesystem::path path, std::string_view temporary_suffix);
  ~AtomicFileStream();
  AtomicFileStream(const AtomicFileStream&) = delete;
  AtomicFileStream& operator=(const AtomicFileStream&) = delete;

  std::ostream& Stream() { return stream_; }
  const std::filesystem::path& Path() const { return path_; }
  // Throws core::FileError when writing failed (disk full) or the rename fails.
  void Commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temporary_path_;
  std::ofstream stream_;
  bool committed_ = false;
};

}  // namespace opticap::io
