#pragma once
// Where the bytes of a C3D file come from (internal to io): memory for
// ReadC3d and the fuzzer, an open file for C3dStreamReader.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <span>
#include <vector>

namespace opticap::io::internal {

class C3dByteSource {
 public:
  virtual ~C3dByteSource() = default;

  virtual std::uint64_t Size() const = 0;
  // Bytes [offset, offset + size), which must lie within Size(). The span
  // points into memory the source owns or into `scratch` (resized as
  // needed); it stays valid until the next Read with the same scratch.
  // Throws core::FileError when the file cannot be read.
  virtual std::span<const std::uint8_t> Read(std::uint64_t offset, std::size_t size,
                                             std::vector<std::uint8_t>& scratch) = 0;
  // The path (or display name) errors name.
  virtual const std::filesystem::path& Name() const = 0;
};

class C3dMemorySource : public C3dByteSource {
 public:
  C3dMemorySource(std::span<const std::uint8_t> bytes, std::filesystem::path name)
      : bytes_(bytes), name_(std::move(name)) {}

  std::uint64_t Size() const override { return bytes_.size(); }
  std::span<const std::uint8_t> Read(std::uint64_t offset, std::size_t size,
                                     std::vector<std::uint8_t>& scratch) override;
  const std::filesystem::path& Name() const override { return name_; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::filesystem::path name_;
};

class C3dFileSource : public C3dByteSource {
 public:
  // Opens `path`; throws core::FileError when it cannot.
  explicit C3dFileSource(const std::filesystem::path& path);

  std::uint64_t Size() const override { return size_; }
  std::span<const std::uint8_t> Read(std::uint64_t offset, std::size_t size,
                                     std::vector<std::uint8_t>& scratch) override;
  const std::filesystem::path& Name() const override { return path_; }
  // Reads bytes [offset, offset + size) into `destination`, which holds at
  // least `size` bytes.
  void ReadInto(std::uint64_t offset, std::size_t size, std::uint8_t* destination);

 private:
  std::filesystem::path path_;
  std::ifstream stream_;
  std::uint64_t size_ = 0;
};

// A whole file in memory, its bytes left uninitialised before the read.
class C3dFileBytes {
 public:
  explicit C3dFileBytes(std::size_t size)
      : bytes_(std::make_unique_for_overwrite<std::uint8_t[]>(size)), size_(size) {}

  std::uint8_t* data() { return bytes_.get(); }
  std::span<const std::uint8_t> span() const { return {bytes_.get(), size_}; }

 private:
  std::unique_ptr<std::uint8_t[]> bytes_;
  std::size_t size_;
};

// The whole of `path` in memory, read with one read of the file; throws
// core::FileError when it cannot be read.
C3dFileBytes ReadWholeFile(const std::filesystem::path& path);

}  // namespace opticap::io::internal
