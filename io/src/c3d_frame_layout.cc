#include "c3d_frame_layout.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include "c3d_header.h"
#include "c3d_parameter_values.h"
#include "opticap/core/error.h"

namespace opticap::io::internal {
namespace {

std::string Format(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.7g", value);
  return text;
}

bool IsFinitePositive(double value) { return std::isfinite(value) && value > 0.0; }

// One way of reading the frame layout: points and analog words per frame.
struct Candidate {
  std::uint64_t points = 0;
  std::string points_from;
  std::uint64_t channels = 0;
  std::uint64_t samples_per_frame = 0;
  std::string analog_from;

  std::uint64_t AnalogWords() const { return channels * samples_per_frame; }
  std::uint64_t FrameBytes(std::uint64_t word_bytes) const {
    return (4 * points + AnalogWords()) * word_bytes;
  }
};

// Whether `frames` frames of `frame_bytes` fill `available` bytes up to the
// last, partly used 512-byte block.
bool FillsFile(std::uint64_t frames, std::uint64_t frame_bytes, std::uint64_t available) {
  if (frame_bytes == 0) return available < kC3dBlockBytes;
  if (frames > available / frame_bytes) return false;
  return available - frames * frame_bytes < kC3dBlockBytes;
}

class LayoutResolver {
 public:
  LayoutResolver(const C3dFile& file, std::uint64_t file_size, const std::filesystem::path& name,
                 std::vector<C3dWarning>& warnings)
      : file_(file), header_(file.header), file_size_(file_size), name_(name),
        warnings_(warnings) {}

  C3dFrameLayout Resolve() {
    C3dFrameLayout layout;
    layout.data_start = ResolveDataStart();
    layout.point_scale = ResolveScale();
    layout.storage = layout.point_scale < 0.0f ? C3dStorage::kFloat : C3dStorage::kInteger;
    const double point_rate = ResolvePointRate();

    const std::vector<Candidate> candidates = Candidates(point_rate);
    const std::vector<std::int64_t> claims = FrameClaims();
    const std::uint64_t available = file_size_ - layout.data_start;
    const std::uint64_t word_bytes = layout.WordBytes();
    std::size_t chosen = 0;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const std::uint64_t frame_bytes = candidates[i].FrameBytes(word_bytes);
      const bool fits = std::any_of(claims.begin(), claims.end(), [&](std::int64_t frames) {
        return FillsFile(static_cast<std::uint64_t>(frames), frame_bytes, available);
      });
      if (fits) {
        chosen = i;
        break;
      }
    }
    const Candidate& layout_used = candidates[chosen];
    if (chosen != 0) {
      const Candidate& from_header = candidates[0];
      Warn("header frame layout (" + std::to_string(from_header.points) + " points, " +
           std::to_string(from_header.AnalogWords()) +
           " analog words per frame) does not fit the file size; used " +
           std::to_string(layout_used.points) + " points (" + layout_used.points_from + ") and " +
           std::to_string(layout_used.AnalogWords()) + " analog words (" +
           layout_used.analog_from + ") instead");
    }
    if (point_used_ && *point_used_ != static_cast<std::int64_t>(layout_used.points)) {
      Warn("header point count " + std::to_string(header_.point_count) + " != POINT:USED " +
           std::to_string(*point_used_) + "; used " + std::to_string(layout_used.points) +
           (chosen == 0 && !AnyFits(candidates, claims, available, word_bytes)
                ? " (the header's)"
                : ", which fits the file size"));
    }
    if (analog_used_ && layout_used.AnalogWords() > 0 &&
        *analog_used_ != static_cast<std::int64_t>(layout_used.channels)) {
      Warn("ANALOG:USED says " + std::to_string(*analog_used_) + " channels; the frame layout (" +
           layout_used.analog_from + ") gives " + std::to_string(layout_used.channels) +
           ", which were read");
    }
    if (layout_used.points > 65535 || layout_used.channels > 65535 ||
        layout_used.samples_per_frame > 65535) {
      Fail("frame layout of " + std::to_string(layout_used.points) + " points, " +
           std::to_string(layout_used.channels) + " analog channels x " +
           std::to_string(layout_used.samples_per_frame) + " samples is beyond the C3D limits");
    }
    layout.point_count = static_cast<int>(layout_used.points);
    layout.analog_channel_count = static_cast<int>(layout_used.channels);
    layout.analog_samples_per_frame = static_cast<int>(layout_used.samples_per_frame);

