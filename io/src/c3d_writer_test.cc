#include "opticap/io/c3d_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io_test_support.h"
#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"
#include "opticap/io/c3d_reader.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;
using testing::FileBytes;
using testing::MakeGroup;
using testing::SameBits;
using testing::TextColumns;

// ---------------------------------------------------------------------------
// Helpers.

fs::path FreshFolder(const std::string& name) { return testing::FreshTestFolder("c3d_writer", name); }

std::vector<fs::path> FolderEntries(const fs::path& folder) {
  std::vector<fs::path> entries;
  for (const auto& entry : fs::directory_iterator(folder)) entries.push_back(entry.path());
  std::sort(entries.begin(), entries.end());
  return entries;
}

// Independent decoding of an Intel C3D file's bytes (the only kind the
// writer makes), so that the written layout is checked without ReadC3d.
class RawC3d {
 public:
  struct Parameter {
    int group_id = 0;
    std::string name;
    int type = 0;
    std::vector<int> dimensions;
    std::size_t data = 0;  // byte offset of the values
    std::size_t ElementCount() const {
      std::size_t count = 1;
      for (int d : dimensions) count *= static_cast<std::size_t>(d);
      return count;
    }
  };

  explicit RawC3d(std::vector<std::uint8_t> bytes) : bytes_(std::move(bytes)) { Walk(); }

  std::size_t size() const { return bytes_.size(); }
  std::uint8_t U8(std::size_t at) const { return bytes_.at(at); }
  std::uint16_t U16(std::size_t at) const {
    return static_cast<std::uint16_t>(bytes_.at(at) | (bytes_.at(at + 1) << 8));
  }
  std::int16_t I16(std::size_t at) const { return static_cast<std::int16_t>(U16(at)); }
  float F32(std::size_t at) const {
    const std::uint32_t bits = static_cast<std::uint32_t>(bytes_.at(at)) |
                               (static_cast<std::uint32_t>(bytes_.at(at + 1)) << 8) |
                               (static_cast<std::uint32_t>(bytes_.at(at + 2)) << 16) |
                               (static_cast<std::uint32_t>(bytes_.at(at + 3)) << 24);
    return std::bit_cast<float>(bits);
  }
  // Header word n, 1-based.
  std::uint16_t Word(int n) const { return U16(2 * static_cast<std::size_t>(n - 1)); }
  float WordFloat(int n) const { return F32(2 * static_cast<std::size_t>(n - 1)); }

  std::size_t ParameterStart() const { return (static_cast<std::size_t>(U8(0)) - 1) * 512; }
  const std::vector<Parameter>& parameters() const { return parameters_; }
  const std::map<int, std::string>& groups() const { return groups_; }
  bool ended_with_zero_offset() const { return ended_with_zero_offset_; }

  const Parameter* Find(const std::string& group, const std::string& name) const {
    for (const Parameter& p : parameters_) {
      auto g = groups_.find(p.group_id);
      if (g != groups_.end() && g->second == group && p.name == name) return &p;
    }
    return nullptr;
  }
  double Number(const Parameter& p, std::size_t i) const {
    switch (p.type) {
      case 1: return U8(p.data + i);
      case 2: return I16(p.data + 2 * i);
      case 4: return F32(p.data + 4 * i);
      default: throw std::logic_error("not numeric");
    }
  }
  std::vector<std::string> Strings(const Parameter& p) const {
    std::vector<std::string> result;
    const std::size_t width = p.dimensions.empty() ? 0 : static_cast<std::size_t>(p.dimensions[0]);
    const std::size_t count = p.dimensions.size() < 2 ? 1 : p.ElementCount() / std::max<std::size_t>(width, 1);
    const std::size_t length = p.dimensions.size() < 2 ? p.ElementCount() : width;
    for (std::size_t i = 0; i < count; ++i) {
      std::string text(reinterpret_cast<const char*>(bytes_.data() + p.data + i * length), length);
      while (!text.empty() && (text.back() == ' ' || text.back() == '\0')) text.pop_back();
      result.push_back(text);
    }
    return result;
  }
  // LABELS, LABELS2, ... of a group, concatenated.
  std::vector<std::string> Family(const std::string& group, const std::string& base) const {
    std::vector<std::string> result;
    for (int i = 1;; ++i) {
      const Parameter* p = Find(group, i == 1 ? base : base + std::to_string(i));
      if (p == nullptr) break;
      const std::vector<std::string> more = Strings(*p);
      result.insert(result.end(), more.begin(), more.end());
    }
    return result;
  }

 private:
  void Walk() {
    std::size_t at = ParameterStart() + 4;
    const std::size_t end = ParameterStart() + 512 * static_cast<std::size_t>(U8(ParameterStart() + 2));
    while (at + 4 <= end) {
      const int length = std::abs(static_cast<std::int8_t>(U8(at)));
      const int id = static_cast<std::int8_t>(U8(at + 1));
      if (length == 0) break;
      const std::string name(reinterpret_cast<const char*>(bytes_.data() + at + 2),
                             static_cast<std::size_t>(length));
      const std::size_t offset_word = at + 2 + static_cast<std::size_t>(length);
      const std::int16_t offset = I16(offset_word);
      if (id < 0) {
        groups_[-id] = name;
      } else {
        Parameter p;
        p.group_id = id;
        p.name = name;
        p.type = static_cast<std::int8_t>(U8(offset_word + 2));
        const int dimensions = U8(offset_word + 3);
        for (int d = 0; d < dimensions; ++d) p.dimensions.push_back(U8(offset_word + 4 + d));
        p.data = offset_word + 4 + static_cast<std::size_t>(dimensions);
        parameters_.push_back(p);
      }
      if (offset == 0) {
        ended_with_zero_offset_ = true;
        break;
      }
      at = offset_word + static_cast<std::size_t>(offset);
    }
  }

  std::vector<std::uint8_t> bytes_;
  std::vector<Parameter> parameters_;
  std::map<int, std::string> groups_;
  bool ended_with_zero_offset_ = false;
};

C3dEvent Event(std::string label, double time_s, bool displayed) {
  C3dEvent event;
  event.label = std::move(label);
  event.time_s = time_s;
  event.displayed = displayed;
  return event;
}

C3dWriteOptions Options(C3dStorage storage, std::optional<double> point_scale = std::nullopt) {
  C3dWriteOptions options;
  options.storage = storage;
  options.point_scale = point_scale;
  return options;
}

constexpr float kSyntheticScale = 0.1f;  // |POINT:SCALE| of the synthetic files

// Residual the reader derives from a residual byte.
float ResidualOf(int byte, float scale = kSyntheticScale) {
  return static_cast<float>(byte * static_cast<double>(scale));
}

struct AnalogChannel {
  double offset;
  double scale;
};
constexpr double kGenScale = 0.5;
const std::vector<AnalogChannel> kChannels = {{10, 0.25}, {-3, 2.0}, {0, 0.0078125}};

