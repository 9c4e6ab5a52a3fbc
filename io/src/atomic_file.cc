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

class TemporaryFile {
 public:
  explicit TemporaryFile(std::filesystem::path path) : path_(std::move(path)) {}
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile() {
    if (!path_.empty()) {
      std::error_code ignored;
      std::filesystem::remove(path_, ignored);
    }
  }
  const std::filesystem::path& path() const { return path_; }
  void Release() { path_.clear(); }

 private:
  std::filesystem::path path_;
};

}  // namespace

void WriteFileAtomically(const std::filesystem::path& path,
                         std::function<void(std::ostream&)> write) {
  if (path.empty()) throw core::FileError(path, "no file name given");
  const std::filesystem::path folder = path.parent_path().empty()
                                           ? std::filesystem::path(".")
                                           : path.parent_path();
  std::error_code status;
  if (!std::filesystem::is_directory(folder, status)) {
    throw core::FileError(path, "folder " + folder.string() + " does not exist");
  }
  if (std::filesystem::is_directory(path, status)) {
    throw core::FileError(path, "is a folder, not a file");
  }

  TemporaryFile temporary(path.string() + ".tmp-" + RandomSuffix());
  {
    std::ofstream stream(temporary.path(), std::ios::binary | std::ios::trunc);
    if (!stream) {
      const int error = errno;
      throw core::FileError(path, "cannot create a temporary file in " + folder.string() + ": " +
                                      std::strerror(error));
    }
    try {
      write(stream);
    } catch (const core::FileError&) {
      throw;
    } catch (const std::exception& exception) {
      throw core::FileError(path, exception.what());
    }
    stream.flush();
    if (!stream) throw core::FileError(path, "writing failed (disk full?)");
    stream.close();
    if (stream.fail()) throw core::FileError(path, "writing failed (disk full?)");
  }
  SyncToDisk(temporary.path());

  std::filesystem::rename(temporary.path(), path, status);
  if (status) throw core::FileError(path, "cannot replace the file: " + status.message());
  temporary.Release();
}

}  // namespace opticap::io
