#include "io_test_support.h"

#include <unistd.h>

#include <bit>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <utility>

namespace opticap::io::testing {

namespace fs = std::filesystem;

fs::path FreshTestFolder(std::string_view suite, std::string_view name) {
  std::string folder_name = "opticap_";
  folder_name += suite;
  folder_name += '_';
  folder_name += name;
  folder_name += '_';
  folder_name += std::to_string(::getpid());
  const fs::path folder = fs::path(::testing::TempDir()) / folder_name;
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

std::string FileText(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

std::vector<std::uint8_t> FileBytes(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(stream), {});
}

void WriteFileBytes(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

void WriteFileText(const fs::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

core::Image RandomImage(core::ImageSize size, core::PixelFormat format, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  core::Image image(size, format);
  for (int y = 0; y < image.Height(); ++y) {
    if (format == core::PixelFormat::kMono16) {
      for (std::uint16_t& value : image.Row16(y)) value = static_cast<std::uint16_t>(engine());
    } else {
      for (std::uint8_t& value : image.Row8(y)) value = static_cast<std::uint8_t>(engine());
    }
  }
  return image;
}

std::vector<std::string> TextLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> SplitFields(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::istringstream stream(line);
  for (std::string field; std::getline(stream, field, separator);) fields.push_back(field);
  return fields;
}

std::string TrimRight(std::string text) {
  while (!text.empty() && (text.back() == ' ' || text.back() == '\0')) text.pop_back();
  return text;
}

fs::path RealC3dFolder() { return fs::path(OPTICAP_SHARED_DATA_DIR) / "c3d"; }

C3dParameter TextColumns(std::string name, const std::vector<std::string>& strings, int width) {
  C3dParameter parameter;
  parameter.name = std::move(name);
  parameter.type = C3dParameterType::kChar;
  parameter.dimensions = {width, static_cast<int>(strings.size())};
  for (std::string text : strings) {
    text.resize(static_cast<std::size_t>(width), ' ');
    parameter.chars += text;
  }
  return parameter;
}

C3dGroup MakeGroup(int id, std::string name, std::string description, std::vector<C3dParameter> parameters) {
  C3dGroup group;
  group.id = id;
  group.name = std::move(name);
  group.description = std::move(description);
  group.parameters = std::move(parameters);
  return group;
}

bool SameBits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

bool IdenticalSamples(const C3dPointSample& a, const C3dPointSample& b) {
  return SameBits(a.x, b.x) && SameBits(a.y, b.y) && SameBits(a.z, b.z) && SameBits(a.word4, b.word4) &&
         a.valid == b.valid && SameBits(a.residual, b.residual) && a.camera_mask == b.camera_mask;
}

::testing::AssertionResult EqualSamples(const C3dPointSample& a, const C3dPointSample& b) {
  std::ostringstream differences;
  auto compare = [&](const char* field, auto x, auto y) {
    if (!(x == y)) differences << " " << field << " " << x << " vs " << y << ";";
  };
  compare("x", a.x, b.x);
  compare("y", a.y, b.y);
  compare("z", a.z, b.z);
  compare("word4", a.word4, b.word4);
  compare("valid", a.valid, b.valid);
  compare("residual", a.residual, b.residual);
  compare("camera_mask", static_cast<int>(a.camera_mask), static_cast<int>(b.camera_mask));
  if (differences.str().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "samples differ:" << differences.str();
}

}  // namespace opticap::io::testing