// A synthetic file as a reader would give it: every parameter type, a
// locked parameter, a custom group, invalid samples, residuals, camera
// masks, analog channels with offsets and scales, header events.
C3dFile MakeSyntheticFile(int frames, int points, int channels, int samples_per_frame) {
  C3dFile file;
  file.storage = C3dStorage::kFloat;
  file.header.first_frame = 1;
  file.header.last_frame = frames;
  file.header.frame_rate_hz = 120.0f;
  file.header.scale_factor = -kSyntheticScale;
  file.header.max_interpolation_gap = 10;

  using enum C3dParameterType;
  std::vector<std::string> labels;
  for (int p = 0; p < points; ++p) labels.push_back("M" + std::to_string(p + 1));
  file.groups.push_back(MakeGroup(1, "POINT", "3-D point parameters",
                                  {C3dParameter::Text("UNITS", "mm", ""), TextColumns("LABELS", labels, 4),
                                   C3dParameter::Numeric("SCALE", kFloat, {-kSyntheticScale}, {}, ""),
                                   C3dParameter::Numeric("RATE", kFloat, {120.0}, {}, "")}));

  std::vector<double> offsets, scales;
  std::vector<std::string> analog_labels;
  for (int c = 0; c < channels; ++c) {
    offsets.push_back(kChannels[static_cast<std::size_t>(c) % kChannels.size()].offset);
    scales.push_back(kChannels[static_cast<std::size_t>(c) % kChannels.size()].scale);
    analog_labels.push_back("CH" + std::to_string(c + 1));
  }
  file.groups.push_back(MakeGroup(2, "ANALOG", "",
                                  {C3dParameter::Numeric("USED", kInt16, {double(channels)}, {}, ""),
                                   TextColumns("LABELS", analog_labels, 3),
                                   C3dParameter::Numeric("OFFSET", kInt16, offsets, {channels}, ""),
                                   C3dParameter::Numeric("SCALE", kFloat, scales, {channels}, ""),
                                   C3dParameter::Numeric("GEN_SCALE", kFloat, {kGenScale}, {}, ""),
                                   C3dParameter::Numeric("RATE", kFloat, {120.0 * samples_per_frame}, {}, "")}));

  C3dParameter names = TextColumns("NAMES", {"Alice", "Bob"}, 5);
  names.locked = true;
  names.description = "who";
  C3dGroup custom = MakeGroup(5, "SUBJECTS", "custom group",
                              {C3dParameter::Numeric("FLAGS", kByte, {0, 7, 255}, {3}, ""),
                               C3dParameter::Numeric("GRID", kInt16, {-32768, -1, 0, 1, 32767, 12345}, {2, 3}, ""),
                               C3dParameter::Numeric("WEIGHTS", kFloat, {double(1.5f), double(-1e-7f)}, {2}, ""),
                               names, C3dParameter::Numeric("EMPTY", kFloat, {}, {0}, "")});
  custom.locked = true;
  file.groups.push_back(custom);

  file.header.header_events = {Event("RHS", 0.5, true), Event("LTO", 1.25, false)};
  file.events = file.header.header_events;

  C3dData& data = file.data;
  data.frame_count = frames;
  data.point_count = points;
  data.analog_channel_count = channels;
  data.analog_samples_per_frame = samples_per_frame;
  for (int f = 0; f < frames; ++f) {
    for (int p = 0; p < points; ++p) {
      C3dPointSample s;
      s.x = 100.0f * static_cast<float>(p) + 0.25f * static_cast<float>(f) + 0.1f;
      s.y = -50.0f * static_cast<float>(p) - 0.5f * static_cast<float>(f);
      s.z = 1000.0f + 0.125f * static_cast<float>(f * p);
      s.valid = (f + p) % 5 != 3;
      if (s.valid) {
        const int byte = (f * 7 + p) % 256;
        const int mask = (f + 3 * p) % 128;
        s.word4 = static_cast<float>((mask << 8) | byte);
        s.residual = ResidualOf(byte);
        s.camera_mask = static_cast<std::uint8_t>(mask);
      } else {
        s.word4 = -1.0f;
        s.residual = -1.0f;
        s.camera_mask = 0;
      }
      data.points.push_back(s);
    }
    for (int s = 0; s < samples_per_frame; ++s) {
      for (int c = 0; c < channels; ++c) {
        const AnalogChannel& channel = kChannels[static_cast<std::size_t>(c) % kChannels.size()];
        const double raw = static_cast<double>((f * 37 + s * 11 + c * 5) % 4001 - 2000);
        data.analog.push_back(
            static_cast<float>((raw - channel.offset) * channel.scale * kGenScale));
      }
    }
  }
  return file;
}

void ExpectSameParameter(const C3dParameter& a, const C3dParameter& b, const std::string& where) {
  EXPECT_EQ(a.name, b.name) << where;
  EXPECT_EQ(a.description, b.description) << where;
  EXPECT_EQ(a.locked, b.locked) << where;
  EXPECT_EQ(a.type, b.type) << where;
  EXPECT_EQ(a.dimensions, b.dimensions) << where;
  ASSERT_EQ(a.numbers.size(), b.numbers.size()) << where;
  for (std::size_t i = 0; i < a.numbers.size(); ++i) {
    EXPECT_TRUE(a.numbers[i] == b.numbers[i] || (std::isnan(a.numbers[i]) && std::isnan(b.numbers[i])))
        << where << " value " << i << ": " << a.numbers[i] << " vs " << b.numbers[i];
  }
  EXPECT_EQ(a.chars, b.chars) << where;
}

// Parameters the writer makes agree with the data; the others must come back
// exactly.
bool IsManaged(const std::string& group, const std::string& name) {
  auto family = [&](const std::string& base) {
    if (name.rfind(base, 0) != 0) return false;
    const std::string rest = name.substr(base.size());
    return rest.empty() || std::all_of(rest.begin(), rest.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
  };
  if (group == "POINT") {
    return name == "USED" || name == "FRAMES" || name == "SCALE" || name == "DATA_START" ||
           name == "RATE" || family("LABELS") || family("DESCRIPTIONS");
  }
  if (group == "ANALOG") {
    return name == "USED" || name == "RATE" || family("LABELS") || family("DESCRIPTIONS") ||
           family("UNITS");
  }
  if (group == "TRIAL") return name == "ACTUAL_START_FIELD" || name == "ACTUAL_END_FIELD";
  return false;
}

std::string Upper(std::string text) {
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}

// Every group of `original` comes back in order, every parameter that is
// not managed exactly.
void ExpectParametersKept(const C3dFile& original, const C3dFile& reread) {
  ASSERT_GE(reread.groups.size(), original.groups.size());
  for (std::size_t g = 0; g < original.groups.size(); ++g) {
    const C3dGroup& a = original.groups[g];
    const C3dGroup& b = reread.groups[g];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.description, b.description) << a.name;
    EXPECT_EQ(a.locked, b.locked) << a.name;
    // A name may repeat within a group: its n-th occurrence is compared
    // with the n-th one read back.
    std::map<std::string, int> seen;
    for (const C3dParameter& p : a.parameters) {
      const int occurrence = seen[p.name]++;
      if (IsManaged(Upper(a.name), Upper(p.name))) continue;
      const C3dParameter* q = nullptr;
      int found = 0;
      for (const C3dParameter& candidate : b.parameters) {
        if (candidate.name == p.name && found++ == occurrence) {
          q = &candidate;
          break;
        }
      }
      ASSERT_NE(q, nullptr) << a.name << ":" << p.name << " lost";
      ExpectSameParameter(p, *q, a.name + ":" + p.name);
    }
  }
}

double NumberOf(const C3dFile& file, const std::string& group, const std::string& name,
                std::size_t i = 0) {
  const C3dParameter* p = file.Find(group, name);
  if (p == nullptr || i >= p->numbers.size()) return std::nan("");
  return p->numbers[i];
}

