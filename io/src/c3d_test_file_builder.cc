#include "c3d_test_file_builder.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>

namespace opticap::io::testing {
namespace {

void Put(std::vector<std::uint8_t>& out, std::size_t at, const std::vector<std::uint8_t>& bytes) {
  if (out.size() < at + bytes.size()) out.resize(at + bytes.size(), 0);
  std::memcpy(out.data() + at, bytes.data(), bytes.size());
}

void Append(std::vector<std::uint8_t>& out, const std::vector<std::uint8_t>& bytes) {
  out.insert(out.end(), bytes.begin(), bytes.end());
}

}  // namespace

std::string Numbered(std::string_view prefix, int number) {
  std::string text(prefix);
  text += std::to_string(number);
  return text;
}

std::vector<std::uint8_t> EncodeInt16(C3dProcessor processor, std::int16_t value) {
  const auto bits = static_cast<std::uint16_t>(value);
  const auto low = static_cast<std::uint8_t>(bits & 0xFF);
  const auto high = static_cast<std::uint8_t>(bits >> 8);
  if (processor == C3dProcessor::kSgiMips) return {high, low};
  return {low, high};
}

std::vector<std::uint8_t> EncodeFloat(C3dProcessor processor, float value) {
  std::uint32_t bits = std::bit_cast<std::uint32_t>(value);
  if (processor == C3dProcessor::kDec) {
    // IEEE 1.f * 2^(E - 127) is VAX 0.1f * 2^(e - 128) with e = E + 2; the
    // sign and fraction bits stay. The 16-bit halves are swapped on disk.
    const std::uint32_t exponent = (bits >> 23) & 0xFF;
    if (exponent == 0) {
      bits = 0;  // zero (IEEE denormals have no VAX form; tests do not use them)
    } else if (exponent >= 254) {
      throw std::invalid_argument("float beyond the VAX F_floating range");
    } else {
      bits = (bits & 0x807FFFFFu) | ((exponent + 2) << 23);
    }
    return {static_cast<std::uint8_t>(bits >> 16), static_cast<std::uint8_t>(bits >> 24),
            static_cast<std::uint8_t>(bits), static_cast<std::uint8_t>(bits >> 8)};
  }
  const std::vector<std::uint8_t> big = {
      static_cast<std::uint8_t>(bits >> 24), static_cast<std::uint8_t>(bits >> 16),
      static_cast<std::uint8_t>(bits >> 8), static_cast<std::uint8_t>(bits)};
  if (processor == C3dProcessor::kSgiMips) return big;
  return {big[3], big[2], big[1], big[0]};
}

void C3dTestFileBuilder::AddInt16(int group_id, const std::string& name,
                                  std::vector<double> values, std::vector<int> dimensions) {
  if (dimensions.empty() && values.size() != 1) dimensions = {static_cast<int>(values.size())};
  AddParameter({group_id, name, 2, std::move(dimensions), std::move(values), {}, false, {}});
}

void C3dTestFileBuilder::AddFloat(int group_id, const std::string& name,
                                  std::vector<double> values, std::vector<int> dimensions) {
  if (dimensions.empty() && values.size() != 1) dimensions = {static_cast<int>(values.size())};
  AddParameter({group_id, name, 4, std::move(dimensions), std::move(values), {}, false, {}});
}

void C3dTestFileBuilder::AddStrings(int group_id, const std::string& name,
                                    const std::vector<std::string>& strings, int length) {
  std::string chars;
  for (const std::string& s : strings) {
    std::string padded = s.substr(0, static_cast<std::size_t>(length));
    padded.resize(static_cast<std::size_t>(length), ' ');
    chars += padded;
  }
  AddParameter({group_id, name, -1, {length, static_cast<int>(strings.size())}, {}, chars, false,
                {}});
}

void C3dTestFileBuilder::AddAnalogGroup(int words_per_frame, int samples_per_frame, std::optional<int> used) {
  analog_words_per_frame = words_per_frame;
  analog_samples_per_frame = samples_per_frame;
  AddGroup({2, "ANALOG", "", false});
  if (used) AddInt16(2, "USED", {static_cast<double>(*used)});
}

void C3dTestFileBuilder::DataInt16(std::int16_t value) { Append(data_, EncodeInt16(processor_, value)); }

void C3dTestFileBuilder::DataFloat(float value) { Append(data_, EncodeFloat(processor_, value)); }

std::vector<std::uint8_t> C3dTestFileBuilder::EncodeRecord(const Record& record, bool last) const {
  const std::string& name = record.is_group ? record.group.name : record.parameter.name;
  const bool locked = record.is_group ? record.group.locked : record.parameter.locked;
  const int length = static_cast<int>(name.size());
  const int id = record.is_group ? -record.group.id : record.parameter.group_id;
  std::vector<std::uint8_t> out(2 + name.size());
  out[0] = static_cast<std::uint8_t>(static_cast<std::int8_t>(locked ? -length : length));
  out[1] = static_cast<std::uint8_t>(static_cast<std::int8_t>(id));
  std::copy(name.begin(), name.end(), out.begin() + 2);
  std::vector<std::uint8_t> body;
  if (record.is_group) {
    body.push_back(static_cast<std::uint8_t>(record.group.description.size()));
    body.insert(body.end(), record.group.description.begin(), record.group.description.end());
  } else {
    const C3dTestParameter& p = record.parameter;
    body.push_back(static_cast<std::uint8_t>(static_cast<std::int8_t>(p.type)));
    body.push_back(static_cast<std::uint8_t>(p.dimensions.size()));
    for (int d : p.dimensions) body.push_back(static_cast<std::uint8_t>(d));
    switch (p.type) {
      case -1: body.insert(body.end(), p.chars.begin(), p.chars.end()); break;
      case 1:
        for (double v : p.numbers) body.push_back(static_cast<std::uint8_t>(v));
        break;
      case 2:
        for (double v : p.numbers) Append(body, EncodeInt16(processor_, static_cast<std::int16_t>(v)));
        break;
      case 4:
        for (double v : p.numbers) Append(body, EncodeFloat(processor_, static_cast<float>(v)));
        break;
      default: break;  // an unknown type: no data
    }
    body.push_back(static_cast<std::uint8_t>(p.description.size()));
    body.insert(body.end(), p.description.begin(), p.description.end());
  }
  int offset = last && terminate_with_zero_offset ? 0 : static_cast<int>(body.size()) + 2;
  if (last && last_record_offset != 0) offset = last_record_offset;
  Append(out, EncodeInt16(processor_, static_cast<std::int16_t>(offset)));
  Append(out, body);
  return out;
}

std::vector<std::uint8_t> C3dTestFileBuilder::Build() const {
  std::vector<std::uint8_t> section;
  const std::uint8_t processor_code =
      processor_byte >= 0 ? static_cast<std::uint8_t>(processor_byte)
                          : static_cast<std::uint8_t>(processor_);
  section = {1, 0x50, 0, processor_code};
  for (std::size_t i = 0; i < records_.size(); ++i) {
    Append(section, EncodeRecord(records_[i], i + 1 == records_.size()));
  }
  section.push_back(0);  // a 0-length name ends the section
  section.push_back(0);
  std::size_t blocks = (section.size() + 511) / 512 + static_cast<std::size_t>(extra_parameter_blocks);
  section[2] = static_cast<std::uint8_t>(declared_block_count >= 0 ? declared_block_count : blocks);

  const std::size_t parameter_offset = static_cast<std::size_t>(parameter_block - 1) * 512;
  std::size_t data_block = static_cast<std::size_t>(parameter_block) + blocks;
  if (data_start_block > 0) {
    if (static_cast<std::size_t>(data_start_block - 1) * 512 < parameter_offset + section.size()) {
      throw std::logic_error("data start block inside the parameter records");
    }
    data_block = static_cast<std::size_t>(data_start_block);
  }

  std::vector<std::uint8_t> file(512, 0);
  auto word = [&](int n, std::int16_t value) {
    Put(file, static_cast<std::size_t>(2 * (n - 1)), EncodeInt16(processor_, value));
  };
  auto float_word = [&](int n, float value) {
    Put(file, static_cast<std::size_t>(2 * (n - 1)), EncodeFloat(processor_, value));
  };
  file[0] = static_cast<std::uint8_t>(parameter_block);
  file[1] = 0x50;
  word(2, static_cast<std::int16_t>(point_count));
  word(3, static_cast<std::int16_t>(analog_words_per_frame));
  word(4, static_cast<std::int16_t>(first_frame));
  word(5, static_cast<std::int16_t>(last_frame));
  word(6, 10);
  float_word(7, scale_factor);
  word(9, static_cast<std::int16_t>(data_block));
  word(10, static_cast<std::int16_t>(analog_samples_per_frame));
  float_word(11, frame_rate_hz);
  if (!header_events.empty()) {
    word(150, 0x3039);
    word(151, static_cast<std::int16_t>(header_events.size()));
    for (std::size_t i = 0; i < header_events.size() && i < 18; ++i) {
      float_word(153 + 2 * static_cast<int>(i), static_cast<float>(header_events[i].time_s));
      file[2 * (189 - 1) + i] = header_events[i].displayed ? 1 : 0;
      std::string label = header_events[i].label;
      label.resize(4, ' ');
      Put(file, 2 * (199 - 1) + 4 * i, std::vector<std::uint8_t>(label.begin(), label.end()));
    }
  }
  Put(file, parameter_offset, section);
  const std::size_t data_offset = (data_block - 1) * 512;
  file.resize(std::max(file.size(), data_offset), 0);
  file.resize(data_offset, 0);
  Append(file, data_);
  file.resize((file.size() + 511) / 512 * 512, 0);
  return file;
}

double SmallFileCoordinate(int frame, int point, int axis) {
  return frame * 100 + point * 10 + axis - 200 + 0.5;
}

std::int16_t SmallFileWord4(int frame, int point) {
  if (point % 3 == 2 && frame == 1) return -1;
  return static_cast<std::int16_t>(((point + 1) << 8) | (frame * 3 + point));
}

double SmallFileAnalogRaw(int frame, int sample, int channel) {
  return frame * 10 + sample * 3 + channel * 7 - 20;
}

namespace {

C3dTestFileBuilder PointFile(C3dProcessor processor, int points, int frames, std::optional<float> scale,
                             double rate, std::optional<int> used) {
  C3dTestFileBuilder b(processor);
  b.point_count = points;
  b.last_frame = frames;
  b.scale_factor = scale.value_or(-1.0f);
  b.AddGroup({1, "POINT", "", false});
  if (used) b.AddInt16(1, "USED", {static_cast<double>(*used)});
  if (scale) b.AddFloat(1, "SCALE", {*scale});
  b.AddFloat(1, "RATE", {rate});
  return b;
}

}  // namespace

C3dTestFileBuilder MakePointFile(C3dProcessor processor, int points, int frames, float scale, double rate,
                                 std::optional<int> used) {
  return PointFile(processor, points, frames, scale, rate, used);
}

C3dTestFileBuilder MakePointFileWithoutScale(C3dProcessor processor, int points, int frames, double rate) {
  return PointFile(processor, points, frames, std::nullopt, rate, std::nullopt);
}

C3dTestFileBuilder MakeSmallFile(C3dProcessor processor, C3dStorage storage, int points,
                                 int frames) {
  C3dTestFileBuilder b(processor);
  const bool is_float = storage == C3dStorage::kFloat;
  const float scale = is_float ? -kSmallFileIntegerScale : kSmallFileIntegerScale;
  b.point_count = points;
  b.analog_words_per_frame = 4;
  b.analog_samples_per_frame = 2;
  b.first_frame = 1;
  b.last_frame = frames;
  b.scale_factor = scale;
  b.frame_rate_hz = 50.0f;
  b.data_start_block = 8;
  b.AddGroup({1, "POINT", "3-D point parameters", false});
  b.AddInt16(1, "USED", {static_cast<double>(points)});
  b.AddFloat(1, "SCALE", {scale});
  b.AddFloat(1, "RATE", {50.0});
  b.AddInt16(1, "FRAMES", {static_cast<double>(frames)});
  b.AddInt16(1, "DATA_START", {8});
  std::vector<std::string> labels;
  for (int p = 0; p < points; ++p) labels.push_back(Numbered("P", p));
  b.AddStrings(1, "LABELS", labels, 4);
  b.AddStrings(1, "UNITS", {"mm"}, 4);
  b.AddGroup({2, "ANALOG", "Analog parameters", false});
  b.AddInt16(2, "USED", {2});
  b.AddStrings(2, "LABELS", {"FZ", "EMG"}, 4);
  b.AddFloat(2, "SCALE", {0.5, 2.0});
  b.AddInt16(2, "OFFSET", {10, -4});
  b.AddFloat(2, "GEN_SCALE", {0.25});
  b.AddFloat(2, "RATE", {100.0});
  for (int f = 0; f < frames; ++f) {
    for (int p = 0; p < points; ++p) {
      for (int axis = 0; axis < 3; ++axis) {
        const double stored = SmallFileCoordinate(f, p, axis);
        if (is_float) {
          b.DataFloat(static_cast<float>(stored));
        } else {
          b.DataInt16(static_cast<std::int16_t>(stored - 0.5));
        }
      }
      if (is_float) {
        b.DataFloat(SmallFileWord4(f, p));
      } else {
        b.DataInt16(SmallFileWord4(f, p));
      }
    }
    for (int s = 0; s < 2; ++s) {
      for (int c = 0; c < 2; ++c) {
        if (is_float) {
          b.DataFloat(static_cast<float>(SmallFileAnalogRaw(f, s, c)));
        } else {
          b.DataInt16(static_cast<std::int16_t>(SmallFileAnalogRaw(f, s, c)));
        }
      }
    }
  }
  return b;
}

}  // namespace opticap::io::testing
