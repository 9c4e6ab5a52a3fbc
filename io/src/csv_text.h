#pragma once
// Text of the CSV files opticap writes (RFC 4180 fields, numbers that read
// back exactly).

#include <cstdint>
#include <string>
#include <string_view>

namespace opticap::io {

// `text` as one CSV field: unchanged, or in double quotes (inner quotes
// doubled) when it holds a comma, a quote or a line break.
std::string CsvField(std::string_view text);

// Appends the shortest text that reads back to the same value.
void AppendNumber(std::string& line, double value);
void AppendNumber(std::string& line, float value);
void AppendNumber(std::string& line, std::int64_t value);

}  // namespace opticap::io
