#include "c3d_header.h"

#include <cmath>
#include <string>

namespace opticap::io::internal {
namespace {

// Byte offset of 1-based header word n.
constexpr std::size_t Word(int n) { return static_cast<std::size_t>(2 * (n - 1)); }

std::string TrimmedLabel(const std::string& label) {
  std::size_t end = label.size();
  while (end > 0 && (label[end - 1] == ' ' || label[end - 1] == '\0')) --end;
  return label.substr(0, end);
}

}  // namespace

C3dHeader DecodeC3dHeader(const C3dBytes& block, std::vector<C3dWarning>& warnings) {
  block.Require(0, kC3dBlockBytes, "the 512-byte header");
  C3dHeader header;
  header.parameter_block = block.U8(0, "header");
  header.point_count = block.U16(Word(2), "header");
  header.analog_words_per_frame = block.U16(Word(3), "header");
  header.first_frame = block.U16(Word(4), "header");
  header.last_frame = block.U16(Word(5), "header");
  header.max_interpolation_gap = block.U16(Word(6), "header");
  header.scale_factor = block.F32(Word(7), "header");
  header.data_start_block = block.U16(Word(9), "header");
  header.analog_samples_per_frame = block.U16(Word(10), "header");
  header.frame_rate_hz = block.F32(Word(11), "header");
  header.has_label_range_section = block.U16(Word(148), "header") == kC3dHeaderKeyWord;
  header.label_range_block = block.U16(Word(149), "header");
  header.events_use_4char_labels = block.U16(Word(150), "header") == kC3dHeaderKeyWord;

  int event_count = block.U16(Word(151), "header");
  if (event_count > kC3dMaxHeaderEvents) {
    warnings.push_back({"header claims " + std::to_string(event_count) +
                        " events, more than the 18 it has room for; read 18"});
    event_count = kC3dMaxHeaderEvents;
  }
  for (int i = 0; i < event_count; ++i) {
    C3dEvent event;
    event.time_s = block.F32(Word(153) + 4 * static_cast<std::size_t>(i), "header event time");
    event.displayed = block.U8(Word(189) + static_cast<std::size_t>(i), "header event flag") != 0;
    event.label = TrimmedLabel(
        block.Text(Word(199) + 4 * static_cast<std::size_t>(i), 4, "header event label"));
    if (!std::isfinite(event.time_s)) {
      warnings.push_back({"header event " + std::to_string(i + 1) +
                          " has no finite time; it was dropped"});
      continue;
    }
    header.header_events.push_back(std::move(event));
  }
  return header;
}

}  // namespace opticap::io::internal