void ExpectSameSamples(const C3dFile& expected, const C3dFile& actual) {
  ASSERT_EQ(expected.data.frame_count, actual.data.frame_count);
  ASSERT_EQ(expected.data.point_count, actual.data.point_count);
  int mismatches = 0;
  for (std::size_t i = 0; i < expected.data.points.size() && mismatches < 10; ++i) {
    const C3dPointSample& a = expected.data.points[i];
    const C3dPointSample& b = actual.data.points[i];
    if (!testing::IdenticalSamples(a, b)) {
      ++mismatches;
      ADD_FAILURE() << "sample " << i << ": (" << a.x << "," << a.y << "," << a.z << " w4 " << a.word4
                    << " valid " << a.valid << " r " << a.residual << " m " << int(a.camera_mask)
                    << ") vs (" << b.x << "," << b.y << "," << b.z << " w4 " << b.word4 << " valid "
                    << b.valid << " r " << b.residual << " m " << int(b.camera_mask) << ")";
    }
  }
}

void ExpectSameAnalog(const C3dFile& expected, const C3dFile& actual) {
  ASSERT_EQ(expected.data.analog_channel_count, actual.data.analog_channel_count);
  ASSERT_EQ(expected.data.analog_samples_per_frame, actual.data.analog_samples_per_frame);
  ASSERT_EQ(expected.data.analog.size(), actual.data.analog.size());
  int mismatches = 0;
  for (std::size_t i = 0; i < expected.data.analog.size() && mismatches < 10; ++i) {
    if (!SameBits(expected.data.analog[i], actual.data.analog[i])) {
      ++mismatches;
      ADD_FAILURE() << "analog value " << i << ": " << expected.data.analog[i] << " vs "
                    << actual.data.analog[i];
    }
  }
}

void ExpectSameEvents(const std::vector<C3dEvent>& a, const std::vector<C3dEvent>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].label, b[i].label);
    EXPECT_EQ(static_cast<float>(a[i].time_s), static_cast<float>(b[i].time_s));
    EXPECT_EQ(a[i].displayed, b[i].displayed);
  }
}

// ---------------------------------------------------------------------------
// Synthetic files.

TEST(C3dWriter, FloatRoundTripIsExact) {
  const fs::path folder = FreshFolder("float");
  const C3dFile original = MakeSyntheticFile(40, 7, 3, 4);
  const fs::path path = folder / "take.c3d";
  WriteC3d(original, path);
  const C3dFile reread = ReadC3d(path);

  EXPECT_EQ(reread.processor, C3dProcessor::kIntel);
  EXPECT_EQ(reread.storage, C3dStorage::kFloat);
  ExpectSameSamples(original, reread);
  ExpectSameAnalog(original, reread);
  ExpectParametersKept(original, reread);
  EXPECT_EQ(reread.PointLabels(), original.PointLabels());
  EXPECT_EQ(reread.AnalogLabels(), original.AnalogLabels());
  EXPECT_EQ(reread.PointUnits(), "mm");
  EXPECT_EQ(reread.PointRateHz(), 120.0);
  EXPECT_EQ(reread.AnalogRateHz(), 480.0);
  EXPECT_EQ(reread.FirstFrame(), 1);
  ExpectSameEvents(original.header.header_events, reread.header.header_events);
  ExpectSameEvents(original.events, reread.events);
  EXPECT_EQ(reread.header.max_interpolation_gap, 10);
  EXPECT_TRUE(reread.warnings.empty()) << reread.warnings.front().message;

  // The managed parameters say what the data is.
  EXPECT_EQ(NumberOf(reread, "POINT", "USED"), 7);
  EXPECT_EQ(NumberOf(reread, "POINT", "FRAMES"), 40);
  EXPECT_EQ(NumberOf(reread, "POINT", "SCALE"), double(-kSyntheticScale));
  EXPECT_EQ(NumberOf(reread, "POINT", "DATA_START"), reread.header.data_start_block);
  EXPECT_EQ(NumberOf(reread, "ANALOG", "USED"), 3);

  // Writing what was read gives the same bytes again.
  const fs::path again = folder / "again.c3d";
  WriteC3d(reread, again);
  EXPECT_EQ(FileBytes(path), FileBytes(again));
}

TEST(C3dWriter, HeaderAndLayoutFollowTheStandard) {
  const fs::path folder = FreshFolder("layout");
  const C3dFile original = MakeSyntheticFile(10, 3, 2, 2);
  const fs::path path = folder / "take.c3d";
  WriteC3d(original, path);
  const RawC3d raw(FileBytes(path));

  EXPECT_EQ(raw.U8(0), 2);      // parameter block
  EXPECT_EQ(raw.U8(1), 0x50);   // key
  EXPECT_EQ(raw.Word(2), 3);    // points
  EXPECT_EQ(raw.Word(3), 4);    // analog words per frame: 2 channels x 2 samples
  EXPECT_EQ(raw.Word(4), 1);    // first frame
  EXPECT_EQ(raw.Word(5), 10);   // last frame
  EXPECT_EQ(raw.Word(6), 10);   // max gap
  EXPECT_EQ(raw.WordFloat(7), -kSyntheticScale);
  EXPECT_EQ(raw.Word(10), 2);   // analog samples per frame
  EXPECT_EQ(raw.WordFloat(11), 120.0f);
  EXPECT_EQ(raw.Word(148), 0);  // no label/range section
  EXPECT_EQ(raw.Word(150), 12345);
  EXPECT_EQ(raw.Word(151), 2);  // events
  EXPECT_EQ(raw.F32(2 * 152), 0.5f);
  EXPECT_EQ(raw.F32(2 * 152 + 4), 1.25f);
  EXPECT_EQ(raw.U8(2 * 188), 1);      // RHS displayed
  EXPECT_EQ(raw.U8(2 * 188 + 1), 0);  // LTO not
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(&FileBytes(path)[2 * 198]), 8), "RHS LTO ");

  const std::size_t parameters = raw.ParameterStart();
  EXPECT_EQ(parameters, 512u);
  EXPECT_EQ(raw.U8(parameters + 1), 0x50);
  EXPECT_EQ(raw.U8(parameters + 3), 84);  // Intel
  const int blocks = raw.U8(parameters + 2);
  EXPECT_EQ(raw.Word(9), 2 + blocks);     // data starts right after the parameters
  EXPECT_TRUE(raw.ended_with_zero_offset());
  const RawC3d::Parameter* data_start = raw.Find("POINT", "DATA_START");
  ASSERT_NE(data_start, nullptr);
  EXPECT_EQ(raw.Number(*data_start, 0), raw.Word(9));
  const RawC3d::Parameter* used = raw.Find("POINT", "USED");
  ASSERT_NE(used, nullptr);
  EXPECT_EQ(raw.Number(*used, 0), 3);
  const RawC3d::Parameter* frames = raw.Find("POINT", "FRAMES");
  ASSERT_NE(frames, nullptr);
  EXPECT_EQ(raw.Number(*frames, 0), 10);
  EXPECT_EQ(raw.Family("POINT", "LABELS"), (std::vector<std::string>{"M1", "M2", "M3"}));

  // Frame 0 at the data start: x, y, z, word4 per point, then analog raw values.
  const std::size_t frame0 = (static_cast<std::size_t>(raw.Word(9)) - 1) * 512;
  for (int p = 0; p < 3; ++p) {
    const C3dPointSample& s = original.data.Point(0, p);
    const std::size_t at = frame0 + 16 * static_cast<std::size_t>(p);
    EXPECT_EQ(raw.F32(at), s.x);
    EXPECT_EQ(raw.F32(at + 4), s.y);
    EXPECT_EQ(raw.F32(at + 8), s.z);
    EXPECT_EQ(raw.F32(at + 12), s.valid ? s.word4 : -1.0f);
  }
  // Analog: physical = (raw - offset) * scale * gen_scale, so raw comes back.
  for (int c = 0; c < 2; ++c) {
    const double expected_raw = static_cast<double>((0 * 37 + 0 * 11 + c * 5) % 4001 - 2000);
    EXPECT_EQ(raw.F32(frame0 + 48 + 4 * static_cast<std::size_t>(c)), expected_raw);
  }
  // Whole blocks.
  EXPECT_EQ(raw.size() % 512, 0u);
  const std::size_t frame_bytes = 3 * 16 + 4 * 4;
  EXPECT_EQ(raw.size(), (frame0 + 10 * frame_bytes + 511) / 512 * 512);
}

