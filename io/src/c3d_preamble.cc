#include "c3d_preamble.h"

#include <algorithm>
#include <set>
#include <string>

#include "c3d_bytes.h"
#include "c3d_events.h"
#include "c3d_header.h"
#include "c3d_parameter_section.h"
#include "opticap/core/error.h"

namespace opticap::io::internal {
namespace {

// Records start before the data start, but the last one may run on into the
// data block (sample files do): this much past it is read with the section.
constexpr std::uint64_t kParameterRunOn = 1 << 20;

std::string Hex(unsigned value) {
  static constexpr char kDigits[] = "0123456789abcdef";
  return std::string("0x") + kDigits[(value >> 4) & 0xF] + kDigits[value & 0xF];
}

void WarnAboutLabels(const C3dFile& file, std::vector<C3dWarning>& warnings) {
  const std::vector<std::string> labels = file.PointLabels();
  std::set<std::string> seen;
  std::set<std::string> duplicates;
  std::size_t blank = 0;
  for (const std::string& label : labels) {
    if (label.find_first_not_of(' ') == std::string::npos) {
      ++blank;
    } else if (!seen.insert(label).second) {
      duplicates.insert(label);
    }
  }
  if (!duplicates.empty()) {
    constexpr std::size_t kListed = 20;
    std::string list;
    std::size_t listed = 0;
    for (const std::string& label : duplicates) {
      if (listed++ == kListed) break;
      if (!list.empty()) list += ", ";
      list += C3dPrintable(label);
    }
    if (duplicates.size() > kListed) {
      list += " and " + std::to_string(duplicates.size() - kListed) + " more";
    }
    warnings.push_back({"duplicate point labels: " + list});
  }
  if (blank > 0 && file.Find("POINT", "LABELS") != nullptr) {
    warnings.push_back({std::to_string(blank) + " point(s) have a blank label"});
  }
  if (const C3dParameter* raw = file.Find("POINT", "LABELS");
      raw != nullptr && raw->chars.find('\0') != std::string::npos) {
    warnings.push_back({"POINT:LABELS are padded with NUL bytes instead of blanks"});
  }
}

}  // namespace

C3dPreamble ReadC3dPreamble(C3dByteSource& source) {
  const std::filesystem::path& name = source.Name();
  const std::uint64_t size = source.Size();
  if (size < kC3dBlockBytes) {
    throw core::FileError(name, "is " + std::to_string(size) +
                                    " bytes long, shorter than the 512-byte C3D header");
  }
  C3dPreamble preamble;
  C3dFile& file = preamble.file;
  std::vector<C3dWarning>& warnings = file.warnings;

  std::vector<std::uint8_t> header_scratch;
  const std::span<const std::uint8_t> header_bytes = source.Read(0, kC3dBlockBytes, header_scratch);
  if (header_bytes[1] != kC3dKeyByte) {
    throw core::FileError(name, "is not a C3D file (byte 2 is " + Hex(header_bytes[1]) +
                                    ", C3D files hold 0x50)");
  }
  const unsigned parameter_block = header_bytes[0];
  const std::uint64_t parameter_start = (std::uint64_t{parameter_block} - 1) * kC3dBlockBytes;
  if (parameter_block == 0 || parameter_start + 4 > size) {
    throw core::FileError(name, "parameter section block " + std::to_string(parameter_block) +
                                    " lies outside the file (" + std::to_string(size) + " bytes)");
  }
  std::vector<std::uint8_t> section_scratch;
  const std::span<const std::uint8_t> section_start =
      source.Read(parameter_start, 4, section_scratch);
  const std::uint8_t processor_byte = section_start[3];
  const std::uint8_t declared_blocks = section_start[2];
  if (!IsC3dProcessorByte(processor_byte)) {
    throw core::FileError(name, "parameter section names processor type " +
                                    std::to_string(processor_byte) +
                                    "; C3D knows 84 (Intel), 85 (DEC) and 86 (SGI/MIPS)");
  }
  file.processor = static_cast<C3dProcessor>(processor_byte);
  const C3dNumberFormat format(file.processor);

  file.header = DecodeC3dHeader(C3dBytes(header_bytes, 0, format, name), warnings);

  // Parameter records are read while they start before the data.
  const std::uint64_t data_block = file.header.data_start_block;
  const bool data_start_usable =
      data_block > parameter_block && (data_block - 1) * kC3dBlockBytes <= size;
  const std::uint64_t record_bound = data_start_usable ? (data_block - 1) * kC3dBlockBytes : size;
  const std::uint64_t window_end = std::min(size, record_bound + kParameterRunOn);
  const std::span<const std::uint8_t> section_bytes = source.Read(
      parameter_start, static_cast<std::size_t>(window_end - parameter_start), section_scratch);
  const C3dBytes section(section_bytes, parameter_start, format, name,
                         window_end == size ? "the end of the file"
                                            : "1 MiB past the data start");
  C3dParameterSection parameters = ParseC3dParameterSection(
      section, static_cast<std::size_t>(record_bound - parameter_start), warnings);
  const std::uint64_t declared_end = parameter_start + std::uint64_t{declared_blocks} * 512;
  if (data_start_usable && declared_end > record_bound) {
    warnings.push_back({"parameter section claims " + std::to_string(declared_blocks) +
                        " blocks (to byte " + std::to_string(declared_end) +
                        ") but the data starts at block " + std::to_string(data_block) +
                        " (byte " + std::to_string(record_bound) +
                        "): parameters were read up to the data start"});
  }
  file.parameter_block_count = parameters.declared_block_count;
  file.groups = std::move(parameters.groups);
  if (file.groups.empty()) {
    warnings.push_back({"the parameter section holds no parameters; the data layout comes "
                        "from the header alone"});
  }

  preamble.layout = ResolveC3dFrameLayout(file, size, name, warnings);
  const C3dFrameLayout& layout = preamble.layout;
  file.storage = layout.storage;
  file.data.frame_count = layout.frame_count;
  file.data.point_count = layout.point_count;
  file.data.analog_channel_count = layout.analog_channel_count;
  file.data.analog_samples_per_frame = layout.analog_samples_per_frame;
  file.events = C3dEvents(file, warnings);
  WarnAboutLabels(file, warnings);
  return preamble;
}

}  // namespace opticap::io::internal
