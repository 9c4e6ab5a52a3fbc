#pragma once
// Bounds-checked reads from a piece of a C3D file (internal to io). Every
// read names the file position it wanted; reading past the piece throws a
// core::FileError that says what was being read.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "c3d_byte_order.h"

namespace opticap::io::internal {

// A name or label from the file, fit for a one-line message: bytes outside
// printable ASCII become '?'.
std::string C3dPrintable(std::string_view text);

class C3dBytes {
 public:
  // `bytes` are the file's bytes from `file_offset` on; `end_name` says in
  // error messages what their end is ("the end of the file" unless the piece
  // stops earlier).
  C3dBytes(std::span<const std::uint8_t> bytes, std::uint64_t file_offset,
           C3dNumberFormat format, const std::filesystem::path& name,
           std::string_view end_name = "the end of the file")
      : bytes_(bytes), file_offset_(file_offset), format_(format), name_(name),
        end_name_(end_name) {}

  std::size_t size() const { return bytes_.size(); }
  std::uint64_t file_offset() const { return file_offset_; }
  const C3dNumberFormat& format() const { return format_; }
  const std::filesystem::path& name() const { return name_; }
  std::string_view end_name() const { return end_name_; }

  bool Has(std::size_t position, std::size_t count) const {
    return position <= bytes_.size() && count <= bytes_.size() - position;
  }
  // Throws unless [position, position + count) lies in the piece.
  void Require(std::size_t position, std::size_t count, std::string_view what) const;

  std::uint8_t U8(std::size_t position, std::string_view what) const {
    Require(position, 1, what);
    return bytes_[position];
  }
  std::int8_t I8(std::size_t position, std::string_view what) const {
    return static_cast<std::int8_t>(U8(position, what));
  }
  std::uint16_t U16(std::size_t position, std::string_view what) const {
    Require(position, 2, what);
    return format_.U16(bytes_.data() + position);
  }
  std::int16_t I16(std::size_t position, std::string_view what) const {
    Require(position, 2, what);
    return format_.I16(bytes_.data() + position);
  }
  float F32(std::size_t position, std::string_view what) const {
    Require(position, 4, what);
    return format_.F32(bytes_.data() + position);
  }
  std::string Text(std::size_t position, std::size_t count, std::string_view what) const {
    Require(position, count, what);
    return std::string(reinterpret_cast<const char*>(bytes_.data() + position), count);
  }
  std::span<const std::uint8_t> Span(std::size_t position, std::size_t count,
                                     std::string_view what) const {
    Require(position, count, what);
    return bytes_.subspan(position, count);
  }

  // Throws core::FileError(name, problem).
  [[noreturn]] void Fail(const std::string& problem) const;

 private:
  std::span<const std::uint8_t> bytes_;
  std::uint64_t file_offset_;
  C3dNumberFormat format_;
  const std::filesystem::path& name_;
  std::string_view end_name_;
};

}  // namespace opticap::io::internal