    layout.frame_count = ResolveFrameCount(layout.FrameBytes(), available);
    ResolveAnalogConversion(layout, point_rate);
    return layout;
  }

 private:
  [[noreturn]] void Fail(const std::string& problem) const {
    throw core::FileError(name_, problem);
  }
  void Warn(std::string message) { warnings_.push_back({std::move(message)}); }

  std::uint64_t ResolveDataStart() {
    const std::int64_t header_block = header_.data_start_block;
    const std::optional<std::int64_t> parameter_block =
        C3dUnsignedCount(file_.Find("POINT", "DATA_START"));
    auto usable = [&](std::int64_t block) {
      return block > header_.parameter_block &&
             static_cast<std::uint64_t>(block - 1) * kC3dBlockBytes <= file_size_;
    };
    if (usable(header_block)) {
      if (parameter_block && *parameter_block != header_block) {
        Warn("header data start block " + std::to_string(header_block) + " != POINT:DATA_START " +
             std::to_string(*parameter_block) + "; used the header's");
      }
      return static_cast<std::uint64_t>(header_block - 1) * kC3dBlockBytes;
    }
    if (parameter_block && usable(*parameter_block)) {
      Warn("header data start block " + std::to_string(header_block) +
           " lies outside the file or before the parameters; used POINT:DATA_START " +
           std::to_string(*parameter_block));
      return static_cast<std::uint64_t>(*parameter_block - 1) * kC3dBlockBytes;
    }
    Fail("data start block " + std::to_string(header_block) +
         " lies outside the file (" + std::to_string(file_size_) +
         " bytes) or before the parameter section at block " +
         std::to_string(header_.parameter_block));
  }

  float ResolveScale() {
    const C3dParameter* parameter = file_.Find("POINT", "SCALE");
    const std::optional<double> value = parameter ? parameter->Number() : std::nullopt;
    const float header_scale = header_.scale_factor;
    const bool header_usable = std::isfinite(header_scale) && header_scale != 0.0f;
    if (value && std::isfinite(*value) && *value != 0.0 &&
        std::fabs(*value) <= std::numeric_limits<float>::max()) {
      const float scale = static_cast<float>(*value);
      if (header_scale != scale) {
        Warn("header scale factor " + Format(header_scale) + " != POINT:SCALE " + Format(scale) +
             "; used POINT:SCALE");
      }
      return scale;
    }
    if (header_usable) {
      if (value) {
        Warn("POINT:SCALE is " + Format(*value) + "; used the header scale factor " +
             Format(header_scale));
      }
      return header_scale;
    }
    Fail("no usable point scale: header scale factor is " + Format(header_scale) +
         (value ? ", POINT:SCALE is " + Format(*value) : std::string(", POINT:SCALE is missing")));
  }

  double ResolvePointRate() {
    const double rate = file_.PointRateHz();
    if (!IsFinitePositive(rate)) {
      Fail("point rate is " + Format(rate) + " Hz (header and POINT:RATE): it must be above 0");
    }
    if (const C3dParameter* parameter = file_.Find("POINT", "RATE")) {
      const std::optional<double> value = parameter->Number();
      if (!value || !IsFinitePositive(*value)) {
        Warn("POINT:RATE is " + (value ? Format(*value) : std::string("empty")) +
             "; used the header frame rate " + Format(rate) + " Hz");
      }
    }
    return rate;
  }

