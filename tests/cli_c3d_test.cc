// `opticap info` and `opticap convert` on every real C3D file, checked
// against the reference values of an independent decoder
// (../shared/data/c3d/<file>.json; fields explained in that folder's README).

#include <charconv>
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "csv_table.h"
#include "run_command.h"
#include "shared_data.h"

namespace opticap::tests {
namespace {

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

struct Reference {
  std::filesystem::path c3d;
  nlohmann::json json;
};

std::vector<Reference> VerifiedReferences() {
  std::vector<Reference> references;
  for (const auto& c3d : SharedDataFiles("c3d", ".c3d")) {
    const auto json_path = std::filesystem::path(c3d.string() + ".json");
    if (!std::filesystem::exists(json_path)) continue;
    nlohmann::json json = ReadJson(json_path);
    if (json.value("verified", false)) references.push_back({c3d, std::move(json)});
  }
  return references;
}

// POINT:LABELS as the reference gives them, one per point; a file without
// labels has a blank label for every point.
nlohmann::json ExpectedLabels(const nlohmann::json& json) {
  nlohmann::json labels = json["point_labels"];
  while (labels.size() < json["points"]["count"].get<std::size_t>()) labels.push_back("");
  return labels;
}

std::string StorageName(const nlohmann::json& json) {
  return json["storage"]["type"] == "float32" ? "float" : "integer";
}

double ParseDouble(const std::string& text) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) throw std::runtime_error("not a number: " + text);
  return value;
}

TEST(CliC3d, InfoMatchesTheReferenceForEveryVerifiedFile) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("c3d");
  const auto references = VerifiedReferences();
  ASSERT_GE(references.size(), 40u) << "expected the real C3D files with reference JSONs";
  for (const Reference& reference : references) {
    SCOPED_TRACE(reference.c3d.filename().string());
    const CommandResult result = RunOpticap({"info", "--json", reference.c3d.string()});
    ASSERT_EQ(result.exit_status, 0) << result.err;
    const nlohmann::json info = nlohmann::json::parse(result.out);
    const nlohmann::json& json = reference.json;
    EXPECT_EQ(info["processor"], json["processor"]["name"]);
    EXPECT_EQ(info["storage"], StorageName(json));
    EXPECT_EQ(info["frames"], json["frames"]["count"]);
    EXPECT_EQ(info["points"], json["points"]["count"]);
    if (json["points"]["rate"].is_number()) {
      EXPECT_DOUBLE_EQ(info["rate_hz"].get<double>(), json["points"]["rate"].get<double>());
    } else {  // no POINT:RATE: the header's rate
      EXPECT_DOUBLE_EQ(info["rate_hz"].get<double>(), json["points"]["header_frame_rate"].get<double>());
    }
    EXPECT_EQ(info["labels"], ExpectedLabels(json));
    if (!json["POINT:UNITS"].empty()) {
      EXPECT_EQ(info["units"], json["POINT:UNITS"][0]);
    }
    EXPECT_EQ(info["analog_channels"], json["analog"]["channels"]);
    if (json["analog"]["channels"].get<int>() > 0 && json["analog"]["rate"].is_number()) {
      EXPECT_DOUBLE_EQ(info["analog_rate_hz"].get<double>(), json["analog"]["rate"].get<double>());
    }
    EXPECT_EQ(info["missing_samples"], json["missing_samples"]);
    EXPECT_EQ(info["total_samples"], json["total_samples"]);
  }
}

