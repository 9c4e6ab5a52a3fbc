#include "opticap/io/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <exception>
#include <fstream>
#include <random>
#include <string>
#include <system_error>

#if __has_include(<fcntl.h>) && __has_include(<unistd.h>)
#include <fcntl.h>
#include <unistd.h>
#define OPTICAP_HAS_FSYNC 1
#endif

#include "opticap/core/error.h"

namespace opticap::io {
namespace {

std::string RandomSuffix() {
  std::random_device device;
  std::uniform_int_distribution<unsigned> digit(0, 15);
  std::string suffix;
  for (int i = 0; i < 12; ++i) suffix.push_back("0123456789abcdef"[digit(device)]);
  return suffix;
}

// Pushes the temporary file's content to the disk before the rename, so that
// a crash right after the rename cannot leave an empty file in place.
void SyncToDisk(const std::filesystem::path& path) {
#ifdef OPTICAP_HAS_FSYNC
  const int descriptor = ::open(path.c_str(), O_RDONLY);
  if (descriptor < 0) return;
  ::fsync(descriptor);
  ::close(descriptor);
#else
  (void)path;
#endif
}

}  // namespace

AtomicFileStream::AtomicFileStream(std::filesystem::path path)
    : AtomicFileStream(std::move(path), ".tmp-" + RandomSuffix()) {}

AtomicFileStream::AtomicFileStream(std::filesystem::path path, std::string_view temporary_suffix)
    : path_(std::move(path)) {
  if (path_.empty()) throw core::FileError(path_, "no file name given");
  const std::filesystem::path folder = path_.parent_path().empty()
                                           ? std::filesystem::path(".")
                                           : path_.parent_path();
  std::error_code status;
  if (!std::filesystem::is_directory(folder, status)) {
    throw core::FileError(path_, "folder " + folder.string() + " does not exist");
  }
  if (std::filesystem::is_directory(path_, status)) {
    throw core::FileError(path_, "is a folder, not a file");
  }
  temporary_path_ = path_.string() + std::string(temporary_suffix);
  stream_.open(temporary_path_, std::ios::binary | std::ios::trunc);
  if (!stream_) {
    const int error = errno;
    throw core::FileError(path_, "cannot create a temporary file in " + folder.string() + ": " +
                                     std::strerror(error));
  }
}

AtomicFileStream::~AtomicFileStream() {
  if (committed_) return;
  stream_.close();
  std::error_code ignored;
  std::filesystem::remove(temporary_path_, ignored);
}

void AtomicFileStream::Commit() {
  stream_.flush();
  if (!stream_) throw core::FileError(path_, "writing failed (disk full?)");
  stream_.close();
  if (stream_.fail()) throw core::FileError(path_, "writing failed (disk full?)");
  SyncToDisk(temporary_path_);
  std::error_code status;
  std::filesystem::rename(temporary_path_, path_, status);
  if (status) throw core::FileError(path_, "cannot replace the file: " + status.message());
  committed_ = true;
}

void WriteFileAtomically(const std::filesystem::path& path,
                         std::function<void(std::ostream&)> write) {
  AtomicFileStream file(path);
  try {
    write(file.Stream());
  } catch (const core::FileError&) {
    throw;
  } catch (const std::exception& exception) {
    throw core::FileError(path, exception.what());
  }
  file.Commit();
}

}  // namespace opticap::io