  std::vector<Candidate> Candidates(double point_rate) {
    point_used_ = C3dUnsignedCount(file_.Find("POINT", "USED"));
    analog_used_ = C3dUnsignedCount(file_.Find("ANALOG", "USED"));
    const std::uint64_t words = header_.analog_words_per_frame;
    const std::uint64_t samples = header_.analog_samples_per_frame;

    std::vector<Candidate> analog;
    Candidate from_header;
    from_header.analog_from = "header word 3";
    if (words == 0) {
      from_header.samples_per_frame = samples;
    } else if (samples > 0 && words % samples == 0) {
      from_header.channels = words / samples;
      from_header.samples_per_frame = samples;
    } else if (analog_used_ && *analog_used_ > 0 &&
               words % static_cast<std::uint64_t>(*analog_used_) == 0) {
      from_header.channels = static_cast<std::uint64_t>(*analog_used_);
      from_header.samples_per_frame = words / from_header.channels;
    } else {
      from_header.channels = words;
      from_header.samples_per_frame = 1;
      Warn("header analog word count " + std::to_string(words) +
           " is no multiple of the samples per frame (" + std::to_string(samples) +
           "); read as " + std::to_string(words) + " channels of 1 sample");
    }
    analog.push_back(from_header);
    if (analog_used_ && *analog_used_ > 0) {
      const auto used = static_cast<std::uint64_t>(*analog_used_);
      if (samples > 0) {
        Candidate c;
        c.channels = used;
        c.samples_per_frame = samples;
        c.analog_from = "ANALOG:USED x header word 10";
        analog.push_back(c);
      }
      if (const C3dParameter* rate = file_.Find("ANALOG", "RATE")) {
        const std::optional<double> analog_rate = rate->Number();
        if (analog_rate && IsFinitePositive(*analog_rate)) {
          const double ratio = *analog_rate / point_rate;
          const double rounded = std::round(ratio);
          if (rounded >= 1.0 && rounded <= 65535.0 && std::fabs(ratio - rounded) < 1e-3) {
            Candidate c;
            c.channels = used;
            c.samples_per_frame = static_cast<std::uint64_t>(rounded);
            c.analog_from = "ANALOG:USED x ANALOG:RATE/POINT:RATE";
            analog.push_back(c);
          }
        }
      }
    }

    std::vector<Candidate> result;
    auto add_all = [&](std::uint64_t points, const std::string& points_from) {
      for (Candidate c : analog) {
        c.points = points;
        c.points_from = points_from;
        const bool seen = std::any_of(result.begin(), result.end(), [&](const Candidate& r) {
          return r.points == c.points && r.AnalogWords() == c.AnalogWords();
        });
        if (!seen) result.push_back(c);
      }
    };
    add_all(static_cast<std::uint64_t>(header_.point_count), "header word 2");
    if (point_used_ && *point_used_ != header_.point_count) {
      add_all(static_cast<std::uint64_t>(*point_used_), "POINT:USED");
    }
    return result;
  }

  // Every frame count the file states, the header's first.
  std::vector<std::int64_t> FrameClaims() {
    std::vector<std::int64_t> claims;
    header_count_ = header_.last_frame >= header_.first_frame
                        ? std::int64_t{header_.last_frame} - header_.first_frame + 1
                        : 0;
    claims.push_back(header_count_);
    const std::optional<std::int64_t> start =
        C3dUnsigned32(file_.Find("TRIAL", "ACTUAL_START_FIELD"));
    const std::optional<std::int64_t> end = C3dUnsigned32(file_.Find("TRIAL", "ACTUAL_END_FIELD"));
    if (start && end && *end >= *start) claims.push_back(*end - *start + 1);
    if (auto frames = C3dUnsignedCount(file_.Find("POINT", "FRAMES"))) claims.push_back(*frames);
    if (auto frames = C3dUnsignedCount(file_.Find("POINT", "LONG_FRAMES"))) {
      claims.push_back(*frames);
    }
    parameter_count_ = 0;
    for (std::size_t i = 1; i < claims.size(); ++i) {
      parameter_count_ = std::max(parameter_count_, claims[i]);
    }
    return claims;
  }

  bool AnyFits(const std::vector<Candidate>& candidates, const std::vector<std::int64_t>& claims,
               std::uint64_t available, std::uint64_t word_bytes) const {
    for (const Candidate& c : candidates) {
      for (std::int64_t frames : claims) {
        if (FillsFile(static_cast<std::uint64_t>(frames), c.FrameBytes(word_bytes), available)) {
          return true;
        }
      }
    }
    return false;
  }