TEST(C3dWriter, IntegerStorageScalesFromTheDataRange) {
  const fs::path folder = FreshFolder("integer");
  const C3dFile original = MakeSyntheticFile(30, 5, 3, 2);
  double largest = 0.0;
  for (const C3dPointSample& s : original.data.points) {
    if (s.valid) largest = std::max({largest, std::abs(double(s.x)), std::abs(double(s.y)), std::abs(double(s.z))});
  }
  const fs::path path = folder / "take.c3d";
  WriteC3d(original, path, Options(C3dStorage::kInteger));
  const C3dFile reread = ReadC3d(path);

  ASSERT_EQ(reread.storage, C3dStorage::kInteger);
  const float scale = static_cast<float>(largest / 32000.0);
  EXPECT_EQ(reread.header.scale_factor, scale);
  EXPECT_EQ(NumberOf(reread, "POINT", "SCALE"), double(scale));
  const RawC3d raw(FileBytes(path));
  EXPECT_EQ(raw.size() % 512, 0u);

  ASSERT_EQ(reread.data.points.size(), original.data.points.size());
  for (std::size_t i = 0; i < original.data.points.size(); ++i) {
    const C3dPointSample& a = original.data.points[i];
    const C3dPointSample& b = reread.data.points[i];
    ASSERT_EQ(a.valid, b.valid) << i;
    if (!a.valid) continue;
    const double tolerance = scale / 2.0 + 1e-6 * largest;
    EXPECT_NEAR(a.x, b.x, tolerance) << i;
    EXPECT_NEAR(a.y, b.y, tolerance) << i;
    EXPECT_NEAR(a.z, b.z, tolerance) << i;
    EXPECT_EQ(a.camera_mask, b.camera_mask) << i;
    // The residual byte is requantised to the new scale; a positive residual
    // stays positive.
    if (a.residual == 0.0f) {
      EXPECT_EQ(b.residual, 0.0f) << i;
    } else if (a.residual <= 255 * scale) {
      EXPECT_NEAR(a.residual, b.residual, std::max(scale / 2.0, 0.0) + 1e-6) << i;
      EXPECT_GT(b.residual, 0.0f);
    } else {
      EXPECT_FLOAT_EQ(b.residual, 255 * scale) << i;  // clamped
    }
  }
  // Analog raw values were integers: they come back exactly.
  ExpectSameAnalog(original, reread);
  ExpectParametersKept(original, reread);
}

TEST(C3dWriter, IntegerStorageWithAGivenScaleKeepsResidualsAndMasks) {
  const fs::path folder = FreshFolder("integer_given");
  C3dFile original = MakeSyntheticFile(300, 2, 0, 0);
  const fs::path path = folder / "take.c3d";
  WriteC3d(original, path, Options(C3dStorage::kInteger, kSyntheticScale));
  const C3dFile reread = ReadC3d(path);
  ASSERT_EQ(reread.storage, C3dStorage::kInteger);
  ASSERT_EQ(reread.data.points.size(), original.data.points.size());
  std::set<int> bytes, masks;
  for (std::size_t i = 0; i < original.data.points.size(); ++i) {
    const C3dPointSample& a = original.data.points[i];
    const C3dPointSample& b = reread.data.points[i];
    ASSERT_EQ(a.valid, b.valid);
    if (!a.valid) {
      EXPECT_EQ(b.word4, -1.0f);
      continue;
    }
    EXPECT_EQ(a.residual, b.residual) << i;
    EXPECT_EQ(a.camera_mask, b.camera_mask) << i;
    EXPECT_EQ(a.word4, b.word4) << i;
    EXPECT_NEAR(a.x, b.x, kSyntheticScale / 2.0 + 1e-4) << i;
    bytes.insert(static_cast<int>(a.word4) & 0xFF);
    masks.insert(static_cast<int>(a.word4) >> 8);
  }
  EXPECT_EQ(bytes.size(), 256u);  // every residual byte was exercised
  EXPECT_EQ(masks.size(), 128u);  // every camera mask
}

TEST(C3dWriter, IntegerStorageRescalesAnalogChannelsThatDoNotFit) {
  const fs::path folder = FreshFolder("integer_analog");
  C3dFile original = MakeSyntheticFile(5, 1, 2, 1);
  original.data.analog[0] = 1e6f;  // raw 1e6 / (0.25 * 0.5) + 10: far beyond 16 bits
  const fs::path path = folder / "take.c3d";
  WriteC3d(original, path, Options(C3dStorage::kInteger));
  const C3dFile reread = ReadC3d(path);
  const C3dParameter* scale = reread.Find("ANALOG", "SCALE");
  ASSERT_NE(scale, nullptr);
  const double step = scale->numbers[0] * NumberOf(reread, "ANALOG", "GEN_SCALE");
  EXPECT_NEAR(std::abs(step), 1e6 / 32000.0, 1e-3);
  for (std::size_t i = 0; i < original.data.analog.size(); ++i) {
    EXPECT_NEAR(original.data.analog[i], reread.data.analog[i],
                std::abs(step) / 2 + 1e-6 * std::abs(original.data.analog[i]))
        << i;
  }
}

TEST(C3dWriter, MoreThan255PointsSplitLabelsOver255PerParameter) {
  const fs::path folder = FreshFolder("labels2");
  C3dFile original = MakeSyntheticFile(3, 300, 0, 0);
  std::vector<std::string> labels, descriptions;
  for (int p = 0; p < 300; ++p) {
    std::string label = "L";
    label.append(std::to_string(1000 + p));
    labels.push_back(label);
    std::string description = "description ";
    description.append(std::to_string(p));
    descriptions.push_back(description);
  }
  // In memory a single parameter may hold all of them; the file cannot.
  C3dGroup& point = original.groups[0];
  *std::find_if(point.parameters.begin(), point.parameters.end(),
                [](const C3dParameter& p) { return p.name == "LABELS"; }) =
      TextColumns("LABELS", labels, 5);
  point.parameters.push_back(TextColumns("DESCRIPTIONS", descriptions, 15));
  const fs::path path = folder / "take.c3d";
  WriteC3d(original, path);

  const RawC3d raw(FileBytes(path));
  for (const RawC3d::Parameter& p : raw.parameters()) {
    for (int d : p.dimensions) EXPECT_LE(d, 255) << p.name;
  }
  const RawC3d::Parameter* first = raw.Find("POINT", "LABELS");
  const RawC3d::Parameter* second = raw.Find("POINT", "LABELS2");
  ASSERT_NE(first, nullptr);
  ASSERT_NE(second, nullptr);
  EXPECT_EQ(first->dimensions, (std::vector<int>{5, 255}));
  EXPECT_EQ(second->dimensions, (std::vector<int>{5, 45}));
  EXPECT_EQ(raw.Find("POINT", "LABELS3"), nullptr);
  EXPECT_EQ(raw.Family("POINT", "LABELS"), labels);
  EXPECT_EQ(raw.Family("POINT", "DESCRIPTIONS"), descriptions);
  ASSERT_NE(raw.Find("POINT", "DESCRIPTIONS2"), nullptr);

  const C3dFile reread = ReadC3d(path);
  EXPECT_EQ(reread.PointLabels(), labels);
  EXPECT_EQ(reread.PointDescriptions(), descriptions);
  ExpectSameSamples(original, reread);
}

