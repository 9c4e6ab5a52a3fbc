#include "c3d_byte_source.h"

#include <cerrno>
#include <cstring>
#include <limits>
#include <string>

#include "opticap/core/error.h"

namespace opticap::io::internal {
namespace {

std::string SystemReason() {
  const int error = errno;
  return error != 0 ? std::string(std::strerror(error)) : std::string("read failed");
}

void CheckRange(const C3dByteSource& source, std::uint64_t offset, std::size_t size) {
  if (offset > source.Size() || size > source.Size() - offset) {
    throw core::FileError(source.Name(), "read of " + std::to_string(size) + " bytes at byte " +
                                             std::to_string(offset) +
                                             " runs past the end of the file");
  }
}

}  // namespace

std::span<const std::uint8_t> C3dMemorySource::Read(std::uint64_t offset, std::size_t size,
                                                    std::vector<std::uint8_t>&) {
  CheckRange(*this, offset, size);
  return bytes_.subspan(static_cast<std::size_t>(offset), size);
}

C3dFileSource::C3dFileSource(const std::filesystem::path& path) : path_(path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw core::FileError(path, "is a directory, not a C3D file");
  }
  errno = 0;
  stream_.open(path, std::ios::binary);
  if (!stream_) throw core::FileError(path, "cannot open: " + SystemReason());
  stream_.seekg(0, std::ios::end);
  const std::streamoff end = stream_.tellg();
  if (end < 0) throw core::FileError(path, "cannot tell the file size");
  size_ = static_cast<std::uint64_t>(end);
  stream_.seekg(0, std::ios::beg);
}

std::span<const std::uint8_t> C3dFileSource::Read(std::uint64_t offset, std::size_t size,
                                                  std::vector<std::uint8_t>& scratch) {
  CheckRange(*this, offset, size);
  scratch.resize(size);
  ReadInto(offset, size, scratch.data());
  return std::span<const std::uint8_t>(scratch.data(), size);
}

void C3dFileSource::ReadInto(std::uint64_t offset, std::size_t size, std::uint8_t* destination) {
  CheckRange(*this, offset, size);
  stream_.clear();
  stream_.seekg(static_cast<std::streamoff>(offset), std::ios::beg);
  errno = 0;
  stream_.read(reinterpret_cast<char*>(destination), static_cast<std::streamsize>(size));
  if (static_cast<std::size_t>(stream_.gcount()) != size) {
    throw core::FileError(path_, "cannot read " + std::to_string(size) + " bytes at byte " +
                                     std::to_string(offset) + ": " + SystemReason());
  }
}

C3dFileBytes ReadWholeFile(const std::filesystem::path& path) {
  C3dFileSource source(path);
  if (source.Size() > std::numeric_limits<std::size_t>::max()) {
    throw core::FileError(path, "is too large to read into memory");
  }
  const auto size = static_cast<std::size_t>(source.Size());
  C3dFileBytes bytes(size);
  if (size > 0) source.ReadInto(0, size, bytes.data());
  return bytes;
}

}  // namespace opticap::io::internal
