#include "opticap/io/bvh_units.h"

#include <charconv>
#include <cmath>
#include <system_error>

namespace opticap::io {

std::optional<double> ParseBvhUnits(std::string_view text) {
  if (text == "m") return 1.0;
  if (text == "cm") return 100.0;
  if (text == "mm") return 1000.0;
  if (text == "in") return 1.0 / 0.0254;
  double factor = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), factor);
  if (text.empty() || error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  if (!std::isfinite(factor) || factor <= 0.0) return std::nullopt;
  return factor;
}

}  // namespace opticap::io