TEST(C3dWriter, MissingOrShortLabelsAreCompleted) {
  const fs::path folder = FreshFolder("short_labels");
  C3dFile original = MakeSyntheticFile(2, 4, 0, 0);
  C3dGroup& point = original.groups[0];
  *std::find_if(point.parameters.begin(), point.parameters.end(),
                [](const C3dParameter& p) { return p.name == "LABELS"; }) =
      TextColumns("LABELS", {"A", "B"}, 2);
  const fs::path path = folder / "take.c3d";
  WriteC3d(original, path);
  const C3dFile reread = ReadC3d(path);
  EXPECT_EQ(reread.PointLabels(), (std::vector<std::string>{"A", "B", "", ""}));
  const C3dParameter* labels = reread.Find("POINT", "LABELS");
  ASSERT_NE(labels, nullptr);
  EXPECT_EQ(labels->dimensions, (std::vector<int>{1, 4}));
}

TEST(C3dWriter, MoreThan65535FramesUseTrialFields) {
  const fs::path folder = FreshFolder("long");
  const int frames = 70000;
  C3dFile original = MakeSyntheticFile(frames, 1, 0, 0);
  const fs::path path = folder / "take.c3d";
  WriteC3d(original, path);

  const RawC3d raw(FileBytes(path));
  EXPECT_EQ(raw.Word(4), 1);
  EXPECT_EQ(raw.Word(5), 65535);  // capped
  const RawC3d::Parameter* start = raw.Find("TRIAL", "ACTUAL_START_FIELD");
  const RawC3d::Parameter* end = raw.Find("TRIAL", "ACTUAL_END_FIELD");
  ASSERT_NE(start, nullptr);
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(raw.U16(start->data), 1);
  EXPECT_EQ(raw.U16(start->data + 2), 0);
  EXPECT_EQ(raw.U16(end->data) + 65536 * raw.U16(end->data + 2), frames);
  const RawC3d::Parameter* point_frames = raw.Find("POINT", "FRAMES");
  ASSERT_NE(point_frames, nullptr);
  EXPECT_EQ(raw.Number(*point_frames, 0), frames);

  const C3dFile reread = ReadC3d(path);
  EXPECT_EQ(reread.data.frame_count, frames);
  EXPECT_EQ(reread.FirstFrame(), 1);
  ExpectSameSamples(original, reread);
}

TEST(C3dWriter, FrameNumbersBeyond65535Survive) {
  const fs::path folder = FreshFolder("late_start");
  C3dFile original = MakeSyntheticFile(100, 2, 0, 0);
  // Start at frame 70001 = 1 * 65536 + 4465.
  original.groups.push_back(
      MakeGroup(9, "TRIAL", "",
                {C3dParameter::Numeric("ACTUAL_START_FIELD", C3dParameterType::kInt16, {4465, 1}, {2}, ""),
                 C3dParameter::Numeric("ACTUAL_END_FIELD", C3dParameterType::kInt16, {0, 0}, {2}, "")}));
  ASSERT_EQ(original.FirstFrame(), 70001);
  const fs::path path = folder / "take.c3d";
  WriteC3d(original, path);
  const RawC3d raw(FileBytes(path));
  EXPECT_EQ(raw.Word(4), 65535);
  EXPECT_EQ(raw.Word(5), 65535);
  const C3dFile reread = ReadC3d(path);
  EXPECT_EQ(reread.FirstFrame(), 70001);
  EXPECT_EQ(reread.data.frame_count, 100);
  const C3dParameter* end = reread.Find("TRIAL", "ACTUAL_END_FIELD");
  ASSERT_NE(end, nullptr);
  EXPECT_EQ((static_cast<int>(end->numbers[0]) & 0xFFFF) + 65536 * (static_cast<int>(end->numbers[1]) & 0xFFFF), 70100);
  ExpectSameSamples(original, reread);
}

TEST(C3dWriter, OddFourthWordsOfFloatFilesSurvive) {
  const fs::path folder = FreshFolder("word4");
  C3dFile original = MakeSyntheticFile(1, 4, 0, 0);
  C3dPointSample* s = original.data.points.data();
  // -1 stored as 65535.0: valid by the C3D rule, residual byte 255, mask 127.
  s[0] = {.x = 1, .y = 2, .z = 3, .word4 = 65535.0f, .residual = ResidualOf(255), .valid = true, .camera_mask = 127};
  // A fourth word that is no integer: valid, residual unknown.
  s[1] = {.x = 4, .y = 5, .z = 6, .word4 = 12.5f, .residual = -1.0f, .valid = true, .camera_mask = 0};
  // An invalid sample with its own negative word.
  s[2] = {.x = 7, .y = 8, .z = 9, .word4 = -32768.0f, .residual = -1.0f, .valid = false, .camera_mask = 0};
  // Invalid because x is not finite.
  s[3] = {.x = std::nanf(""), .y = 8, .z = 9, .word4 = 3.0f, .residual = -1.0f, .valid = false, .camera_mask = 0};
  const fs::path path = folder / "take.c3d";
  WriteC3d(original, path);
  const C3dFile reread = ReadC3d(path);
  EXPECT_EQ(reread.data.points[0].word4, 65535.0f);
  EXPECT_TRUE(reread.data.points[0].valid);
  EXPECT_EQ(reread.data.points[0].residual, ResidualOf(255));
  EXPECT_EQ(reread.data.points[0].camera_mask, 127);
  EXPECT_EQ(reread.data.points[1].word4, 12.5f);
  EXPECT_TRUE(reread.data.points[1].valid);
  EXPECT_EQ(reread.data.points[1].residual, -1.0f);
  EXPECT_EQ(reread.data.points[2].word4, -32768.0f);
  EXPECT_FALSE(reread.data.points[2].valid);
  EXPECT_FALSE(reread.data.points[3].valid);
  EXPECT_TRUE(std::isnan(reread.data.points[3].x));
}

TEST(C3dWriter, FileMadeByHandWithoutParametersIsCompleted) {
  const fs::path folder = FreshFolder("bare");
  C3dFile bare;
  bare.header.frame_rate_hz = 50.0f;
  bare.data.frame_count = 2;
  bare.data.point_count = 1;
  bare.data.points = {{.x = 1, .y = 2, .z = 3, .word4 = 0, .residual = 0.0f, .valid = true, .camera_mask = 0}, {.x = 4, .y = 5, .z = 6, .word4 = -1, .residual = -1, .valid = false, .camera_mask = 0}};
  const fs::path path = folder / "bare.c3d";
  WriteC3d(bare, path);
  const C3dFile reread = ReadC3d(path);
  EXPECT_EQ(reread.data.frame_count, 2);
  EXPECT_EQ(reread.PointRateHz(), 50.0);
  EXPECT_EQ(reread.PointLabels(), std::vector<std::string>{""});
  EXPECT_EQ(NumberOf(reread, "ANALOG", "USED"), 0);
  EXPECT_EQ(reread.data.points[0].x, 1.0f);
  EXPECT_TRUE(reread.data.points[0].valid);
  EXPECT_EQ(reread.data.points[0].residual, 0.0f);
  EXPECT_FALSE(reread.data.points[1].valid);
  // Float storage keeps the scale the C3dFile states (here the header's default).
  EXPECT_EQ(reread.header.scale_factor, -std::abs(bare.header.scale_factor));
}