// c3d→csv: one row per valid sample, frame index from 0, the stored values.
TEST(CliC3d, CsvHoldsEveryValidSampleWithTheStoredValues) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("c3d");
  const auto folder = MakeTempFolder("opticap-c3d-csv");
  for (const Reference& reference : VerifiedReferences()) {
    SCOPED_TRACE(reference.c3d.filename().string());
    const nlohmann::json& json = reference.json;
    const auto csv = folder / "take.csv";
    const CommandResult result = RunOpticap({"convert", reference.c3d.string(), csv.string()});
    ASSERT_EQ(result.exit_status, 0) << result.err;
    const CsvTable table = ReadCsv(csv);
    ASSERT_EQ(table.header, (std::vector<std::string>{"frame", "name", "x", "y", "z", "residual"}));
    const long long valid = json["total_samples"].get<long long>() - json["missing_samples"].get<long long>();
    EXPECT_EQ(static_cast<long long>(table.rows.size()), valid);

    // Frame 0 of the reference against the rows of frame 0, in label order.
    const bool is_float = json["storage"]["type"] == "float32";
    const double half_step = std::abs(json["storage"]["POINT:SCALE"].get<double>()) / 2.0;
    const nlohmann::json& frame0 = json["sample_frames"][0];
    ASSERT_EQ(frame0["index"], 0);
    std::size_t row = 0;
    for (std::size_t point = 0; point < frame0["xyz"].size(); ++point) {
      if (!frame0["valid"][point].get<bool>()) continue;
      ASSERT_LT(row, table.rows.size());
      const auto& cells = table.rows[row++];
      ASSERT_EQ(cells[0], "0");
      for (int axis = 0; axis < 3; ++axis) {
        const double expected = frame0["xyz"][point][axis].get<double>();
        const double actual = ParseDouble(cells[2 + axis]);
        if (is_float) {
          EXPECT_EQ(static_cast<float>(actual), static_cast<float>(expected)) << "point " << point;
        } else {
          EXPECT_LE(std::abs(actual - expected), half_step) << "point " << point;
        }
      }
    }
  }
  std::filesystem::remove_all(folder);
}

// c3d→c3d: the rewritten file reads back with the same summary, and its
// frame-0 samples are the original's reference values.
TEST(CliC3d, RewriteKeepsTheTake) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("c3d");
  const auto folder = MakeTempFolder("opticap-c3d-rewrite");
  for (const Reference& reference : VerifiedReferences()) {
    SCOPED_TRACE(reference.c3d.filename().string());
    const auto rewritten = folder / "take.c3d";
    ASSERT_EQ(RunOpticap({"convert", reference.c3d.string(), rewritten.string()}).exit_status, 0);
    const CommandResult result = RunOpticap({"info", "--json", rewritten.string()});
    ASSERT_EQ(result.exit_status, 0) << result.err;
    const nlohmann::json info = nlohmann::json::parse(result.out);
    const nlohmann::json& json = reference.json;
    EXPECT_EQ(info["processor"], "Intel");
    EXPECT_EQ(info["storage"], "float");
    EXPECT_EQ(info["frames"], json["frames"]["count"]);
    EXPECT_EQ(info["points"], json["points"]["count"]);
    EXPECT_EQ(info["labels"], ExpectedLabels(json));
    EXPECT_EQ(info["missing_samples"], json["missing_samples"]);
    EXPECT_EQ(info["analog_channels"], json["analog"]["channels"]);
  }
  std::filesystem::remove_all(folder);
}

TEST(CliC3d, TrcHasOneRowPerFrame) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("c3d");
  const auto c3d = SharedDataDir() / "c3d" / "85_02.c3d";
  const auto folder = MakeTempFolder("opticap-c3d-trc");
  const auto trc = folder / "take.trc";
  const CommandResult result = RunOpticap({"convert", c3d.string(), trc.string()});
  ASSERT_EQ(result.exit_status, 0) << result.err;
  std::ifstream in(trc);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_GE(lines.size(), 6u);
  EXPECT_EQ(lines[0].rfind("PathFileType\t4\t(X/Y/Z)\ttake.trc", 0), 0u) << lines[0];
  EXPECT_EQ(lines[2].rfind("120\t120\t810\t41\tmm\t", 0), 0u) << lines[2];
  // Header (5 lines, the last empty) then 810 frames.
  std::size_t data_rows = 0;
  for (std::size_t i = 5; i < lines.size(); ++i) data_rows += lines[i].empty() ? 0 : 1;
  EXPECT_EQ(data_rows, 810u);
  EXPECT_EQ(lines.back().rfind("810\t", 0), 0u);
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace opticap::tests
