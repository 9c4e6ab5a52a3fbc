#pragma once
// Writing a file so that it is never seen half-written: the content goes to a
// temporary file beside the target, which is then renamed over it. A reader
// (or a crash) sees either the old file or the complete new one.

#include <filesystem>
#include <functional>
#include <ostream>

namespace opticap::io {

// Calls `write` with a binary stream onto "<path>.tmp-<random>" in the folder
// of `path`, flushes it to disk and renames it to `path`, replacing any file
// of that name. When `write` throws, the stream fails or the rename fails,
// the temporary file is removed and the old file at `path` (if any) is left
// as it was. Errors: core::FileError naming `path`; anything else `write`
// throws becomes one (a core::FileError it throws is passed on unchanged).
void WriteFileAtomically(const std::filesystem::path& path,
                         std::function<void(std::ostream&)> write);

}  // namespace opticap::io
