#include "opticap/io/c3d_writer.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <utility>

#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"

namespace opticap::io {
namespace {

constexpr std::size_t kBlockBytes = 512;
constexpr int kFirstParameterBlock = 2;   // 1-based; block 1 is the header
constexpr std::uint8_t kKeyByte = 0x50;   // "P": points and analog data
constexpr std::uint8_t kIntelProcessor = 84;
constexpr int kMaxStringsPerParameter = 255;
constexpr int kMaxDimension = 255;
constexpr int kMaxDimensions = 7;
constexpr int kMaxHeaderEvents = 18;
constexpr int kMaxUint16 = 65535;
constexpr double kWrittenIntegerRange = 32000.0;  // largest |stored integer| a chosen scale aims at
constexpr double kFallbackScale = 0.1;     // scale when no valid coordinate tells one
constexpr std::uint16_t kEventLabelKey = 12345;
constexpr int kCameraMaskBits = 0x7F;

[[noreturn]] void Fail(const std::string& problem) { throw core::Error("C3D writer: " + problem); }

bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::toupper(static_cast<unsigned char>(a[i])) !=
        std::toupper(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

std::string Upper(std::string_view text) {
  std::string result(text);
  for (char& c : result) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return result;
}

// ---------------------------------------------------------------------------
// Little-endian (Intel) encoding.

class ByteBuffer {
 public:
  void U8(std::uint8_t value) { bytes_.push_back(value); }
  void I8(int value) { bytes_.push_back(static_cast<std::uint8_t>(static_cast<std::int8_t>(value))); }
  void U16(std::uint16_t value) {
    bytes_.push_back(static_cast<std::uint8_t>(value & 0xFF));
    bytes_.push_back(static_cast<std::uint8_t>(value >> 8));
  }
  void I16(std::int16_t value) { U16(static_cast<std::uint16_t>(value)); }
  void F32(float value) {
    const auto bits = std::bit_cast<std::uint32_t>(value);
    for (int shift = 0; shift < 32; shift += 8) {
      bytes_.push_back(static_cast<std::uint8_t>((bits >> shift) & 0xFF));
    }
  }
  void Text(std::string_view text) { bytes_.insert(bytes_.end(), text.begin(), text.end()); }
  void PadTo(std::size_t size) {
    if (bytes_.size() < size) bytes_.resize(size, 0);
  }
  void PadToBlock() { PadTo((bytes_.size() + kBlockBytes - 1) / kBlockBytes * kBlockBytes); }

  void SetU8(std::size_t position, std::uint8_t value) { bytes_[position] = value; }
  void SetU16(std::size_t position, std::uint16_t value) {
    bytes_[position] = static_cast<std::uint8_t>(value & 0xFF);
    bytes_[position + 1] = static_cast<std::uint8_t>(value >> 8);
  }
  void SetI16(std::size_t position, std::int16_t value) {
    SetU16(position, static_cast<std::uint16_t>(value));
  }
  void SetF32(std::size_t position, float value) {
    const auto bits = std::bit_cast<std::uint32_t>(value);
    for (int i = 0; i < 4; ++i) {
      bytes_[position + static_cast<std::size_t>(i)] =
          static_cast<std::uint8_t>((bits >> (8 * i)) & 0xFF);
    }
  }
  void SetText(std::size_t position, std::string_view text) {
    std::memcpy(bytes_.data() + position, text.data(), text.size());
  }

  std::size_t size() const { return bytes_.size(); }
  void Clear() { bytes_.clear(); }
  void WriteTo(std::ostream& stream) const {
    stream.write(reinterpret_cast<const char*>(bytes_.data()),
                 static_cast<std::streamsize>(bytes_.size()));
  }

 private:
  std::vector<std::uint8_t> bytes_;
};

// A 16-bit word of a parameter or header from an integer value: -32768..32767
// as signed, 32768..65535 as the unsigned bit pattern (which readers that
// read the word unsigned, as they must for frame numbers, get back).
std::uint16_t Word(long long value, std::string_view what) {
  if (value < -32768 || value > kMaxUint16) {
    Fail(std::string(what) + " = " + std::to_string(value) + " does not fit 16 bits");
  }
  return static_cast<std::uint16_t>(value & 0xFFFF);
}

// The value a signed 16-bit reading of Word(value) gives.
double SignedWordValue(long long value) {
  return static_cast<double>(static_cast<std::int16_t>(static_cast<std::uint16_t>(value & 0xFFFF)));
}

// ---------------------------------------------------------------------------
// Parameters.

C3dParameter Int16Scalar(std::string name, long long value, std::string description) {
  Word(value, name);
  return C3dParameter::Numeric(std::move(name), C3dParameterType::kInt16, {SignedWordValue(value)}, {},
                         std::move(description));
}

C3dParameter FloatScalar(std::string name, double value, std::string description) {
  return C3dParameter::Numeric(std::move(name), C3dParameterType::kFloat,
                         {static_cast<double>(static_cast<float>(value))}, {},
                         std::move(description));
}

// Two 16-bit words, low word first: how TRIAL stores frame numbers that may
// exceed 65535.
C3dParameter FrameNumberParameter(std::string name, long long frame, std::string description) {
  const long long low = frame & 0xFFFF;
  const long long high = (frame >> 16) & 0xFFFF;
  return C3dParameter::Numeric(std::move(name), C3dParameterType::kInt16,
                         {SignedWordValue(low), SignedWordValue(high)}, {2},
                         std::move(description));
}

C3dGroup* FirstGroupNamed(std::vector<C3dGroup>& groups, std::string_view name) {
  for (C3dGroup& group : groups) {
    if (EqualsIgnoringCase(group.name, name)) return &group;
  }
  return nullptr;
}

C3dParameter* FindIn(std::vector<C3dGroup>& groups, std::string_view group_name,
                     std::string_view parameter_name) {
  for (C3dGroup& group : groups) {
    if (!EqualsIgnoringCase(group.name, group_name)) continue;
    for (C3dParameter& parameter : group.parameters) {
      if (EqualsIgnoringCase(parameter.name, parameter_name)) return &parameter;
    }
  }
  return nullptr;
}

C3dGroup& GroupForWriting(std::vector<C3dGroup>& groups, std::string_view name,
                          std::string_view description) {
  if (C3dGroup* group = FirstGroupNamed(groups, name)) return *group;
  C3dGroup group;
  group.id = 0;  // given a free id when written
  group.name = Upper(name);
  group.description = std::string(description);
  groups.push_back(std::move(group));
  return groups.back();
}

std::string_view StandardGroupDescription(std::string_view group) {
  if (EqualsIgnoringCase(group, "POINT")) return "3-D point parameters";
  if (EqualsIgnoringCase(group, "ANALOG")) return "Analog data parameters";
  if (EqualsIgnoringCase(group, "TRIAL")) return "Trial parameters";
  return "";
}

// Sets a parameter: replaces the values of an existing one (keeping its name
// spelling, description and lock) or appends it to the group.
void Put(std::vector<C3dGroup>& groups, std::string_view group_name, C3dParameter parameter) {
  if (C3dParameter* existing = FindIn(groups, group_name, parameter.name)) {
    existing->type = parameter.type;
    existing->dimensions = std::move(parameter.dimensions);
    existing->numbers = std::move(parameter.numbers);
    existing->chars = std::move(parameter.chars);
    return;
  }
  GroupForWriting(groups, group_name, StandardGroupDescription(group_name))
      .parameters.push_back(std::move(parameter));
}

// Whether `name` is `base` or `base` followed by a number >= 2 (LABELS2, ...).
bool IsFamilyMember(std::string_view name, std::string_view base) {
  if (name.size() < base.size() || !EqualsIgnoringCase(name.substr(0, base.size()), base)) {
    return false;
  }
  const std::string_view suffix = name.substr(base.size());
  if (suffix.empty()) return true;
  if (!std::all_of(suffix.begin(), suffix.end(),
                   [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
    return false;
  }
  return suffix.size() > 1 || suffix[0] >= '2';
}

enum class WhenAbsent { kCreate, kLeaveAbsent };

// Rebuilds the string family group:base unless the present one already
// gives `count` strings in parameters of at most 255 strings.
void MakeFamilyConsistent(const C3dFile& file, std::vector<C3dGroup>& groups,
                          std::string_view group_name, std::string_view base, int count,
                          WhenAbsent when_absent, std::string_view description) {
  const C3dParameter* first = file.Find(group_name, base);
  if (first == nullptr && when_absent == WhenAbsent::kLeaveAbsent) return;
  if (first == nullptr && count == 0) return;

  bool consistent = first != nullptr;
  if (consistent) {
    for (const C3dGroup& group : file.groups) {
      if (!EqualsIgnoringCase(group.name, group_name)) continue;
      for (const C3dParameter& parameter : group.parameters) {
        if (!IsFamilyMember(parameter.name, base)) continue;
        if (parameter.type != C3dParameterType::kChar) consistent = false;
        for (int dimension : parameter.dimensions) {
          if (dimension > kMaxDimension) consistent = false;
        }
      }
    }
  }
  if (consistent) {
    std::size_t available = first->Strings().size();
    for (int suffix = 2; available < static_cast<std::size_t>(count); ++suffix) {
      const C3dParameter* more = file.Find(group_name, std::string(base) + std::to_string(suffix));
      if (more == nullptr) break;
      available += more->Strings().size();
    }
    consistent = available >= static_cast<std::size_t>(count);
  }
  if (consistent) return;

  const std::vector<std::string> strings = file.ParameterFamilyStrings(group_name, base, count);
  std::string kept_description(description);
  if (first != nullptr && !first->description.empty()) kept_description = first->description;
  std::vector<C3dParameter> family = MakeC3dStringParameters(base, strings, kept_description);

  C3dGroup& group = GroupForWriting(groups, group_name, StandardGroupDescription(group_name));
  std::size_t insert_at = group.parameters.size();
  for (std::size_t i = 0; i < group.parameters.size(); ++i) {
    if (EqualsIgnoringCase(group.parameters[i].name, base)) {
      insert_at = i;
      break;
    }
  }
  std::vector<C3dParameter> rebuilt;
  for (std::size_t i = 0; i < group.parameters.size(); ++i) {
    if (i == insert_at) {
      for (C3dParameter& member : family) rebuilt.push_back(std::move(member));
    }
    if (!IsFamilyMember(group.parameters[i].name, base)) {
      rebuilt.push_back(std::move(group.parameters[i]));
    }
  }
  if (insert_at == group.parameters.size()) {
    for (C3dParameter& member : family) rebuilt.push_back(std::move(member));
  }
  group.parameters = std::move(rebuilt);
  // Members of other groups of the same name would shadow the new ones.
  for (C3dGroup& other : groups) {
    if (&other == &group || !EqualsIgnoringCase(other.name, group_name)) continue;
    std::erase_if(other.parameters,
                  [&](const C3dParameter& p) { return IsFamilyMember(p.name, base); });
  }
}

std::size_t ParameterElementBytes(C3dParameterType type) {
  switch (type) {
    case C3dParameterType::kChar: return 1;
    case C3dParameterType::kByte: return 1;
    case C3dParameterType::kInt16: return 2;
    case C3dParameterType::kFloat: return 4;
  }
  return 1;
}

void AppendParameterValues(ByteBuffer& out, const C3dParameter& parameter,
                           const std::string& where) {
  const std::size_t count = parameter.ElementCount();
  if (parameter.type == C3dParameterType::kChar) {
    if (parameter.chars.size() != count) {
      Fail(where + " holds " + std::to_string(parameter.chars.size()) +
           " characters, its dimensions say " + std::to_string(count));
    }
    out.Text(parameter.chars);
    return;
  }
  if (parameter.numbers.size() != count) {
    Fail(where + " holds " + std::to_string(parameter.numbers.size()) +
         " values, its dimensions say " + std::to_string(count));
  }
  for (double value : parameter.numbers) {
    switch (parameter.type) {
      case C3dParameterType::kByte: {
        if (!std::isfinite(value) || value < -128 || value > 255) {
          Fail(where + " value " + std::to_string(value) + " does not fit a byte");
        }
        out.U8(static_cast<std::uint8_t>(static_cast<int>(std::lround(value)) & 0xFF));
        break;
      }
      case C3dParameterType::kInt16: {
        if (!std::isfinite(value)) Fail(where + " holds a value that is not a number");
        out.U16(Word(std::llround(value), where));
        break;
      }
      case C3dParameterType::kFloat: out.F32(static_cast<float>(value)); break;
      case C3dParameterType::kChar: break;
    }
  }
}

void CheckName(std::string_view name, const std::string& where) {
  if (name.empty()) Fail(where + " has an empty name");
  if (name.size() > 127) Fail(where + " has a name longer than 127 characters");
}

void AppendDescription(ByteBuffer& out, std::string_view description, const std::string& where) {
  if (description.size() > 255) Fail(where + " has a description longer than 255 characters");
  out.U8(static_cast<std::uint8_t>(description.size()));
  out.Text(description);
}

// The parameter section: a 4-byte header, then one record per group
// followed by its parameters' records, each record's offset word pointing at
// the next record and the last one's offset 0, padded to whole blocks.
void AppendParameterSection(ByteBuffer& out, const std::vector<C3dGroup>& groups) {
  const std::size_t start = out.size();
  out.U8(1);
  out.U8(kKeyByte);
  out.U8(0);  // block count, set below
  out.U8(kIntelProcessor);

  // Group ids: the stored one when it is 1..127 and not taken, else a free one.
  std::vector<int> ids(groups.size(), 0);
  std::vector<bool> taken(128, false);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const int id = groups[g].id;
    if (id >= 1 && id <= 127 && !taken[static_cast<std::size_t>(id)]) {
      ids[g] = id;
      taken[static_cast<std::size_t>(id)] = true;
    }
  }
  for (std::size_t g = 0; g < groups.size(); ++g) {
    if (ids[g] != 0) continue;
    int id = 1;
    while (id <= 127 && taken[static_cast<std::size_t>(id)]) ++id;
    if (id > 127) Fail("more than 127 parameter groups");
    ids[g] = id;
    taken[static_cast<std::size_t>(id)] = true;
  }

  std::size_t previous_offset_word = 0;  // 0: none yet
  // Points the previous record's offset word at the record starting at `record`.
  auto link = [&](std::size_t record) {
    if (previous_offset_word != 0) {
      const std::size_t distance = record - previous_offset_word;
      if (distance > 32767) Fail("a parameter record is longer than 32767 bytes");
      out.SetU16(previous_offset_word, static_cast<std::uint16_t>(distance));
    }
  };

  for (std::size_t g = 0; g < groups.size(); ++g) {
    const C3dGroup& group = groups[g];
    const int id = ids[g];
    // A group without a name (parameters whose group record was missing in
    // the file they came from) gets no group record, as in that file.
    if (!group.name.empty()) {
      const std::string where = "group " + group.name;
      CheckName(group.name, where);
      const std::size_t record = out.size();
      link(record);
      const int length = static_cast<int>(group.name.size());
      out.I8(group.locked ? -length : length);
      out.I8(-id);
      out.Text(group.name);
      previous_offset_word = out.size();
      out.U16(0);
      AppendDescription(out, group.description, where);
    }
    for (const C3dParameter& parameter : group.parameters) {
      const std::string where = "parameter " + group.name + ":" + parameter.name;
      CheckName(parameter.name, where);
      if (parameter.dimensions.size() > kMaxDimensions) {
        Fail(where + " has more than 7 dimensions");
      }
      for (int dimension : parameter.dimensions) {
        if (dimension < 0 || dimension > kMaxDimension) {
          Fail(where + " has a dimension of " + std::to_string(dimension) +
               "; C3D stores 0 to 255");
        }
      }
      const std::size_t record = out.size();
      link(record);
      const int length = static_cast<int>(parameter.name.size());
      out.I8(parameter.locked ? -length : length);
      out.I8(id);
      out.Text(parameter.name);
      previous_offset_word = out.size();
      out.U16(0);
      out.I8(static_cast<int>(parameter.type));
      out.U8(static_cast<std::uint8_t>(parameter.dimensions.size()));
      for (int dimension : parameter.dimensions) out.U8(static_cast<std::uint8_t>(dimension));
      const std::size_t values_start = out.size();
      AppendParameterValues(out, parameter, where);
      if (out.size() - values_start != parameter.ElementCount() * ParameterElementBytes(parameter.type)) {
        Fail(where + ": internal size mismatch");
      }
      AppendDescription(out, parameter.description, where);
    }
  }
  // The last record keeps offset 0: the end of the parameter records.
  out.PadToBlock();
  const std::size_t blocks = (out.size() - start) / kBlockBytes;
  out.SetU8(start + 2, static_cast<std::uint8_t>(std::min<std::size_t>(blocks, 255)));
}

// ---------------------------------------------------------------------------
// Data.

struct AnalogCalibration {
  std::vector<double> offset;  // per channel
  std::vector<double> scale;   // per channel
  double gen_scale = 1.0;
  bool changed = false;        // rescaled to fit 16-bit integers
};

double NumberAt(const C3dParameter* parameter, std::size_t index, double fallback) {
  if (parameter == nullptr || parameter->type == C3dParameterType::kChar ||
      index >= parameter->numbers.size() || !std::isfinite(parameter->numbers[index])) {
    return fallback;
  }
  return parameter->numbers[index];
}

AnalogCalibration ReadAnalogCalibration(const C3dFile& file, int channels) {
  AnalogCalibration calibration;
  const C3dParameter* offset = file.Find("ANALOG", "OFFSET");
  const C3dParameter* scale = file.Find("ANALOG", "SCALE");
  calibration.gen_scale = NumberAt(file.Find("ANALOG", "GEN_SCALE"), 0, 1.0);
  for (int c = 0; c < channels; ++c) {
    calibration.offset.push_back(NumberAt(offset, static_cast<std::size_t>(c), 0.0));
    calibration.scale.push_back(NumberAt(scale, static_cast<std::size_t>(c), 1.0));
  }
  return calibration;
}

// A double as the nearest float, beyond float's range an infinity.
float NearestFloat(double value) {
  constexpr double kLargest = std::numeric_limits<float>::max();
  if (value > kLargest) return std::numeric_limits<float>::infinity();
  if (value < -kLargest) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(value);
}

// The reader's conversion of a raw analog value (c3d_frame_decoder.h).
float PhysicalFromRaw(double raw, double offset, double scale, double gen_scale) {
  return NearestFloat((raw - offset) * scale * gen_scale);
}

// A raw value for a channel whose scale is 0: every raw value gives 0, its
// sign from the sign of raw - offset; the one that keeps the sign of
// `physical`.
double RawForZeroFactor(float physical, double offset, double scale, double gen_scale) {
  for (double raw : {offset, offset - 1.0, offset + 1.0}) {
    if (std::signbit(PhysicalFromRaw(raw, offset, scale, gen_scale)) == std::signbit(physical)) {
      return raw;
    }
  }
  return offset;
}

// A float raw value whose conversion gives `physical` back exactly, when one
// lies within a few steps of the direct inverse.
float RawFloatFor(float physical, double offset, double scale, double gen_scale) {
  const double factor = scale * gen_scale;
  // Bit equality, so that -0 stays -0.
  const auto gives_back = [&](float raw) {
    return std::bit_cast<std::uint32_t>(PhysicalFromRaw(raw, offset, scale, gen_scale)) ==
           std::bit_cast<std::uint32_t>(physical);
  };
  if (factor == 0.0) return NearestFloat(RawForZeroFactor(physical, offset, scale, gen_scale));
  if (!std::isfinite(physical)) return NearestFloat(physical / factor);
  const float guess = NearestFloat(static_cast<double>(physical) / factor + offset);
  if (gives_back(guess)) return guess;
  if (guess == 0.0f && gives_back(-guess)) return -guess;
  float up = guess;
  float down = guess;
  for (int step = 0; step < 8; ++step) {
    up = std::nextafter(up, std::numeric_limits<float>::infinity());
    if (gives_back(up)) return up;
    down = std::nextafter(down, -std::numeric_limits<float>::infinity());
    if (gives_back(down)) return down;
  }
  return guess;
}

bool AnalogIsUnsigned(const C3dFile& file) {
  const C3dParameter* format = file.Find("ANALOG", "FORMAT");
  return format != nullptr && EqualsIgnoringCase(format->String(), "UNSIGNED");
}

// Integer storage: gives a channel a new scale when its raw values would not
// fit 16 bits with the present one.
void FitAnalogToIntegers(const C3dData& data, bool is_unsigned, AnalogCalibration& calibration) {
  const int channels = data.analog_channel_count;
  const double low = is_unsigned ? 0.0 : -32768.0;
  const double high = is_unsigned ? 65535.0 : 32767.0;
  for (int c = 0; c < channels; ++c) {
    const std::size_t channel = static_cast<std::size_t>(c);
    double largest = 0.0;
    bool fits = true;
    for (std::size_t i = channel; i < data.analog.size(); i += static_cast<std::size_t>(channels)) {
      const double physical = data.analog[i];
      if (!std::isfinite(physical)) {
        Fail("analog channel " + std::to_string(c + 1) +
             " holds a value that is not a number; integer storage cannot hold it");
      }
      largest = std::max(largest, std::abs(physical));
      const double factor = calibration.scale[channel] * calibration.gen_scale;
      if (factor == 0.0) {
        if (physical != 0.0) fits = false;
        continue;
      }
      const double raw = std::round(physical / factor + calibration.offset[channel]);
      if (raw < low || raw > high) fits = false;
    }
    if (fits) continue;
    if (calibration.gen_scale == 0.0) calibration.gen_scale = 1.0;
    calibration.offset[channel] = is_unsigned ? 32768.0 : 0.0;
    const double magnitude = largest / (kWrittenIntegerRange * calibration.gen_scale);
    calibration.scale[channel] = magnitude > 0.0 ? static_cast<float>(std::abs(magnitude)) : 1.0;
    calibration.changed = true;
  }
}

int ResidualByte(float residual, double scale) {
  if (!(residual > 0.0f)) return 0;
  const double steps = std::round(static_cast<double>(residual) / scale);
  return static_cast<int>(std::clamp(steps, 1.0, 255.0));
}

std::int16_t ScaledCoordinate(float value, double scale, int frame, int point) {
  const double stored = std::round(static_cast<double>(value) / scale);
  if (!(stored >= -32768.0 && stored <= 32767.0)) {
    Fail("point " + std::to_string(point + 1) + " at frame index " + std::to_string(frame) +
         " does not fit 16 bits with scale " + std::to_string(scale));
  }
  return static_cast<std::int16_t>(stored);
}

bool SampleIsValid(const C3dPointSample& sample) {
  return sample.valid && std::isfinite(sample.x) && std::isfinite(sample.y) &&
         std::isfinite(sample.z);
}

double SourceScaleMagnitude(const C3dFile& file) {
  if (const C3dParameter* scale = file.Find("POINT", "SCALE")) {
    if (std::optional<double> value = scale->Number();
        value && std::isfinite(*value) && *value != 0.0) {
      return std::abs(*value);
    }
  }
  const double header = file.header.scale_factor;
  return std::isfinite(header) && header != 0.0 ? std::abs(header) : 0.0;
}

double ChooseScale(const C3dFile& file, const C3dWriteOptions& options) {
  if (options.point_scale) return *options.point_scale;
  if (options.storage == C3dStorage::kFloat) {
    const double source = SourceScaleMagnitude(file);
    if (source > 0.0) return source;
  }
  double largest = 0.0;
  for (const C3dPointSample& sample : file.data.points) {
    if (!SampleIsValid(sample)) continue;
    largest = std::max({largest, std::abs(static_cast<double>(sample.x)),
                        std::abs(static_cast<double>(sample.y)),
                        std::abs(static_cast<double>(sample.z))});
  }
  return largest > 0.0 ? largest / kWrittenIntegerRange : kFallbackScale;
}

void CheckDataShape(const C3dData& data) {
  if (data.frame_count < 0 || data.point_count < 0 || data.analog_channel_count < 0 ||
      data.analog_samples_per_frame < 0) {
    Fail("negative count in the data block");
  }
  if (data.point_count > kMaxUint16) Fail("more than 65535 points");
  const auto frames = static_cast<std::size_t>(data.frame_count);
  if (data.points.size() != frames * static_cast<std::size_t>(data.point_count)) {
    Fail("data holds " + std::to_string(data.points.size()) + " point samples, " +
         std::to_string(data.frame_count) + " frames x " + std::to_string(data.point_count) +
         " points expected");
  }
  const std::size_t analog_per_frame = static_cast<std::size_t>(data.analog_channel_count) *
                                       static_cast<std::size_t>(data.analog_samples_per_frame);
  if (analog_per_frame > static_cast<std::size_t>(kMaxUint16)) {
    Fail("more than 65535 analog samples per frame");
  }
  if (data.analog.size() != frames * analog_per_frame) {
    Fail("data holds " + std::to_string(data.analog.size()) + " analog samples, " +
         std::to_string(frames * analog_per_frame) + " expected");
  }
}

struct Layout {
  long long first_frame = 1;
  long long last_frame = 0;
  double scale = 1.0;      // |POINT:SCALE| as written (float-rounded)
  float stored_scale = 0;  // POINT:SCALE and header scale: negative for float storage
  double rate_hz = 0.0;
  int data_start_block = 0;
};

std::vector<C3dGroup> PrepareGroups(const C3dFile& file, const Layout& layout,
                                    const AnalogCalibration& calibration) {
  const C3dData& data = file.data;
  std::vector<C3dGroup> groups = file.groups;

  Put(groups, "POINT", Int16Scalar("USED", data.point_count, "Number of points used"));
  if (data.frame_count <= 32767) {
    Put(groups, "POINT", Int16Scalar("FRAMES", data.frame_count, "Number of frames"));
  } else {
    Put(groups, "POINT", FloatScalar("FRAMES", data.frame_count, "Number of frames"));
  }
  Put(groups, "POINT",
      C3dParameter::Numeric("SCALE", C3dParameterType::kFloat, {static_cast<double>(layout.stored_scale)},
                      {}, "3-D scale factor (negative: float storage)"));
  Put(groups, "POINT", Int16Scalar("DATA_START", layout.data_start_block, "Data start block"));
  Put(groups, "POINT", FloatScalar("RATE", layout.rate_hz, "3-D frame rate in Hz"));
  MakeFamilyConsistent(file, groups, "POINT", "LABELS", data.point_count, WhenAbsent::kCreate,
                       "Point labels");
  MakeFamilyConsistent(file, groups, "POINT", "DESCRIPTIONS", data.point_count,
                       WhenAbsent::kLeaveAbsent, "Point descriptions");

  const int channels = data.analog_channel_count;
  Put(groups, "ANALOG", Int16Scalar("USED", channels, "Number of analog channels used"));
  if (file.Find("ANALOG", "RATE") == nullptr) {
    Put(groups, "ANALOG",
        FloatScalar("RATE", layout.rate_hz * data.analog_samples_per_frame, "Analog sample rate in Hz"));
  }
  MakeFamilyConsistent(file, groups, "ANALOG", "LABELS", channels, WhenAbsent::kCreate,
                       "Analog labels");
  MakeFamilyConsistent(file, groups, "ANALOG", "DESCRIPTIONS", channels, WhenAbsent::kLeaveAbsent,
                       "Analog descriptions");
  MakeFamilyConsistent(file, groups, "ANALOG", "UNITS", channels, WhenAbsent::kLeaveAbsent,
                       "Analog units");
  if (calibration.changed) {
    if (channels > kMaxDimension) Fail("cannot rescale more than 255 analog channels");
    std::vector<double> scale;
    std::vector<double> offset;
    for (int c = 0; c < channels; ++c) {
      scale.push_back(static_cast<double>(static_cast<float>(calibration.scale[static_cast<std::size_t>(c)])));
      offset.push_back(SignedWordValue(std::llround(calibration.offset[static_cast<std::size_t>(c)])));
    }
    Put(groups, "ANALOG", C3dParameter::Numeric("SCALE", C3dParameterType::kFloat, std::move(scale),
                                          {channels}, "Analog scale factors"));
    Put(groups, "ANALOG", C3dParameter::Numeric("OFFSET", C3dParameterType::kInt16, std::move(offset),
                                          {channels}, "Analog offsets"));
    Put(groups, "ANALOG",
        C3dParameter::Numeric("GEN_SCALE", C3dParameterType::kFloat,
                        {static_cast<double>(static_cast<float>(calibration.gen_scale))}, {},
                        "General analog scale factor"));
  }

  if (layout.last_frame > kMaxUint16 || layout.first_frame > kMaxUint16 ||
      file.Find("TRIAL", "ACTUAL_START_FIELD") != nullptr ||
      file.Find("TRIAL", "ACTUAL_END_FIELD") != nullptr) {
    Put(groups, "TRIAL",
        FrameNumberParameter("ACTUAL_START_FIELD", layout.first_frame,
                             "First frame number (low word, high word)"));
    Put(groups, "TRIAL",
        FrameNumberParameter("ACTUAL_END_FIELD", std::max(layout.last_frame, 0LL),
                             "Last frame number (low word, high word)"));
  }
  return groups;
}

std::vector<C3dEvent> HeaderEvents(const C3dFile& file) {
  std::vector<C3dEvent> events = file.header.header_events;
  if (events.empty() && file.FindGroup("EVENT") == nullptr) events = file.events;
  if (events.size() > static_cast<std::size_t>(kMaxHeaderEvents)) {
    events.resize(static_cast<std::size_t>(kMaxHeaderEvents));
  }
  return events;
}

// The 512-byte header block. Word n (1-based) starts at byte 2 (n - 1).
void AppendHeader(ByteBuffer& out, const C3dFile& file, const Layout& layout) {
  const C3dData& data = file.data;
  const std::size_t start = out.size();
  out.PadTo(start + kBlockBytes);
  auto word = [&](int number) { return start + 2 * static_cast<std::size_t>(number - 1); };
  out.SetU8(word(1), static_cast<std::uint8_t>(kFirstParameterBlock));
  out.SetU8(word(1) + 1, kKeyByte);
  out.SetU16(word(2), static_cast<std::uint16_t>(data.point_count));
  out.SetU16(word(3), static_cast<std::uint16_t>(data.analog_channel_count *
                                                 data.analog_samples_per_frame));
  out.SetU16(word(4), static_cast<std::uint16_t>(std::clamp<long long>(layout.first_frame, 0, kMaxUint16)));
  out.SetU16(word(5), static_cast<std::uint16_t>(std::clamp<long long>(layout.last_frame, 0, kMaxUint16)));
  out.SetU16(word(6), static_cast<std::uint16_t>(
                          std::clamp(file.header.max_interpolation_gap, 0, kMaxUint16)));
  out.SetF32(word(7), layout.stored_scale);
  out.SetU16(word(9), Word(layout.data_start_block, "data start block"));
  out.SetU16(word(10), static_cast<std::uint16_t>(data.analog_samples_per_frame));
  out.SetF32(word(11), static_cast<float>(layout.rate_hz));

  const std::vector<C3dEvent> events = HeaderEvents(file);
  out.SetU16(word(150), kEventLabelKey);
  out.SetU16(word(151), static_cast<std::uint16_t>(events.size()));
  for (std::size_t i = 0; i < events.size(); ++i) {
    out.SetF32(word(153) + 4 * i, static_cast<float>(events[i].time_s));
    out.SetU8(word(189) + i, events[i].displayed ? 1 : 0);
    std::string label = events[i].label.substr(0, 4);
    label.resize(4, ' ');
    out.SetText(word(199) + 4 * i, label);
  }
}

// The fourth word of a point sample in a float file. A stored fourth word
// that already says what the sample says (same validity, residual byte and
// camera mask, or an unknown residual) is kept as it is, so that unusual
// but readable words (65535.0 for -1, bit 15 set, non-integers) survive a
// rewrite unchanged; otherwise the word is composed.
float FloatWord4(const C3dPointSample& sample, bool valid, int composed) {
  const float stored = sample.word4;
  if (!std::isfinite(stored)) return static_cast<float>(composed);
  if (!valid) {
    // Non-finite coordinates keep a sample invalid whatever its fourth word.
    const bool coordinates_finite =
        std::isfinite(sample.x) && std::isfinite(sample.y) && std::isfinite(sample.z);
    return stored < 0.0f || !coordinates_finite ? stored : -1.0f;
  }
  if (stored < 0.0f) return static_cast<float>(composed);
  const bool integral = stored <= 65535.0f && std::trunc(stored) == stored;
  if (!integral) return sample.residual < 0.0f ? stored : static_cast<float>(composed);
  const int bits = static_cast<int>(stored);
  const bool same = (bits & 0xFF) == (composed & 0xFF) &&
                    ((bits >> 8) & kCameraMaskBits) == ((composed >> 8) & kCameraMaskBits);
  return same ? stored : static_cast<float>(composed);
}

void AppendFrame(ByteBuffer& out, const C3dFile& file, int frame, const Layout& layout,
                 C3dStorage storage, const AnalogCalibration& calibration, bool is_unsigned) {
  const C3dData& data = file.data;
  for (int point = 0; point < data.point_count; ++point) {
    const C3dPointSample& sample = data.Point(frame, point);
    const bool valid = SampleIsValid(sample);
    const int word4 =
        valid ? ((sample.camera_mask & kCameraMaskBits) << 8) | ResidualByte(sample.residual, layout.scale)
              : -1;
    if (storage == C3dStorage::kFloat) {
      out.F32(sample.x);
      out.F32(sample.y);
      out.F32(sample.z);
      out.F32(FloatWord4(sample, valid, word4));
    } else if (valid) {
      out.I16(ScaledCoordinate(sample.x, layout.scale, frame, point));
      out.I16(ScaledCoordinate(sample.y, layout.scale, frame, point));
      out.I16(ScaledCoordinate(sample.z, layout.scale, frame, point));
      out.I16(static_cast<std::int16_t>(word4));
    } else {
      out.I16(0);
      out.I16(0);
      out.I16(0);
      out.I16(-1);
    }
  }
  const std::size_t channels = static_cast<std::size_t>(data.analog_channel_count);
  const std::size_t per_frame = channels * static_cast<std::size_t>(data.analog_samples_per_frame);
  const std::size_t base = static_cast<std::size_t>(frame) * per_frame;
  for (std::size_t i = 0; i < per_frame; ++i) {
    const std::size_t channel = i % channels;
    const float physical = data.analog[base + i];
    const double offset = calibration.offset[channel];
    const double scale = calibration.scale[channel];
    if (storage == C3dStorage::kFloat) {
      out.F32(RawFloatFor(physical, offset, scale, calibration.gen_scale));
      continue;
    }
    const double factor = scale * calibration.gen_scale;
    const double raw = factor == 0.0 ? RawForZeroFactor(physical, offset, scale, calibration.gen_scale)
                                     : std::round(physical / factor + offset);
    if (is_unsigned) {
      out.U16(static_cast<std::uint16_t>(std::clamp(raw, 0.0, 65535.0)));
    } else {
      out.I16(static_cast<std::int16_t>(std::clamp(raw, -32768.0, 32767.0)));
    }
  }
}

}  // namespace

void C3dWriteOptions::Check() const {
  if (point_scale && !(std::isfinite(*point_scale) && *point_scale > 0.0)) {
    throw core::Error("C3D writer: point scale must be a finite positive number");
  }
}

std::vector<C3dParameter> MakeC3dStringParameters(std::string_view name,
                                                  std::span<const std::string> strings,
                                                  std::string_view description) {
  std::size_t width = 1;
  for (const std::string& text : strings) width = std::max(width, text.size());
  width = std::min<std::size_t>(width, kMaxDimension);
  std::vector<C3dParameter> family;
  std::size_t begin = 0;
  do {
    const std::size_t count =
        std::min<std::size_t>(kMaxStringsPerParameter, strings.size() - begin);
    C3dParameter parameter;
    parameter.name = family.empty() ? std::string(name)
                                    : std::string(name) + std::to_string(family.size() + 1);
    parameter.description = std::string(description);
    parameter.type = C3dParameterType::kChar;
    parameter.dimensions = {static_cast<int>(width), static_cast<int>(count)};
    for (std::size_t i = begin; i < begin + count; ++i) {
      std::string text = strings[i].substr(0, width);
      text.resize(width, ' ');
      parameter.chars += text;
    }
    family.push_back(std::move(parameter));
    begin += count;
  } while (begin < strings.size());
  return family;
}

void WriteC3d(const C3dFile& file, std::ostream& stream, const C3dWriteOptions& options) {
  options.Check();
  const C3dData& data = file.data;
  CheckDataShape(data);

  Layout layout;
  layout.first_frame = file.FirstFrame();
  if (layout.first_frame < 0) Fail("negative first frame number");
  layout.last_frame = layout.first_frame + data.frame_count - 1;
  const double scale = ChooseScale(file, options);
  const float scale_float = static_cast<float>(scale);
  if (!(std::isfinite(scale_float) && scale_float > 0.0f)) {
    Fail("point scale " + std::to_string(scale) + " cannot be stored");
  }
  layout.scale = scale_float;
  layout.stored_scale = options.storage == C3dStorage::kFloat ? -scale_float : scale_float;
  layout.rate_hz = file.PointRateHz();
  if (!std::isfinite(layout.rate_hz) || layout.rate_hz < 0.0) Fail("invalid point rate");

  AnalogCalibration calibration = ReadAnalogCalibration(file, data.analog_channel_count);
  const bool is_unsigned = AnalogIsUnsigned(file);
  if (options.storage == C3dStorage::kInteger) {
    FitAnalogToIntegers(data, is_unsigned, calibration);
  } else {
    for (int c = 0; c < data.analog_channel_count; ++c) {
      const std::size_t channel = static_cast<std::size_t>(c);
      if (calibration.scale[channel] * calibration.gen_scale != 0.0) continue;
      for (std::size_t i = channel; i < data.analog.size();
           i += static_cast<std::size_t>(data.analog_channel_count)) {
        if (data.analog[i] != 0.0f) {
          Fail("analog channel " + std::to_string(c + 1) +
               " has scale 0 but holds non-zero values");
        }
      }
    }
  }

  // The parameter section's size does not depend on DATA_START's value, so
  // one trial layout gives the data start block.
  ByteBuffer parameters;
  AppendParameterSection(parameters, PrepareGroups(file, layout, calibration));
  layout.data_start_block =
      kFirstParameterBlock + static_cast<int>(parameters.size() / kBlockBytes);
  parameters.Clear();
  AppendParameterSection(parameters, PrepareGroups(file, layout, calibration));

  ByteBuffer header;
  AppendHeader(header, file, layout);
  header.WriteTo(stream);
  parameters.WriteTo(stream);

  ByteBuffer frame_bytes;
  std::size_t data_bytes = 0;
  for (int frame = 0; frame < data.frame_count; ++frame) {
    frame_bytes.Clear();
    AppendFrame(frame_bytes, file, frame, layout, options.storage, calibration, is_unsigned);
    frame_bytes.WriteTo(stream);
    data_bytes += frame_bytes.size();
  }
  const std::size_t padding = (kBlockBytes - data_bytes % kBlockBytes) % kBlockBytes;
  const std::vector<char> zeros(padding, 0);
  stream.write(zeros.data(), static_cast<std::streamsize>(zeros.size()));
  if (!stream) Fail("the output stream failed");
}

void WriteC3d(const C3dFile& file, const std::filesystem::path& path,
              const C3dWriteOptions& options) {
  try {
    options.Check();
  } catch (const core::Error& error) {
    throw core::FileError(path, error.what());
  }
  WriteFileAtomically(path, [&](std::ostream& stream) { WriteC3d(file, stream, options); });
}

}  // namespace opticap::io
