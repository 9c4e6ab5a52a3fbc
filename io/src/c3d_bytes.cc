#include "c3d_bytes.h"

#include "opticap/core/error.h"

namespace opticap::io::internal {

std::string C3dPrintable(std::string_view text) {
  std::string printable(text);
  for (char& c : printable) {
    if (c < 0x20 || c > 0x7E) c = '?';
  }
  return printable;
}

void C3dBytes::Require(std::size_t position, std::size_t count, std::string_view what) const {
  if (Has(position, count)) return;
  Fail(std::string(what) + " at byte " + std::to_string(file_offset_ + position) +
       " runs past " + std::string(end_name_) + " (byte " +
       std::to_string(file_offset_ + bytes_.size()) + ")");
}

void C3dBytes::Fail(const std::string& problem) const { throw core::FileError(name_, problem); }

}  // namespace opticap::io::internal
