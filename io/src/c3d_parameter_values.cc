#include "c3d_parameter_values.h"

#include <cmath>

namespace opticap::io::internal {
namespace {

std::optional<std::int64_t> UnsignedElement(const C3dParameter& parameter, std::size_t i) {
  if (i >= parameter.numbers.size()) return std::nullopt;
  const double value = parameter.numbers[i];
  if (!std::isfinite(value)) return std::nullopt;
  if (parameter.type == C3dParameterType::kInt16) {
    return static_cast<std::int64_t>(value) & 0xFFFF;
  }
  if (value < 0.0 || value > 4294967295.0) return std::nullopt;
  return static_cast<std::int64_t>(value);
}

}  // namespace

std::optional<std::int64_t> C3dUnsignedCount(const C3dParameter* parameter) {
  if (parameter == nullptr || parameter->type == C3dParameterType::kChar) return std::nullopt;
  return UnsignedElement(*parameter, 0);
}

std::optional<std::int64_t> C3dUnsigned32(const C3dParameter* parameter) {
  if (parameter == nullptr || parameter->type == C3dParameterType::kChar) return std::nullopt;
  if (parameter->type == C3dParameterType::kInt16 && parameter->numbers.size() >= 2) {
    const std::optional<std::int64_t> low = UnsignedElement(*parameter, 0);
    const std::optional<std::int64_t> high = UnsignedElement(*parameter, 1);
    if (!low || !high) return std::nullopt;
    return *low + 65536 * *high;
  }
  return UnsignedElement(*parameter, 0);
}

}  // namespace opticap::io::internal