TEST(C3dWriter, InconsistentDataIsRejected) {
  const fs::path folder = FreshFolder("inconsistent");
  C3dFile file = MakeSyntheticFile(4, 2, 1, 1);
  file.data.points.pop_back();
  EXPECT_THROW(WriteC3d(file, folder / "a.c3d"), core::FileError);
  file = MakeSyntheticFile(4, 2, 1, 1);
  file.data.analog.push_back(0.0f);
  EXPECT_THROW(WriteC3d(file, folder / "b.c3d"), core::FileError);
  file = MakeSyntheticFile(4, 2, 1, 1);
  file.groups[2].parameters[0].numbers.push_back(1);  // FLAGS: 4 values for 3 elements
  EXPECT_THROW(WriteC3d(file, folder / "c.c3d"), core::FileError);
  EXPECT_THROW(WriteC3d(MakeSyntheticFile(1, 1, 0, 0), folder / "d.c3d", Options(C3dStorage::kFloat, -1.0)),
               core::FileError);
  EXPECT_TRUE(FolderEntries(folder).empty());
}

// ---------------------------------------------------------------------------
// Atomic writing.

TEST(C3dWriter, FailedWriteLeavesTheOldFileIntact) {
  const fs::path folder = FreshFolder("atomic");
  const fs::path path = folder / "take.c3d";
  WriteC3d(MakeSyntheticFile(20, 3, 1, 1), path);
  const std::vector<std::uint8_t> before = FileBytes(path);

  // Fails in the middle of the data: a coordinate beyond 16 bits at this scale.
  C3dFile bad = MakeSyntheticFile(20, 3, 1, 1);
  bad.data.points.back().x = 1e7f;
  bad.data.points.back().valid = true;
  try {
    WriteC3d(bad, path, Options(C3dStorage::kInteger, 0.1));
    FAIL() << "expected a core::FileError";
  } catch (const core::FileError& error) {
    EXPECT_EQ(error.path(), path);
    EXPECT_NE(std::string(error.what()).find("16 bits"), std::string::npos) << error.what();
  }
  EXPECT_EQ(FileBytes(path), before);
  EXPECT_EQ(FolderEntries(folder), std::vector<fs::path>{path});  // no temporary left
}

TEST(AtomicFile, ExceptionInTheWriterKeepsTheOldContent) {
  const fs::path folder = FreshFolder("atomic_raw");
  const fs::path path = folder / "file.bin";
  WriteFileAtomically(path, [](std::ostream& out) { out << "old"; });
  EXPECT_THROW(WriteFileAtomically(path,
                                   [](std::ostream& out) {
                                     out << std::string(100000, 'x');
                                     throw std::runtime_error("broken");
                                   }),
               core::FileError);
  EXPECT_EQ(FileBytes(path), (std::vector<std::uint8_t>{'o', 'l', 'd'}));
  EXPECT_EQ(FolderEntries(folder), std::vector<fs::path>{path});
  // Binary-safe: every byte value comes through.
  std::string all;
  for (int b = 0; b < 256; ++b) all.push_back(static_cast<char>(b));
  WriteFileAtomically(path, [&](std::ostream& out) { out << all; });
  const std::vector<std::uint8_t> bytes = FileBytes(path);
  ASSERT_EQ(bytes.size(), 256u);
  for (int b = 0; b < 256; ++b) EXPECT_EQ(bytes[static_cast<std::size_t>(b)], b);
}

TEST(AtomicFile, StreamIsOnlyVisibleAfterCommit) {
  const fs::path folder = FreshFolder("atomic_stream");
  const fs::path path = folder / "rows.csv";
  WriteFileAtomically(path, [](std::ostream& out) { out << "old"; });
  {
    AtomicFileStream file(path);
    file.Stream() << "new,rows\n";
    EXPECT_EQ(FileBytes(path), (std::vector<std::uint8_t>{'o', 'l', 'd'}));
    // Abandoned without Commit: the old file stays, the temporary goes.
  }
  EXPECT_EQ(FileBytes(path), (std::vector<std::uint8_t>{'o', 'l', 'd'}));
  EXPECT_EQ(FolderEntries(folder), std::vector<fs::path>{path});
  {
    AtomicFileStream file(path);
    file.Stream() << "ab";
    file.Commit();
  }
  EXPECT_EQ(FileBytes(path), (std::vector<std::uint8_t>{'a', 'b'}));
  EXPECT_EQ(FolderEntries(folder), std::vector<fs::path>{path});
  EXPECT_THROW(AtomicFileStream(folder / "no" / "file.csv"), core::FileError);
}

TEST(C3dWriter, MissingFolderIsAFileError) {
  const fs::path folder = FreshFolder("missing");
  const fs::path path = folder / "no" / "such" / "take.c3d";
  try {
    WriteC3d(MakeSyntheticFile(2, 1, 0, 0), path);
    FAIL() << "expected a core::FileError";
  } catch (const core::FileError& error) {
    EXPECT_EQ(error.path(), path);
  }
  EXPECT_FALSE(fs::exists(folder / "no"));
}

// ---------------------------------------------------------------------------
// Real files: read → write (float) → read, and the rewritten file against
// the reference summaries made by an independent decoder.

fs::path RealDataFolder() { return testing::RealC3dFolder(); }

