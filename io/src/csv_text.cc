#include "csv_text.h"

#include <array>
#include <charconv>

namespace opticap::io {
namespace {

template <class Number>
void AppendChars(std::string& line, Number value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  line.append(buffer.data(), result.ptr);
}

}  // namespace

std::string CsvField(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted.push_back('"');
    quoted.push_back(c);
  }
  quoted.push_back('"');
  return quoted;
}

void AppendNumber(std::string& line, double value) { AppendChars(line, value); }
void AppendNumber(std::string& line, float value) { AppendChars(line, value); }
void AppendNumber(std::string& line, std::int64_t value) { AppendChars(line, value); }

}  // namespace opticap::io
