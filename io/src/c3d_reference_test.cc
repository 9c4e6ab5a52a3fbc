// ReadC3d on the real files of OPTICAP_SHARED_DATA_DIR/c3d, against the
// reference summaries (<file>.json) made there by an independent decoder and
// checked against two other readers (see that folder's README.md for the
// fields and conventions). Files without a summary are read too and checked
// for consistency.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "c3d_test_sha256.h"
#include "io_test_support.h"
#include "opticap/core/error.h"
#include "opticap/io/c3d_reader.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kNoData = "no_data";

fs::path DataDirectory() { return testing::RealC3dFolder(); }

bool HasData() { return fs::is_directory(DataDirectory()); }

json LoadJson(const fs::path& path) {
  std::ifstream in(path);
  return json::parse(in);
}

// Names of the *.c3d files, with (true) or without (false) a verified summary.
std::vector<std::string> C3dFiles(bool with_reference) {
  std::vector<std::string> names;
  if (!HasData()) return {kNoData};
  for (const fs::directory_entry& entry : fs::directory_iterator(DataDirectory())) {
    if (entry.path().extension() != ".c3d") continue;
    fs::path summary = entry.path();
    summary += ".json";
    bool verified = false;
    if (fs::exists(summary)) verified = LoadJson(summary).value("verified", false);
    if (verified == with_reference) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  if (names.empty()) names.push_back(kNoData);
  return names;
}

std::string TestName(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param;
  if (name.size() > 4 && name.substr(name.size() - 4) == ".c3d") name.resize(name.size() - 4);
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

// JSON strings hold the file's bytes as code points 0..255 (Latin-1).
std::string Latin1Bytes(const std::string& utf8) {
  std::string bytes;
  for (std::size_t i = 0; i < utf8.size();) {
    const auto c = static_cast<unsigned char>(utf8[i]);
    if (c < 0x80) {
      bytes.push_back(static_cast<char>(c));
      i += 1;
    } else {
      // Two-byte UTF-8 sequences cover U+0080..U+07FF; only up to U+00FF occur.
      const auto c2 = static_cast<unsigned char>(utf8[i + 1]);
      bytes.push_back(static_cast<char>(((c & 0x1F) << 6) | (c2 & 0x3F)));
      i += 2;
    }
  }
  return bytes;
}

std::string ParameterTypeName(C3dParameterType type) { return std::string(ToString(type)); }

// "%.3f" as the summaries print coordinates, "-0.000" written "0.000".
void AppendCoordinate(std::string& text, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.3f", value);
  if (std::string_view(buffer) == "-0.000") {
    text += "0.000";
  } else {
    text += buffer;
  }
}

// The summaries' text hash over all samples; `coordinate` gives the double
// printed for (sample, axis).
template <typename Coordinate>
std::string SampleHash(const C3dFile& file, Coordinate coordinate) {
  testing::Sha256 sha;
  std::string line;
  for (const C3dPointSample& sample : file.data.points) {
    line.clear();
    if (!sample.valid) {
      line = "nan,nan,nan\n";
    } else {
      for (int axis = 0; axis < 3; ++axis) {
        AppendCoordinate(line, coordinate(sample, axis));
        line += axis < 2 ? ',' : '\n';
      }
    }
    sha.Update(line);
  }
  return sha.HexDigest();
}

float Axis(const C3dPointSample& sample, int axis) {
  return axis == 0 ? sample.x : axis == 1 ? sample.y : sample.z;
}

// Reads `path`; a reader error fails the test (fatally) with its message.
void ReadOrFail(const fs::path& path, C3dFile& file) {
  try {
    file = ReadC3d(path);
  } catch (const core::Error& error) {
    FAIL() << error.what();
  }
}

// The warnings of a reading, one indented line each.
std::string WarningLines(const C3dFile& file) {
  std::string lines;
  for (const C3dWarning& w : file.warnings) lines += "  " + w.message + "\n";
  return lines;
}

// Events the EVENT group of a summary lists: (label, minutes * 60 + seconds).
std::vector<std::pair<std::string, double>> ExpectedGroupEvents(const json& reference) {
  std::vector<std::pair<std::string, double>> events;
  for (const json& group : reference["parameters"]) {
    if (group["name"] != "EVENT") continue;
    std::map<std::string, json> parameters;
    for (const json& p : group["parameters"]) parameters[p["name"]] = p;
    if (!parameters.count("TIMES")) return events;
    const json& times = parameters["TIMES"]["values"];
    std::size_t count = times.size() / 2;
    if (parameters.count("USED")) {
      count = std::min<std::size_t>(count, parameters["USED"]["values"][0].get<std::size_t>());
    }
    for (std::size_t i = 0; i < count; ++i) {
      std::string label;
      if (parameters.count("LABELS") && i < parameters["LABELS"]["values"].size()) {
        label = testing::TrimRight(Latin1Bytes(parameters["LABELS"]["values"][i]));
      }
      events.emplace_back(label, times[2 * i].get<double>() * 60.0 + times[2 * i + 1].get<double>());
    }
  }
  return events;
}

// The digest the comparisons below rely on, on the FIPS 180-2 examples.
TEST(C3dTestSha256, KnownDigests) {
  auto digest = [](std::string_view text) {
    testing::Sha256 sha;
    sha.Update(text);
    return sha.HexDigest();
  };
  EXPECT_EQ(digest(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(digest("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(digest("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  testing::Sha256 pieces;
  pieces.Update("abcdbcdecdefdefgefgh");
  pieces.Update("fghighijhijkijkljklmklmnlmnomnopnopq");
  EXPECT_EQ(pieces.HexDigest(), digest("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"));
}

// A real file of the data set, named by the test parameter (kNoData when
// there is none: the test is skipped).
class C3dRealFile : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == kNoData) {
      GTEST_SKIP() << "C3D reference data not found at " << DataDirectory();
    }
  }
  fs::path Path() const { return DataDirectory() / GetParam(); }
};

class C3dReference : public C3dRealFile {};

TEST(C3dReferenceData, IsPresent) {
  if (!HasData()) {
    GTEST_SKIP() << "C3D reference data not found at " << DataDirectory()
                 << " (OPTICAP_SHARED_DATA_DIR); real-file tests skipped";
  }
  // The data set holds 62 files, most with a verified summary.
  EXPECT_GE(C3dFiles(true).size(), 40u);
  EXPECT_GE(C3dFiles(false).size(), 5u);
}

TEST_P(C3dReference, MatchesTheReferenceSummary) {
  const fs::path path = Path();
  fs::path summary_path = path;
  summary_path += ".json";
  const json reference = LoadJson(summary_path);
  C3dFile file;
  ASSERT_NO_FATAL_FAILURE(ReadOrFail(path, file));
  SCOPED_TRACE("warnings:\n" + WarningLines(file));

  // Processor, storage, scale.
  EXPECT_EQ(static_cast<int>(file.processor), reference["processor"]["code"].get<int>());
  const bool integer = reference["storage"]["type"] == "int16";
  EXPECT_EQ(file.storage, integer ? C3dStorage::kInteger : C3dStorage::kFloat);
  const double scale = reference["storage"]["POINT:SCALE"].get<double>();
  EXPECT_EQ(static_cast<double>(file.header.scale_factor),
            reference["storage"]["header_scale_factor"].get<double>());

  // Frames, points, rates, labels, units.
  const json& frames = reference["frames"];
  ASSERT_EQ(file.data.frame_count, frames["count"].get<int>());
  EXPECT_EQ(file.header.first_frame, frames["header_first_frame"].get<int>());
  EXPECT_EQ(file.header.last_frame, frames["header_last_frame"].get<int>());
  EXPECT_EQ(file.FirstFrame(), frames["header_first_frame"].get<int>());
  ASSERT_EQ(file.data.point_count, reference["points"]["count"].get<int>());
  const json& points = reference["points"];
  const double point_rate = points["rate"].is_null() ? points["header_frame_rate"].get<double>()
                                                     : points["rate"].get<double>();
  EXPECT_EQ(file.PointRateHz(), point_rate);
  const std::vector<std::string> labels = file.PointLabels();
  ASSERT_EQ(labels.size(), static_cast<std::size_t>(file.data.point_count));
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::string expected = i < reference["point_labels"].size()
                                     ? Latin1Bytes(reference["point_labels"][i])
                                     : std::string();
    EXPECT_EQ(labels[i], expected) << "label " << i;
  }
  const json& units = reference["POINT:UNITS"];
  const std::string expected_units =
      units.empty() || testing::TrimRight(Latin1Bytes(units[0])).empty() ? "mm" : Latin1Bytes(units[0]);
  EXPECT_EQ(file.PointUnits(), expected_units);

  // Header.
  const json& header = reference["header"];
  EXPECT_EQ(file.header.parameter_block, header["parameter_block"].get<int>());
  EXPECT_EQ(file.header.point_count, header["point_count"].get<int>());
  EXPECT_EQ(file.header.analog_words_per_frame,
            header["analog_samples_per_frame_all_channels"].get<int>());
  EXPECT_EQ(file.header.analog_samples_per_frame, header["analog_samples_per_point_frame"].get<int>());
  EXPECT_EQ(file.header.data_start_block, header["data_start_block"].get<int>());
  EXPECT_EQ(file.header.max_interpolation_gap, header["max_interpolation_gap"].get<int>());
  EXPECT_EQ(static_cast<double>(file.header.frame_rate_hz), header["frame_rate"].get<double>());
  EXPECT_EQ(file.header.has_label_range_section, header["word148_label_range_key"] == 12345);
  EXPECT_EQ(file.header.events_use_4char_labels, header["word150_event_label_key"] == 12345);
  EXPECT_EQ(file.parameter_block_count, reference["parameter_section"]["n_blocks"].get<int>());

  // Header events.
  const json& header_events = header["events"];
  ASSERT_EQ(file.header.header_events.size(), header_events.size());
  for (std::size_t i = 0; i < header_events.size(); ++i) {
    const C3dEvent& event = file.header.header_events[i];
    EXPECT_EQ(event.label, testing::TrimRight(Latin1Bytes(header_events[i]["label"])));
    EXPECT_EQ(event.time_s, header_events[i]["time_s"].get<double>());
    EXPECT_EQ(event.displayed, header_events[i]["display_flag"].get<int>() != 0);
  }
  // File events: the EVENT group's, else the header's.
  const std::vector<std::pair<std::string, double>> group_events = ExpectedGroupEvents(reference);
  if (!group_events.empty()) {
    ASSERT_EQ(file.events.size(), group_events.size());
    for (std::size_t i = 0; i < group_events.size(); ++i) {
      EXPECT_EQ(file.events[i].label, group_events[i].first);
      EXPECT_EQ(file.events[i].time_s, group_events[i].second);
    }
  } else {
    EXPECT_EQ(file.events.size(), file.header.header_events.size());
  }

  // Analog.
  const json& analog = reference["analog"];
  const int channels = analog["channels"].get<int>();
  ASSERT_EQ(file.data.analog_channel_count, channels);
  if (channels > 0) {
    const int samples = analog["samples_per_point_frame"].get<int>();
    EXPECT_EQ(file.data.analog_samples_per_frame, samples);
    EXPECT_EQ(file.data.analog.size(),
              static_cast<std::size_t>(file.data.frame_count) * samples * channels);
    const double analog_rate =
        analog["rate"].is_null() ? point_rate * samples : analog["rate"].get<double>();
    EXPECT_EQ(file.AnalogRateHz(), analog_rate);
    const std::vector<std::string> analog_labels = file.AnalogLabels();
    ASSERT_EQ(analog_labels.size(), static_cast<std::size_t>(channels));
    for (std::size_t c = 0; c < analog_labels.size(); ++c) {
      const std::string expected =
          c < analog["labels"].size() ? Latin1Bytes(analog["labels"][c]) : std::string();
      EXPECT_EQ(analog_labels[c], expected) << "analog label " << c;
    }
    // Physical values of the first and last frame, as float32.
    auto check_frame = [&](const json& values, int frame, const char* which) {
      if (values.is_null()) return;
      ASSERT_EQ(values.size(), static_cast<std::size_t>(samples)) << which;
      int mismatches = 0;
      for (int s = 0; s < samples; ++s) {
        for (int c = 0; c < channels; ++c) {
          const float expected = static_cast<float>(values[s][c].get<double>());
          const float actual =
              file.data.analog[(static_cast<std::size_t>(frame) * samples + s) * channels + c];
          if (actual != expected && mismatches++ < 5) {
            ADD_FAILURE() << which << " analog sample " << s << " channel " << c << ": "
                          << actual << " != " << expected;
          }
        }
      }
      EXPECT_EQ(mismatches, 0) << which;
    };
    check_frame(analog["frame0_values"], 0, "first frame");
    check_frame(analog["last_frame_values"], file.data.frame_count - 1, "last frame");
  }

  // The whole parameter section. The summaries list groups by id, the
  // reader in file order.
  const json& groups = reference["parameters"];
  std::vector<const C3dGroup*> by_id;
  for (const C3dGroup& group : file.groups) by_id.push_back(&group);
  std::stable_sort(by_id.begin(), by_id.end(),
                   [](const C3dGroup* a, const C3dGroup* b) { return a->id < b->id; });
  ASSERT_EQ(by_id.size(), groups.size());
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const C3dGroup& group = *by_id[g];
    const json& expected = groups[g];
    SCOPED_TRACE("group " + expected["name"].get<std::string>());
    EXPECT_EQ(group.id, expected["id"].get<int>());
    EXPECT_EQ(group.name, Latin1Bytes(expected["name"]));
    EXPECT_EQ(group.description, Latin1Bytes(expected["description"]));
    EXPECT_EQ(group.locked, expected["locked"].get<bool>());
    ASSERT_EQ(group.parameters.size(), expected["parameters"].size());
    for (std::size_t p = 0; p < group.parameters.size(); ++p) {
      const C3dParameter& parameter = group.parameters[p];
      const json& e = expected["parameters"][p];
      SCOPED_TRACE("parameter " + e["name"].get<std::string>());
      EXPECT_EQ(parameter.name, Latin1Bytes(e["name"]));
      EXPECT_EQ(ParameterTypeName(parameter.type), e["type"].get<std::string>());
      EXPECT_EQ(parameter.dimensions, e["dims"].get<std::vector<int>>());
      EXPECT_EQ(parameter.locked, e["locked"].get<bool>());
      EXPECT_EQ(parameter.description, Latin1Bytes(e["description"]));
      if (parameter.type == C3dParameterType::kChar) {
        std::string chars;
        for (const json& value : e["values"]) chars += Latin1Bytes(value);
        EXPECT_EQ(parameter.chars, chars);
      } else {
        const std::vector<double> values = e["values"].get<std::vector<double>>();
        EXPECT_EQ(parameter.numbers, values);
      }
    }
  }

  // Sample frames: every point of frames 0, 1, n/2, n-1.
  const double abs_scale = std::fabs(static_cast<double>(static_cast<float>(scale)));
  for (const json& sample_frame : reference["sample_frames"]) {
    const int index = sample_frame["index"].get<int>();
    SCOPED_TRACE("frame index " + std::to_string(index));
    EXPECT_EQ(file.FirstFrame() + index, sample_frame["frame_number"].get<int>());
    for (int p = 0; p < file.data.point_count; ++p) {
      const C3dPointSample& s = file.data.Point(index, p);
      const bool valid = sample_frame["valid"][p].get<bool>();
      EXPECT_EQ(s.valid, valid) << "point " << p;
      for (int axis = 0; axis < 3; ++axis) {
        const json& stored = sample_frame["xyz"][p][axis];
        if (stored.is_null()) {  // JSON has no NaN: a stored NaN is written null
          EXPECT_TRUE(std::isnan(Axis(s, axis))) << "point " << p;
          continue;
        }
        const double expected = stored.get<double>();
        if (integer) {
          // int16 * POINT:SCALE in double, kept as float32: within half a
          // scale step, and in fact the nearest float.
          EXPECT_LE(std::fabs(Axis(s, axis) - expected), abs_scale / 2) << "point " << p;
          EXPECT_EQ(Axis(s, axis), static_cast<float>(expected)) << "point " << p;
          EXPECT_EQ(Axis(s, axis),
                    static_cast<float>(sample_frame["xyz_int16"][p][axis].get<int>() * static_cast<double>(static_cast<float>(scale))));
        } else {
          EXPECT_EQ(static_cast<double>(Axis(s, axis)), expected) << "point " << p;
        }
      }
      EXPECT_EQ(static_cast<double>(s.word4), sample_frame["word4"][p].get<double>()) << p;
      const json& residual = sample_frame["residual"][p];
      const json& mask = sample_frame["camera_mask"][p];
      if (residual.is_null()) {
        EXPECT_EQ(s.residual, -1.0f) << "point " << p << " (residual undefined)";
      } else {
        EXPECT_EQ(s.residual, static_cast<float>(residual.get<double>())) << "point " << p;
      }
      if (!mask.is_null()) {
        EXPECT_EQ(static_cast<int>(s.camera_mask), valid ? mask.get<int>() : 0) << "point " << p;
      }
    }
  }

  // Missing samples, per point and in all.
  std::vector<int> missing_per_point(static_cast<std::size_t>(file.data.point_count), 0);
  int missing = 0;
  for (std::size_t i = 0; i < file.data.points.size(); ++i) {
    if (file.data.points[i].valid) continue;
    ++missing;
    ++missing_per_point[i % static_cast<std::size_t>(file.data.point_count)];
  }
  EXPECT_EQ(missing, reference["missing_samples"].get<int>());
  EXPECT_EQ(missing_per_point, reference["missing_per_point"].get<std::vector<int>>());
  EXPECT_EQ(static_cast<int>(file.data.points.size()), reference["total_samples"].get<int>());

  // Every sample, through the summaries' text hash.
  const float scale_f = static_cast<float>(scale);
  auto as_float = [](const C3dPointSample& s, int axis) { return static_cast<double>(Axis(s, axis)); };
  // For int16 files the double value is int16 * scale; the float32 kept here
  // is its nearest float, from which the int16 is exactly recovered.
  auto as_double = [&](const C3dPointSample& s, int axis) {
    if (!integer) return as_float(s, axis);
    const double stored = std::round(static_cast<double>(Axis(s, axis)) / scale_f);
    return stored * static_cast<double>(scale_f);
  };
  EXPECT_EQ(SampleHash(file, as_float), reference["xyz_sha256_round1e-3_from_float32"]);
  EXPECT_EQ(SampleHash(file, as_double), reference["xyz_sha256_round1e-3"]);

  // The lenient reading of missing samples.
  C3dReadOptions lenient;
  lenient.lenient_missing = true;
  const C3dFile lenient_file = ReadC3d(path, lenient);
  int lenient_missing = 0;
  for (const C3dPointSample& s : lenient_file.data.points) lenient_missing += s.valid ? 0 : 1;
  EXPECT_EQ(lenient_missing, reference["missing_samples_lenient"].get<int>());
  EXPECT_EQ(SampleHash(lenient_file, as_double), reference["xyz_sha256_round1e-3_lenient"]);
  for (const json& sample_frame : reference["sample_frames"]) {
    const int index = sample_frame["index"].get<int>();
    for (int p = 0; p < file.data.point_count; ++p) {
      EXPECT_EQ(lenient_file.data.Point(index, p).valid, sample_frame["valid_lenient"][p].get<bool>())
          << "lenient, frame index " << index << " point " << p;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(RealFiles, C3dReference, ::testing::ValuesIn(C3dFiles(true)), TestName);

// Files without a summary: they read, and what they hold is consistent.
class C3dUnreferenced : public C3dRealFile {};

TEST_P(C3dUnreferenced, ReadsConsistently) {
  const fs::path path = Path();
  C3dFile file;
  ASSERT_NO_FATAL_FAILURE(ReadOrFail(path, file));
  SCOPED_TRACE("warnings:\n" + WarningLines(file));
  EXPECT_GT(file.data.frame_count, 0);
  EXPECT_GT(file.PointRateHz(), 0.0);
  EXPECT_TRUE(std::isfinite(file.PointRateHz()));
  const std::vector<std::string> labels = file.PointLabels();
  EXPECT_EQ(labels.size(), static_cast<std::size_t>(file.data.point_count));
  EXPECT_EQ(file.data.points.size(),
            static_cast<std::size_t>(file.data.frame_count) * file.data.point_count);
  EXPECT_EQ(file.data.analog.size(), static_cast<std::size_t>(file.data.frame_count) *
                                         file.data.analog_channel_count *
                                         file.data.analog_samples_per_frame);
  if (file.data.analog_channel_count > 0) {
    EXPECT_GT(file.AnalogRateHz(), 0.0);
    EXPECT_EQ(file.AnalogLabels().size(), static_cast<std::size_t>(file.data.analog_channel_count));
  }
  // Labels: as many as points, and named where the file names them (LABELS2
  // and on for files beyond 255 points).
  if (file.Find("POINT", "LABELS") != nullptr) {
    std::size_t named = 0;
    for (const std::string& label : labels) named += label.empty() ? 0 : 1;
    EXPECT_GT(named, labels.size() / 2);
    if (file.data.point_count > 255) {
      ASSERT_NE(file.Find("POINT", "LABELS2"), nullptr);
      EXPECT_FALSE(labels[255].empty());
      EXPECT_FALSE(labels.back().empty());
    }
  }
  std::size_t valid = 0;
  for (const C3dPointSample& s : file.data.points) {
    if (!s.valid) continue;
    ++valid;
    ASSERT_TRUE(std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.z));
    ASSERT_GE(s.word4, 0.0f);
  }
  for (float value : file.data.analog) ASSERT_FALSE(std::isnan(value));
  // c3d.org's notes on sample 16: the SIMI files mark every sample invalid.
  if (GetParam() == "sample16_giant.c3d") {
    EXPECT_EQ(valid, 0u);
  } else if (file.data.point_count > 0) {
    EXPECT_GT(valid, 0u);
  }
  // Frames read are frames the file holds.
  const std::uint64_t word_bytes = file.storage == C3dStorage::kFloat ? 4 : 2;
  const std::uint64_t frame_bytes =
      (4 * static_cast<std::uint64_t>(file.data.point_count) +
       static_cast<std::uint64_t>(file.data.analog_channel_count) * file.data.analog_samples_per_frame) *
      word_bytes;
  EXPECT_LE((static_cast<std::uint64_t>(file.header.data_start_block) - 1) * 512 +
                frame_bytes * static_cast<std::uint64_t>(file.data.frame_count),
            fs::file_size(path));
}

INSTANTIATE_TEST_SUITE_P(RealFiles, C3dUnreferenced, ::testing::ValuesIn(C3dFiles(false)),
                         TestName);

// The SGI twin of sample02 has no summary; it holds the same data as the
// Intel file, so every value must agree.
TEST(C3dTwins, SgiRealMatchesPcReal) {
  const fs::path sgi = DataDirectory() / "sample02_sgi_real.c3d";
  const fs::path pc = DataDirectory() / "sample02_pc_real.c3d";
  if (!fs::exists(sgi) || !fs::exists(pc)) {
    GTEST_SKIP() << "sample02 files not found in " << DataDirectory();
  }
  const C3dFile a = ReadC3d(sgi);
  const C3dFile b = ReadC3d(pc);
  EXPECT_EQ(a.processor, C3dProcessor::kSgiMips);
  EXPECT_EQ(b.processor, C3dProcessor::kIntel);
  ASSERT_EQ(a.data.frame_count, b.data.frame_count);
  ASSERT_EQ(a.data.point_count, b.data.point_count);
  EXPECT_EQ(a.PointLabels(), b.PointLabels());
  EXPECT_EQ(a.PointRateHz(), b.PointRateHz());
  ASSERT_EQ(a.data.points.size(), b.data.points.size());
  for (std::size_t i = 0; i < a.data.points.size(); ++i) {
    ASSERT_TRUE(testing::EqualSamples(a.data.points[i], b.data.points[i])) << i;
  }
  EXPECT_EQ(a.data.analog, b.data.analog);
  // Same parameters and values (the two files store them in different orders).
  ASSERT_EQ(a.groups.size(), b.groups.size());
  for (const C3dGroup& group : a.groups) {
    const C3dGroup* twin = b.FindGroup(group.name);
    ASSERT_NE(twin, nullptr) << group.name;
    EXPECT_EQ(group.parameters.size(), twin->parameters.size()) << group.name;
    for (const C3dParameter& parameter : group.parameters) {
      const C3dParameter* other = twin->Find(parameter.name);
      ASSERT_NE(other, nullptr) << group.name << ":" << parameter.name;
      EXPECT_EQ(parameter.dimensions, other->dimensions) << group.name << ":" << parameter.name;
      EXPECT_EQ(parameter.chars, other->chars) << group.name << ":" << parameter.name;
      EXPECT_EQ(parameter.numbers, other->numbers) << group.name << ":" << parameter.name;
    }
  }
}

}  // namespace
}  // namespace opticap::io
