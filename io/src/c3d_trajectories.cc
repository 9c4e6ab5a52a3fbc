#include "opticap/io/c3d_trajectories.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <unordered_set>
#include <utility>

#include "opticap/core/error.h"
#include "opticap/io/c3d_writer.h"

namespace opticap::io {
namespace {

constexpr double kConvertedIntegerRange = 32000.0;
constexpr double kFallbackScaleMetres = 1e-4;  // 0.1 mm
constexpr int kMaxHeaderFrame = 65535;
constexpr std::uint32_t kC3dCameraMaskBits = 0x7F;
constexpr std::size_t kMaxLabelLength = 255;
constexpr std::string_view kSoftware = "opticap";

struct UnitSpelling {
  std::string_view spelling;
  std::string_view canonical;
};

constexpr std::array<UnitSpelling, 6> kShortUnits{{
    {"mm", "mm"}, {"cm", "cm"}, {"dm", "dm"}, {"m", "m"}, {"in", "in"}, {"ft", "ft"}}};

constexpr std::array<UnitSpelling, 12> kUnitWords{{{"millimetre", "mm"},
                                                   {"millimeter", "mm"},
                                                   {"centimetre", "cm"},
                                                   {"centimeter", "cm"},
                                                   {"decimetre", "dm"},
                                                   {"decimeter", "dm"},
                                                   {"metre", "m"},
                                                   {"meter", "m"},
                                                   {"inches", "in"},
                                                   {"inch", "in"},
                                                   {"foot", "ft"},
                                                   {"feet", "ft"}}};

double MetresPerCanonicalUnit(std::string_view canonical) {
  if (canonical == "mm") return 1e-3;
  if (canonical == "cm") return 1e-2;
  if (canonical == "dm") return 1e-1;
  if (canonical == "m") return 1.0;
  if (canonical == "in") return 0.0254;
  return 0.3048;  // ft
}

std::string Trimmed(std::string_view text) {
  const auto blank = [](char c) { return std::isspace(static_cast<unsigned char>(c)) || c == '\0'; };
  std::size_t begin = 0;
  std::size_t end = text.size();
  while (begin < end && blank(text[begin])) ++begin;
  while (end > begin && blank(text[end - 1])) --end;
  return std::string(text.substr(begin, end - begin));
}

std::string Lower(std::string_view text) {
  std::string result(text);
  for (char& c : result) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return result;
}

C3dParameter Int16(std::string name, double value, std::string description) {
  return C3dParameter::Numeric(std::move(name), C3dParameterType::kInt16, {value}, {}, std::move(description));
}

C3dParameter Float(std::string name, double value, std::string description) {
  return C3dParameter::Numeric(std::move(name), C3dParameterType::kFloat,
                 {static_cast<double>(static_cast<float>(value))}, {}, std::move(description));
}

// TRIAL's frame numbers: two 16-bit words, low first, as a signed reading
// of the stored words gives them.
C3dParameter FrameNumber(std::string name, long long frame, std::string description) {
  auto signed_word = [](long long word) {
    return static_cast<double>(static_cast<std::int16_t>(static_cast<std::uint16_t>(word & 0xFFFF)));
  };
  return C3dParameter::Numeric(std::move(name), C3dParameterType::kInt16,
                 {signed_word(frame), signed_word(frame >> 16)}, {2}, std::move(description));
}

void Append(C3dGroup& group, std::vector<C3dParameter> parameters) {
  for (C3dParameter& parameter : parameters) group.parameters.push_back(std::move(parameter));
}

C3dGroup MakeGroup(int id, std::string name, std::string description) {
  C3dGroup group;
  group.id = id;
  group.name = std::move(name);
  group.description = std::move(description);
  return group;
}

}  // namespace

std::string CanonicalC3dUnit(std::string_view units) {
  const std::string text = Lower(Trimmed(units));
  for (const UnitSpelling& unit : kShortUnits) {
    if (text == unit.spelling) return std::string(unit.canonical);
  }
  for (const UnitSpelling& unit : kUnitWords) {
    const std::string_view word = unit.spelling;
    const bool plural = text.size() == word.size() + 1 && text.back() == 's' &&
                        std::string_view(text).substr(0, word.size()) == word;
    const bool truncated = text.size() >= 4 && text.size() <= word.size() &&
                           word.substr(0, text.size()) == text;
    if (text == word || plural || truncated) return std::string(unit.canonical);
  }
  throw core::Error("unknown C3D point units \"" + std::string(units) +
                    "\" (known: mm, cm, dm, m, in, ft)");
}

double MetresPerC3dUnit(std::string_view units) {
  return MetresPerCanonicalUnit(CanonicalC3dUnit(units));
}

std::vector<std::string> UniqueC3dPointNames(const C3dFile& file,
                                             std::vector<C3dWarning>* warnings) {
  const std::vector<std::string> labels = file.PointLabels();
  std::unordered_set<std::string> all_labels;
  for (const std::string& label : labels) {
    if (!Trimmed(label).empty()) all_labels.insert(label);
  }
  std::unordered_set<std::string> taken;
  std::vector<std::string> names;
  names.reserve(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::string point = std::to_string(i + 1);
    const bool blank = Trimmed(labels[i]).empty();
    const std::string base = blank ? "point_" + point : labels[i];
    // A generated or suffixed name must not take another point's label.
    auto conflicts = [&](const std::string& candidate) {
      return taken.count(candidate) > 0 ||
             (candidate != labels[i] && all_labels.count(candidate) > 0);
    };
    std::string name = base;
    for (int suffix = 2; conflicts(name); ++suffix) name = base + "_" + std::to_string(suffix);
    if (warnings != nullptr && blank) {
      warnings->push_back({"point " + point + " has no label; named it \"" + name + "\""});
    } else if (warnings != nullptr && name != labels[i]) {
      warnings->push_back({"point " + point + " repeats the label \"" + labels[i] +
                           "\" of an earlier point; named it \"" + name + "\""});
    }
    taken.insert(name);
    names.push_back(std::move(name));
  }
  return names;
}

bool FollowsOpticapResidualConvention(const C3dFile& file) {
  const C3dParameter* software = file.Find("MANUFACTURER", "SOFTWARE");
  if (software == nullptr) return false;
  const std::string text = Lower(Trimmed(software->String()));
  return text.rfind(kSoftware, 0) == 0;
}

core::MarkerTrajectories TrajectoriesFromC3d(const C3dFile& file,
                                             const C3dTrajectoriesOptions& options,
                                             std::vector<C3dWarning>* warnings) {
  const double metres_per_unit = MetresPerC3dUnit(file.PointUnits());
  const bool zero_is_filled =
      options.zero_residual == C3dZeroResidual::kFilled ||
      (options.zero_residual == C3dZeroResidual::kAuto && FollowsOpticapResidualConvention(file));
  const C3dData& data = file.data;
  if (data.points.size() !=
      static_cast<std::size_t>(std::max(data.frame_count, 0)) *
          static_cast<std::size_t>(std::max(data.point_count, 0))) {
    throw core::Error("C3D data holds " + std::to_string(data.points.size()) +
                      " point samples, not frames x points");
  }
  core::MarkerTrajectories trajectories(UniqueC3dPointNames(file, warnings), data.frame_count,
                                        file.PointRateHz(), file.FirstFrame());
  for (int frame = 0; frame < data.frame_count; ++frame) {
    for (int point = 0; point < data.point_count; ++point) {
      const C3dPointSample& stored = data.Point(frame, point);
      if (!stored.valid) continue;  // kMissing
      core::MarkerSample& sample = trajectories.At(frame, point);
      sample.p_in_world = Eigen::Vector3d(static_cast<double>(stored.x), static_cast<double>(stored.y),
                                          static_cast<double>(stored.z)) *
                          metres_per_unit;
      sample.residual_m = stored.residual > 0.0f ? stored.residual * metres_per_unit : 0.0;
      sample.camera_mask = stored.camera_mask;
      sample.state = stored.residual == 0.0f && zero_is_filled ? core::SampleState::kFilled
                                                               : core::SampleState::kMeasured;
    }
  }
  return trajectories;
}

C3dFile C3dFromTrajectories(const core::MarkerTrajectories& trajectories, std::string_view units) {
  const std::string canonical_units = CanonicalC3dUnit(units);
  const double metres_per_unit = MetresPerCanonicalUnit(canonical_units);
  const int frames = trajectories.FrameCount();
  const int markers = trajectories.MarkerCount();

  auto present = [](const core::MarkerSample& sample) {
    return sample.Present() && sample.p_in_world.allFinite();
  };
  double largest = 0.0;
  for (int frame = 0; frame < frames; ++frame) {
    for (int marker = 0; marker < markers; ++marker) {
      const core::MarkerSample& sample = trajectories.At(frame, marker);
      if (present(sample)) {
        largest = std::max(largest, sample.p_in_world.cwiseAbs().maxCoeff() / metres_per_unit);
      }
    }
  }
  const double scale_wanted =
      largest > 0.0 ? largest / kConvertedIntegerRange : kFallbackScaleMetres / metres_per_unit;
  const float scale = static_cast<float>(scale_wanted);
  const double residual_step = static_cast<double>(scale);

  C3dFile file;
  file.processor = C3dProcessor::kIntel;
  file.storage = C3dStorage::kFloat;

  const long long first_frame = trajectories.FirstFrame();
  const long long last_frame = first_frame + frames - 1;
  C3dHeader& header = file.header;
  header.parameter_block = 2;
  header.point_count = markers;
  header.analog_words_per_frame = 0;
  header.first_frame = static_cast<int>(std::clamp<long long>(first_frame, 0, kMaxHeaderFrame));
  header.last_frame = static_cast<int>(std::clamp<long long>(last_frame, 0, kMaxHeaderFrame));
  header.max_interpolation_gap = 0;
  header.scale_factor = -scale;
  header.data_start_block = 0;  // set by WriteC3d
  header.analog_samples_per_frame = 1;
  header.frame_rate_hz = static_cast<float>(trajectories.RateHz());
  header.events_use_4char_labels = true;

  C3dData& data = file.data;
  data.frame_count = frames;
  data.point_count = markers;
  data.analog_channel_count = 0;
  data.analog_samples_per_frame = 1;
  data.points.resize(static_cast<std::size_t>(frames) * static_cast<std::size_t>(markers));
  for (int frame = 0; frame < frames; ++frame) {
    for (int marker = 0; marker < markers; ++marker) {
      const core::MarkerSample& sample = trajectories.At(frame, marker);
      C3dPointSample& stored =
          data.points[static_cast<std::size_t>(frame) * static_cast<std::size_t>(markers) +
                      static_cast<std::size_t>(marker)];
      if (!present(sample)) {
        stored = C3dPointSample{};
        stored.x = stored.y = stored.z = 0.0f;
        stored.word4 = -1.0f;
        continue;
      }
      const Eigen::Vector3d p_in_units = sample.p_in_world / metres_per_unit;
      stored.x = static_cast<float>(p_in_units.x());
      stored.y = static_cast<float>(p_in_units.y());
      stored.z = static_cast<float>(p_in_units.z());
      int residual_byte = 0;
      if (sample.state == core::SampleState::kMeasured) {
        const double steps = sample.residual_m / metres_per_unit / residual_step;
        residual_byte = std::isfinite(steps) ? static_cast<int>(std::clamp(std::round(steps), 1.0, 255.0)) : 1;
      }
      const int camera_mask = static_cast<int>(sample.camera_mask & kC3dCameraMaskBits);
      stored.word4 = static_cast<float>((camera_mask << 8) | residual_byte);
      stored.valid = true;
      stored.residual = static_cast<float>(residual_byte * residual_step);
      stored.camera_mask = static_cast<std::uint8_t>(camera_mask);
    }
  }

  std::vector<std::string> labels;
  labels.reserve(trajectories.Names().size());
  for (const std::string& name : trajectories.Names()) labels.push_back(name.substr(0, kMaxLabelLength));
  const std::vector<std::string> blanks(static_cast<std::size_t>(markers), "");
  const std::vector<std::string> none;

  C3dGroup point = MakeGroup(1, "POINT", "3-D point parameters");
  point.parameters.push_back(Int16("USED", markers, "Number of points used"));
  point.parameters.push_back(Float("SCALE", -scale, "3-D scale factor (negative: float storage)"));
  point.parameters.push_back(Float("RATE", trajectories.RateHz(), "3-D frame rate in Hz"));
  point.parameters.push_back(Int16("DATA_START", 0, "Data start block"));
  point.parameters.push_back(frames <= 32767 ? Int16("FRAMES", frames, "Number of frames")
                                             : Float("FRAMES", frames, "Number of frames"));
  point.parameters.push_back(C3dParameter::Text("UNITS", canonical_units, "3-D units"));
  Append(point, MakeC3dStringParameters("LABELS", labels, "Point labels"));
  Append(point, MakeC3dStringParameters("DESCRIPTIONS", blanks, "Point descriptions"));
  point.parameters.push_back(C3dParameter::Text("X_SCREEN", "+X", "Axis pointing right on screen"));
  point.parameters.push_back(C3dParameter::Text("Y_SCREEN", "+Z", "Axis pointing up on screen"));

  C3dGroup analog = MakeGroup(2, "ANALOG", "Analog data parameters");
  analog.parameters.push_back(Int16("USED", 0, "Number of analog channels used"));
  analog.parameters.push_back(Float("RATE", trajectories.RateHz(), "Analog sample rate in Hz"));
  analog.parameters.push_back(Float("GEN_SCALE", 1.0, "General analog scale factor"));
  analog.parameters.push_back(
      C3dParameter::Numeric("SCALE", C3dParameterType::kFloat, {}, {0}, "Analog scale factors"));
  analog.parameters.push_back(
      C3dParameter::Numeric("OFFSET", C3dParameterType::kInt16, {}, {0}, "Analog offsets"));
  Append(analog, MakeC3dStringParameters("LABELS", none, "Analog labels"));
  Append(analog, MakeC3dStringParameters("DESCRIPTIONS", none, "Analog descriptions"));
  Append(analog, MakeC3dStringParameters("UNITS", none, "Analog units"));

  C3dGroup force_platform = MakeGroup(3, "FORCE_PLATFORM", "Force platform parameters");
  force_platform.parameters.push_back(Int16("USED", 0, "Number of force platforms"));

  C3dGroup trial = MakeGroup(4, "TRIAL", "Trial parameters");
  trial.parameters.push_back(FrameNumber("ACTUAL_START_FIELD", first_frame,
                                         "First frame number (low word, high word)"));
  trial.parameters.push_back(FrameNumber("ACTUAL_END_FIELD", std::max(last_frame, 0LL),
                                         "Last frame number (low word, high word)"));
  trial.parameters.push_back(Float("CAMERA_RATE", trajectories.RateHz(), "Camera frame rate in Hz"));

  C3dGroup manufacturer = MakeGroup(5, "MANUFACTURER", "Software that wrote the file");
  manufacturer.parameters.push_back(C3dParameter::Text("SOFTWARE", std::string(kSoftware), "Software name"));

  file.groups = {std::move(point), std::move(analog), std::move(force_platform), std::move(trial),
                 std::move(manufacturer)};
  return file;
}

}  // namespace opticap::io
