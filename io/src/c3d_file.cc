#include "opticap/io/c3d_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <string>

#include "c3d_parameter_values.h"

namespace opticap::io {
namespace {

bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto ca = static_cast<unsigned char>(a[i]);
    const auto cb = static_cast<unsigned char>(b[i]);
    if (std::toupper(ca) != std::toupper(cb)) return false;
  }
  return true;
}

// Removes trailing blanks and NULs, the padding C3D writers use for strings.
std::string TrimTrailingPadding(std::string_view text) {
  std::size_t end = text.size();
  while (end > 0 && (text[end - 1] == ' ' || text[end - 1] == '\0')) --end;
  return std::string(text.substr(0, end));
}

bool IsFinitePositive(double value) { return std::isfinite(value) && value > 0.0; }


}  // namespace

std::string_view ToString(C3dProcessor processor) {
  switch (processor) {
    case C3dProcessor::kIntel: return "Intel";
    case C3dProcessor::kDec: return "DEC";
    case C3dProcessor::kSgiMips: return "SGI/MIPS";
  }
  return "unknown";
}

std::string_view ToString(C3dStorage storage) {
  switch (storage) {
    case C3dStorage::kInteger: return "integer";
    case C3dStorage::kFloat: return "float";
  }
  return "unknown";
}

std::string_view ToString(C3dParameterType type) {
  switch (type) {
    case C3dParameterType::kChar: return "char";
    case C3dParameterType::kByte: return "byte";
    case C3dParameterType::kInt16: return "int16";
    case C3dParameterType::kFloat: return "float";
  }
  return "unknown";
}

C3dParameter C3dParameter::Numeric(std::string name, C3dParameterType type, std::vector<double> values,
                                   std::vector<int> dimensions, std::string description) {
  C3dParameter parameter;
  parameter.name = std::move(name);
  parameter.description = std::move(description);
  parameter.type = type;
  parameter.dimensions = std::move(dimensions);
  parameter.numbers = std::move(values);
  return parameter;
}

C3dParameter C3dParameter::Text(std::string name, std::string text, std::string description) {
  C3dParameter parameter;
  parameter.name = std::move(name);
  parameter.description = std::move(description);
  parameter.type = C3dParameterType::kChar;
  parameter.dimensions = {static_cast<int>(text.size())};
  parameter.chars = std::move(text);
  return parameter;
}

std::size_t C3dParameter::ElementCount() const {
  std::size_t count = 1;
  for (int dimension : dimensions) count *= static_cast<std::size_t>(std::max(dimension, 0));
  return count;
}

std::vector<std::string> C3dParameter::Strings() const {
  std::vector<std::string> result;
  if (type != C3dParameterType::kChar) return result;
  if (dimensions.size() < 2) {
    result.push_back(TrimTrailingPadding(chars));
    return result;
  }
  // Strings of length 0 hold nothing: none are listed.
  const std::size_t length = static_cast<std::size_t>(std::max(dimensions[0], 0));
  if (length == 0) return result;
  std::size_t columns = 1;
  for (std::size_t i = 1; i < dimensions.size(); ++i) {
    columns *= static_cast<std::size_t>(std::max(dimensions[i], 0));
    // A parameter read from a file holds all its characters; one made
    // otherwise gives no more strings than its characters fill.
    columns = std::min(columns, (chars.size() + length - 1) / length);
  }
  result.reserve(columns);
  const std::string_view all(chars);
  for (std::size_t column = 0; column < columns; ++column) {
    const std::size_t begin = column * length;
    if (begin >= all.size()) {
      result.emplace_back();
      continue;
    }
    result.push_back(TrimTrailingPadding(all.substr(begin, length)));
  }
  return result;
}

std::string C3dParameter::String() const {
  std::vector<std::string> strings = Strings();
  return strings.empty() ? std::string() : strings.front();
}

std::optional<double> C3dParameter::Number() const {
  if (type == C3dParameterType::kChar || numbers.empty()) return std::nullopt;
  return numbers.front();
}

const C3dParameter* C3dGroup::Find(std::string_view parameter_name) const {
  for (const C3dParameter& parameter : parameters) {
    if (EqualsIgnoringCase(parameter.name, parameter_name)) return &parameter;
  }
  return nullptr;
}

const C3dGroup* C3dFile::FindGroup(std::string_view group_name) const {
  for (const C3dGroup& group : groups) {
    if (EqualsIgnoringCase(group.name, group_name)) return &group;
  }
  return nullptr;
}

const C3dParameter* C3dFile::Find(std::string_view group_name,
                                  std::string_view parameter_name) const {
  // Some files hold two groups of one name (one of them empty): look in each.
  for (const C3dGroup& group : groups) {
    if (!EqualsIgnoringCase(group.name, group_name)) continue;
    if (const C3dParameter* parameter = group.Find(parameter_name)) return parameter;
  }
  return nullptr;
}

int C3dFile::FirstFrame() const {
  // TRIAL:ACTUAL_START_FIELD holds a 32-bit unsigned frame number as two
  // 16-bit words, low word first.
  if (std::optional<std::int64_t> start =
          internal::C3dUnsigned32(Find("TRIAL", "ACTUAL_START_FIELD"));
      start && *start > 0 && *start <= 0x7FFFFFFF) {
    return static_cast<int>(*start);
  }
  return header.first_frame;
}

double C3dFile::PointRateHz() const {
  if (const C3dParameter* rate = Find("POINT", "RATE")) {
    if (std::optional<double> value = rate->Number(); value && IsFinitePositive(*value)) {
      return *value;
    }
  }
  return header.frame_rate_hz;
}

double C3dFile::AnalogRateHz() const {
  if (const C3dParameter* rate = Find("ANALOG", "RATE")) {
    if (std::optional<double> value = rate->Number(); value && IsFinitePositive(*value)) {
      return *value;
    }
  }
  return PointRateHz() * data.analog_samples_per_frame;
}

std::string C3dFile::PointUnits() const {
  if (const C3dParameter* units = Find("POINT", "UNITS")) {
    std::string text = units->String();
    if (!text.empty() && text.find_first_not_of(' ') != std::string::npos) return text;
  }
  return "mm";
}

std::vector<std::string> C3dFile::ParameterFamilyStrings(std::string_view group, std::string_view name,
                                                         int count) const {
  std::vector<std::string> result;
  if (count <= 0) return result;
  const std::size_t wanted = static_cast<std::size_t>(count);
  if (const C3dParameter* first = Find(group, name)) {
    result = first->Strings();
    for (int suffix = 2; result.size() < wanted; ++suffix) {
      const C3dParameter* more = Find(group, std::string(name) + std::to_string(suffix));
      if (more == nullptr) break;
      std::vector<std::string> strings = more->Strings();
      result.insert(result.end(), strings.begin(), strings.end());
    }
  }
  result.resize(wanted);
  return result;
}

std::vector<std::string> C3dFile::PointLabels() const {
  return ParameterFamilyStrings("POINT", "LABELS", data.point_count);
}

std::vector<std::string> C3dFile::PointDescriptions() const {
  return ParameterFamilyStrings("POINT", "DESCRIPTIONS", data.point_count);
}

std::vector<std::string> C3dFile::AnalogLabels() const {
  return ParameterFamilyStrings("ANALOG", "LABELS", data.analog_channel_count);
}

}  // namespace opticap::io