std::vector<fs::path> RealFiles() {
  std::vector<fs::path> files;
  if (!fs::is_directory(RealDataFolder())) return files;
  for (const auto& entry : fs::directory_iterator(RealDataFolder())) {
    if (entry.path().extension() == ".c3d") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

using testing::TrimRight;

bool IsNumber(const nlohmann::json& value) { return value.is_number(); }

// points.rate is POINT:RATE; files without it use the header's rate.
float ReferenceRate(const nlohmann::json& reference) {
  const auto& rate = reference["points"]["rate"];
  return IsNumber(rate) ? rate.get<float>() : reference["points"]["header_frame_rate"].get<float>();
}

// point_labels, blank ones (and all of them when the file has none) as "".
std::vector<std::string> ReferenceLabels(const nlohmann::json& reference) {
  std::vector<std::string> labels;
  for (const auto& label : reference["point_labels"]) labels.push_back(TrimRight(label.get<std::string>()));
  labels.resize(reference["points"]["count"].get<std::size_t>());
  return labels;
}

// Checks the rewritten file's bytes, decoded here without ReadC3d, against
// the reference summary of the original.
void CheckBytesAgainstReference(const fs::path& written, const nlohmann::json& reference,
                                const std::string& name) {
  SCOPED_TRACE(name + " (bytes)");
  const RawC3d raw(FileBytes(written));
  ASSERT_EQ(raw.U8(0), 2);
  ASSERT_EQ(raw.U8(1), 0x50);
  ASSERT_EQ(raw.U8(raw.ParameterStart() + 3), 84);
  const int points = reference["points"]["count"].get<int>();
  EXPECT_EQ(raw.Word(2), points);
  const float scale = raw.WordFloat(7);
  ASSERT_LT(scale, 0.0f);  // float storage
  const RawC3d::Parameter* data_start = raw.Find("POINT", "DATA_START");
  ASSERT_NE(data_start, nullptr);
  EXPECT_EQ(raw.Number(*data_start, 0), raw.Word(9));

  // Frame count: header, or TRIAL beyond 65535.
  long long frames = static_cast<long long>(raw.Word(5)) - raw.Word(4) + 1;
  if (const RawC3d::Parameter* end = raw.Find("TRIAL", "ACTUAL_END_FIELD")) {
    const RawC3d::Parameter* start = raw.Find("TRIAL", "ACTUAL_START_FIELD");
    ASSERT_NE(start, nullptr);
    frames = (raw.U16(end->data) + 65536LL * raw.U16(end->data + 2)) -
             (raw.U16(start->data) + 65536LL * raw.U16(start->data + 2)) + 1;
  }
  EXPECT_EQ(frames, reference["frames"]["count"].get<long long>());

  const RawC3d::Parameter* rate = raw.Find("POINT", "RATE");
  ASSERT_NE(rate, nullptr);
  EXPECT_EQ(static_cast<float>(raw.Number(*rate, 0)), ReferenceRate(reference));

  std::vector<std::string> labels = raw.Family("POINT", "LABELS");
  labels.resize(static_cast<std::size_t>(points));
  EXPECT_EQ(labels, ReferenceLabels(reference));

  if (!reference["POINT:UNITS"].empty()) {
    const RawC3d::Parameter* units = raw.Find("POINT", "UNITS");
    ASSERT_NE(units, nullptr);
    EXPECT_EQ(raw.Strings(*units).front(), TrimRight(reference["POINT:UNITS"][0].get<std::string>()));
  }

  const int channels = reference["analog"]["channels"].get<int>();
  const int samples = reference["analog"]["samples_per_point_frame"].get<int>();
  EXPECT_EQ(raw.Word(3), channels * samples);
  if (channels > 0) {
    EXPECT_EQ(raw.Word(10), samples);
  }
  const std::size_t frame_bytes = 16 * static_cast<std::size_t>(points) +
                                  4 * static_cast<std::size_t>(channels) * static_cast<std::size_t>(samples);
  const std::size_t data = (static_cast<std::size_t>(raw.Word(9)) - 1) * 512;
  EXPECT_EQ(raw.size(), (data + static_cast<std::size_t>(frames) * frame_bytes + 511) / 512 * 512);

  for (const auto& sample_frame : reference["sample_frames"]) {
    const std::size_t index = sample_frame["index"].get<std::size_t>();
    const std::size_t frame = data + index * frame_bytes;
    for (int p = 0; p < points; ++p) {
      const std::size_t at = frame + 16 * static_cast<std::size_t>(p);
      const auto& xyz = sample_frame["xyz"][static_cast<std::size_t>(p)];
      for (int k = 0; k < 3; ++k) {
        if (IsNumber(xyz[static_cast<std::size_t>(k)])) {
          EXPECT_EQ(raw.F32(at + 4 * static_cast<std::size_t>(k)), xyz[static_cast<std::size_t>(k)].get<float>())
              << "frame " << index << " point " << p << " axis " << k;
        }
      }
      const float word4 = raw.F32(at + 12);
      const bool valid = word4 >= 0.0f && std::isfinite(raw.F32(at)) && std::isfinite(raw.F32(at + 4)) &&
                         std::isfinite(raw.F32(at + 8));
      const bool expected_valid = sample_frame["valid"][static_cast<std::size_t>(p)].get<bool>();
      EXPECT_EQ(valid, expected_valid) << "frame " << index << " point " << p;
      const auto& residual = sample_frame["residual"][static_cast<std::size_t>(p)];
      if (valid && expected_valid && IsNumber(residual) && std::trunc(word4) == word4 && word4 <= 65535.0f) {
        const int bits = static_cast<int>(word4);
        EXPECT_NEAR((bits & 0xFF) * std::abs(static_cast<double>(scale)), residual.get<double>(),
                    1e-6 * std::max(1.0, residual.get<double>()))
            << "frame " << index << " point " << p;
        EXPECT_EQ((bits >> 8) & 0x7F, sample_frame["camera_mask"][static_cast<std::size_t>(p)].get<int>())
            << "frame " << index << " point " << p;
      }
    }
  }

  if (channels > 0 && reference["analog"].contains("frame0_values")) {
    const RawC3d::Parameter* offset = raw.Find("ANALOG", "OFFSET");
    const RawC3d::Parameter* analog_scale = raw.Find("ANALOG", "SCALE");
    const RawC3d::Parameter* gen_scale = raw.Find("ANALOG", "GEN_SCALE");
    auto element = [&](const RawC3d::Parameter* p, int i, double fallback) {
      return p != nullptr && static_cast<std::size_t>(i) < p->ElementCount() ? raw.Number(*p, static_cast<std::size_t>(i)) : fallback;
    };
    const double gen = element(gen_scale, 0, 1.0);
    const auto& values = reference["analog"]["frame0_values"];
    for (int s = 0; s < samples && static_cast<std::size_t>(s) < values.size(); ++s) {
      for (int c = 0; c < channels; ++c) {
        const auto& expected = values[static_cast<std::size_t>(s)][static_cast<std::size_t>(c)];
        if (!IsNumber(expected)) continue;
        const double stored = raw.F32(data + 16 * static_cast<std::size_t>(points) +
                                      4 * static_cast<std::size_t>(s * channels + c));
        const double o = element(offset, c, 0.0);
        const double k = element(analog_scale, c, 1.0);
        const double physical = (stored - o) * k * gen;
        EXPECT_NEAR(physical, expected.get<double>(),
                    1e-6 * std::max({1.0, std::abs(expected.get<double>()), std::abs(o * k * gen)}))
            << "analog sample " << s << " channel " << c;
      }
    }
  }
}

// The reread file against the reference summary of the original.
void CheckReadAgainstReference(const C3dFile& reread, const nlohmann::json& reference,
                               const std::string& name) {
  SCOPED_TRACE(name + " (read back)");
  EXPECT_EQ(reread.data.frame_count, reference["frames"]["count"].get<int>());
  EXPECT_EQ(reread.data.point_count, reference["points"]["count"].get<int>());
  EXPECT_EQ(static_cast<float>(reread.PointRateHz()), ReferenceRate(reference));
  EXPECT_EQ(reread.PointLabels(), ReferenceLabels(reference));
  if (!reference["POINT:UNITS"].empty()) {
    EXPECT_EQ(reread.PointUnits(), TrimRight(reference["POINT:UNITS"][0].get<std::string>()));
  }
  EXPECT_EQ(reread.data.analog_channel_count, reference["analog"]["channels"].get<int>());
  for (const auto& sample_frame : reference["sample_frames"]) {
    const int index = sample_frame["index"].get<int>();
    for (int p = 0; p < reread.data.point_count; ++p) {
      const C3dPointSample& s = reread.data.Point(index, p);
      const std::size_t pi = static_cast<std::size_t>(p);
      const auto& xyz = sample_frame["xyz"][pi];
      if (IsNumber(xyz[0])) {
        EXPECT_EQ(s.x, xyz[0].get<float>()) << index << "/" << p;
      }
      if (IsNumber(xyz[1])) {
        EXPECT_EQ(s.y, xyz[1].get<float>()) << index << "/" << p;
      }
      if (IsNumber(xyz[2])) {
        EXPECT_EQ(s.z, xyz[2].get<float>()) << index << "/" << p;
      }
      EXPECT_EQ(s.valid, sample_frame["valid"][pi].get<bool>()) << index << "/" << p;
      const auto& residual = sample_frame["residual"][pi];
      if (IsNumber(residual) && sample_frame["valid"][pi].get<bool>()) {
        EXPECT_NEAR(s.residual, residual.get<double>(), 1e-6 * std::max(1.0, std::abs(residual.get<double>())))
            << index << "/" << p;
        EXPECT_EQ(s.camera_mask, sample_frame["camera_mask"][pi].get<int>()) << index << "/" << p;
      }
    }
  }
  if (reread.data.analog_channel_count > 0 && reference["analog"].contains("frame0_values")) {
    const auto& values = reference["analog"]["frame0_values"];
    const int channels = reread.data.analog_channel_count;
    for (std::size_t s = 0; s < values.size(); ++s) {
      for (int c = 0; c < channels; ++c) {
        const auto& expected = values[s][static_cast<std::size_t>(c)];
        if (!IsNumber(expected)) continue;
        const float actual = reread.data.analog[s * static_cast<std::size_t>(channels) + static_cast<std::size_t>(c)];
        EXPECT_NEAR(actual, expected.get<double>(), 1e-6 * std::max(1.0, std::abs(expected.get<double>())))
            << "analog sample " << s << " channel " << c;
      }
    }
  }
}

TEST(C3dWriterRealData, EveryReadableFileRoundTripsExactly) {
  const std::vector<fs::path> files = RealFiles();
  if (files.empty()) GTEST_SKIP() << "no real C3D files in " << RealDataFolder() << " (OPTICAP_SHARED_DATA_DIR)";
  const fs::path folder = FreshFolder("real");
  int round_tripped = 0;
  int checked_against_reference = 0;
  std::vector<std::string> unreadable;
  for (const fs::path& path : files) {
    const std::string name = path.filename().string();
    SCOPED_TRACE(name);
    C3dFile original;
    try {
      original = ReadC3d(path);
    } catch (const core::Error& error) {
      unreadable.push_back(error.what());
      continue;
    }
    const fs::path written = folder / name;
    ASSERT_NO_THROW(WriteC3d(original, written)) << name;
    const C3dFile reread = ReadC3d(written);
    struct RemoveWhenDone {
      const fs::path& path;
      ~RemoveWhenDone() { fs::remove(path); }
    } remove_when_done{written};

    EXPECT_EQ(reread.storage, C3dStorage::kFloat);
    ExpectSameSamples(original, reread);
    ExpectSameAnalog(original, reread);
    EXPECT_EQ(reread.PointLabels(), original.PointLabels());
    EXPECT_EQ(reread.PointDescriptions(), original.PointDescriptions());
    EXPECT_EQ(reread.AnalogLabels(), original.AnalogLabels());
    EXPECT_EQ(reread.PointUnits(), original.PointUnits());
    EXPECT_EQ(static_cast<float>(reread.PointRateHz()), static_cast<float>(original.PointRateHz()));
    EXPECT_EQ(static_cast<float>(reread.AnalogRateHz()), static_cast<float>(original.AnalogRateHz()));
    EXPECT_EQ(reread.FirstFrame(), original.FirstFrame());
    ExpectSameEvents(original.events, reread.events);
    ExpectSameEvents(original.header.header_events, reread.header.header_events);
    ExpectParametersKept(original, reread);
    // The rewritten file may repeat what the original's reading said about
    // its content (duplicate labels, odd fourth words, ...), nothing new;
    // except that a file without labels now has blank ones.
    std::set<std::string> original_warnings;
    for (const C3dWarning& warning : original.warnings) original_warnings.insert(warning.message);
    for (const C3dWarning& warning : reread.warnings) {
      if (original_warnings.count(warning.message) > 0) continue;
      if (original.Find("POINT", "LABELS") == nullptr &&
          warning.message.find("blank label") != std::string::npos) {
        continue;
      }
      ADD_FAILURE() << "reading the rewritten file warns: " << warning.message;
    }
    ++round_tripped;

    fs::path json_path = path;
    json_path += ".json";
    if (!fs::exists(json_path)) continue;
    std::ifstream json_stream(json_path);
    const nlohmann::json reference = nlohmann::json::parse(json_stream);
    CheckReadAgainstReference(reread, reference, name);
    CheckBytesAgainstReference(written, reference, name);
    ++checked_against_reference;
  }
  std::cout << "[ real data ] " << round_tripped << " of " << files.size()
            << " files round-tripped, " << checked_against_reference
            << " checked against their reference summaries\n";
  for (const std::string& reason : unreadable) std::cout << "[ unreadable ] " << reason << "\n";
  EXPECT_GT(round_tripped, 0);
  fs::remove_all(folder);
}

TEST(C3dWriterRealData, IntegerOutputIsWithinHalfAStep) {
  const fs::path data = RealDataFolder();
  if (!fs::is_directory(data)) GTEST_SKIP() << "no real C3D files in " << data << " (OPTICAP_SHARED_DATA_DIR)";
  const fs::path folder = FreshFolder("real_integer");
  // Float and integer originals, analog channels, 65535.0 fourth words.
  for (const std::string name : {"sample01_Eb015pr.c3d", "sample01_Eb015pi.c3d", "85_02.c3d",
                                 "sample07_16bitanalog.c3d", "sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"}) {
    SCOPED_TRACE(name);
    const C3dFile original = ReadC3d(data / name);
    const fs::path written = folder / name;
    WriteC3d(original, written, Options(C3dStorage::kInteger));
    const C3dFile reread = ReadC3d(written);
    ASSERT_EQ(reread.storage, C3dStorage::kInteger);
    ASSERT_EQ(reread.data.points.size(), original.data.points.size());
    const double scale = reread.header.scale_factor;
    ASSERT_GT(scale, 0.0);
    double largest = 0.0;
    for (const C3dPointSample& s : original.data.points) {
      if (s.valid) largest = std::max({largest, std::abs(double(s.x)), std::abs(double(s.y)), std::abs(double(s.z))});
    }
    // No valid sample off the origin (sample07): the fallback scale 0.1.
    EXPECT_FLOAT_EQ(static_cast<float>(scale), static_cast<float>(largest > 0 ? largest / 32000.0 : 0.1));
    int mismatches = 0;
    for (std::size_t i = 0; i < original.data.points.size() && mismatches < 10; ++i) {
      const C3dPointSample& a = original.data.points[i];
      const C3dPointSample& b = reread.data.points[i];
      const double tolerance = scale / 2 + 1e-6 * largest;
      const bool same = a.valid == b.valid &&
                        (!a.valid || (std::abs(a.x - b.x) <= tolerance && std::abs(a.y - b.y) <= tolerance &&
                                      std::abs(a.z - b.z) <= tolerance && a.camera_mask == b.camera_mask));
      if (!same) {
        ++mismatches;
        ADD_FAILURE() << "sample " << i << ": " << a.x << "," << a.y << "," << a.z << " vs " << b.x << ","
                      << b.y << "," << b.z;
      }
    }
    EXPECT_EQ(mismatches, 0);
    ASSERT_EQ(reread.data.analog.size(), original.data.analog.size());
    const int channels = reread.data.analog_channel_count;
    const C3dParameter* analog_scale = reread.Find("ANALOG", "SCALE");
    const double gen_scale = NumberOf(reread, "ANALOG", "GEN_SCALE");
    for (std::size_t i = 0; i < original.data.analog.size(); ++i) {
      const std::size_t channel = i % static_cast<std::size_t>(channels);
      const double step = std::abs(analog_scale->numbers.at(channel) * gen_scale);
      ASSERT_NEAR(original.data.analog[i], reread.data.analog[i], step / 2 + 1e-6 * std::abs(original.data.analog[i]))
          << "analog value " << i;
    }
    fs::remove(written);
  }
  fs::remove_all(folder);
}

}  // namespace
}  // namespace opticap::io