  int ResolveFrameCount(std::uint64_t frame_bytes, std::uint64_t available) {
    std::int64_t count = header_count_;
    std::string source = "header last_frame - first_frame + 1";
    // The header's 16-bit frame numbers cannot count past 65535: writers
    // then leave last_frame at 65535 or let it wrap, and the true count is
    // in the parameters.
    if (parameter_count_ > header_count_ &&
        (header_.last_frame == 65535 || header_count_ == 0 ||
         (parameter_count_ - header_count_) % 65536 == 0)) {
      count = parameter_count_;
      source = "parameters";
    }
    const std::uint64_t complete = frame_bytes > 0 ? available / frame_bytes
                                                   : static_cast<std::uint64_t>(count);
    if (static_cast<std::uint64_t>(count) > complete) {
      if (complete == 0) {
        Fail("the data block at byte " + std::to_string(file_size_ - available) +
             " holds no complete frame of " + std::to_string(frame_bytes) + " bytes, though " +
             std::to_string(count) + " frames are claimed (" + source + ")");
      }
      Warn("file holds only " + std::to_string(complete) + " complete frames, " +
           std::to_string(count) + " expected (" + source + "); read " +
           std::to_string(complete));
      count = static_cast<std::int64_t>(complete);
    }
    if (count > std::numeric_limits<int>::max()) {
      Fail(std::to_string(count) + " frames are more than opticap can hold");
    }
    if (header_.first_frame == 0 && count > 0) {
      Warn("header first frame is 0 (C3D frame numbers start at 1); kept as stored");
    }
    return static_cast<int>(count);
  }

  void ResolveAnalogConversion(C3dFrameLayout& layout, double point_rate) {
    const std::size_t channels = static_cast<std::size_t>(layout.analog_channel_count);
    if (channels == 0) return;
    auto per_channel = [&](std::string_view parameter_name, double fallback,
                           std::vector<double>& values) {
      const C3dParameter* parameter = file_.Find("ANALOG", parameter_name);
      const std::size_t stored = parameter ? parameter->numbers.size() : 0;
      values.assign(channels, fallback);
      for (std::size_t i = 0; i < std::min(stored, channels); ++i) {
        const double value = parameter->numbers[i];
        if (!std::isfinite(value)) {
          Fail("ANALOG:" + std::string(parameter_name) + " value " + std::to_string(i + 1) +
               " is not a finite number");
        }
        values[i] = value;
      }
      if (parameter == nullptr) {
        Warn("ANALOG:" + std::string(parameter_name) + " is missing; taken as " +
             Format(fallback) + " for every channel");
      } else if (stored < channels) {
        Warn("ANALOG:" + std::string(parameter_name) + " has " + std::to_string(stored) +
             " values for " + std::to_string(channels) + " channels; the others were taken as " +
             Format(fallback));
      }
    };
    per_channel("OFFSET", 0.0, layout.analog_offset);
    per_channel("SCALE", 1.0, layout.analog_scale);
    layout.analog_gen_scale = 1.0;
    if (const C3dParameter* gen_scale = file_.Find("ANALOG", "GEN_SCALE")) {
      if (std::optional<double> value = gen_scale->Number()) {
        if (!std::isfinite(*value)) Fail("ANALOG:GEN_SCALE is not a finite number");
        layout.analog_gen_scale = *value;
      }
    }
    if (const C3dParameter* format = file_.Find("ANALOG", "FORMAT")) {
      std::string text = format->String();
      for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      layout.analog_unsigned = text == "UNSIGNED";
    }
    if (const C3dParameter* rate = file_.Find("ANALOG", "RATE")) {
      const std::optional<double> value = rate->Number();
      const double implied = point_rate * layout.analog_samples_per_frame;
      if (value && IsFinitePositive(*value) && std::fabs(*value - implied) > 1e-6 * implied) {
        Warn("ANALOG:RATE " + Format(*value) + " Hz != point rate x samples per frame (" +
             Format(point_rate) + " Hz x " + std::to_string(layout.analog_samples_per_frame) +
             " = " + Format(implied) + " Hz); samples were read by the frame layout");
      }
    }
  }

  const C3dFile& file_;
  const C3dHeader& header_;
  std::uint64_t file_size_;
  const std::filesystem::path& name_;
  std::vector<C3dWarning>& warnings_;
  std::optional<std::int64_t> point_used_;
  std::optional<std::int64_t> analog_used_;
  std::int64_t header_count_ = 0;
  std::int64_t parameter_count_ = 0;
};

}  // namespace

C3dFrameLayout ResolveC3dFrameLayout(const C3dFile& file, std::uint64_t file_size,
                                     const std::filesystem::path& name,
                                     std::vector<C3dWarning>& warnings) {
  return LayoutResolver(file, file_size, name, warnings).Resolve();
}

}  // namespace opticap::io::internal
