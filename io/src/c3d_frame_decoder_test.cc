// C3dFrameDecoder on random frames of every processor type and storage,
// against a model of the rules written here from c3d_frame_decoder.h and
// c3d_byte_order.h (fmod/trunc and ldexp in double, as the rules read), and
// the vector decoding (kFastest) against the one-sample one (kScalar).

#include "c3d_frame_decoder.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace opticap::io::internal {
namespace {

float ModelToFloat(double value) {
  if (value > std::numeric_limits<float>::max()) return std::numeric_limits<float>::infinity();
  if (value < -std::numeric_limits<float>::max()) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(value);
}

// VAX F_floating bits (sign, exponent, fraction as IEEE lays them out) as
// the value they stand for: 1.f * 2^(e - 129), zero for e == 0, NaN for the
// reserved operand.
float ModelVax(std::uint32_t bits) {
  const int exponent = static_cast<int>((bits >> 23) & 0xFF);
  if (exponent == 0) return (bits >> 31) != 0 ? std::numeric_limits<float>::quiet_NaN() : 0.0f;
  const double magnitude =
      std::ldexp(static_cast<double>((bits & 0x7FFFFF) | 0x800000u), exponent - 129 - 23);
  return static_cast<float>((bits >> 31) != 0 ? -magnitude : magnitude);
}

// One word as it lies in a file of `processor`: IEEE bits for Intel and
// SGI, VAX bits for DEC.
void AppendWord32(C3dProcessor processor, std::uint32_t bits, std::vector<std::uint8_t>& bytes) {
  const auto byte = [&](int shift) { return static_cast<std::uint8_t>(bits >> shift); };
  switch (processor) {
    case C3dProcessor::kIntel:
      bytes.insert(bytes.end(), {byte(0), byte(8), byte(16), byte(24)});
      break;
    case C3dProcessor::kSgiMips:
      bytes.insert(bytes.end(), {byte(24), byte(16), byte(8), byte(0)});
      break;
    case C3dProcessor::kDec:  // the more significant 16-bit word first, each little-endian
      bytes.insert(bytes.end(), {byte(16), byte(24), byte(0), byte(8)});
      break;
  }
}

void AppendWord16(C3dProcessor processor, std::uint16_t value, std::vector<std::uint8_t>& bytes) {
  const auto low = static_cast<std::uint8_t>(value);
  const auto high = static_cast<std::uint8_t>(value >> 8);
  if (processor == C3dProcessor::kSgiMips) {
    bytes.insert(bytes.end(), {high, low});
  } else {
    bytes.insert(bytes.end(), {low, high});
  }
}

float ModelFloat(C3dProcessor processor, std::uint32_t bits) {
  return processor == C3dProcessor::kDec ? ModelVax(bits) : std::bit_cast<float>(bits);
}

// IEEE bits of `value` as the file's bits: for DEC the VAX bits of the same
// value where they exist (exponent + 2), else `value`'s bits unchanged
// (which then read as another, often rare, number).
std::uint32_t FileBits(C3dProcessor processor, float value) {
  std::uint32_t bits = std::bit_cast<std::uint32_t>(value);
  if (processor != C3dProcessor::kDec) return bits;
  if (value == 0.0f) return 0;
  const std::uint32_t exponent = (bits >> 23) & 0xFF;
  if (exponent > 0 && exponent < 254) bits += 2u << 23;
  return bits;
}

struct ModelTally {
  std::uint64_t unsigned_minus_one = 0;
  std::uint64_t not_integral = 0;
  std::uint64_t lenient_missing = 0;
};

C3dPointSample ModelFloatSample(float x, float y, float z, float word4, bool lenient,
                                float point_scale, ModelTally& tally) {
  C3dPointSample sample;
  sample.x = x;
  sample.y = y;
  sample.z = z;
  sample.word4 = word4;
  if (!(word4 >= 0.0f && std::isfinite(x) && std::isfinite(y) && std::isfinite(z))) return sample;
  const bool minus_one_as_unsigned =
      std::isfinite(word4) && std::fmod(std::trunc(static_cast<double>(word4)), 65536.0) >= 32768.0;
  if (minus_one_as_unsigned) ++tally.unsigned_minus_one;
  if (lenient && (minus_one_as_unsigned || (x == 0.0f && y == 0.0f && z == 0.0f))) {
    ++tally.lenient_missing;
    return sample;
  }
  sample.valid = true;
  if (word4 <= 65535.0f && std::trunc(word4) == word4) {
    const int bits = static_cast<int>(word4);
    sample.residual = ModelToFloat((bits & 0xFF) * static_cast<double>(std::fabs(point_scale)));
    sample.camera_mask = static_cast<std::uint8_t>((bits >> 8) & 0x7F);
  } else {
    ++tally.not_integral;
  }
  return sample;
}

C3dPointSample ModelIntegerSample(std::int16_t x, std::int16_t y, std::int16_t z,
                                  std::int16_t word4, bool lenient, float point_scale,
                                  ModelTally& tally) {
  C3dPointSample sample;
  sample.x = ModelToFloat(x * static_cast<double>(point_scale));
  sample.y = ModelToFloat(y * static_cast<double>(point_scale));
  sample.z = ModelToFloat(z * static_cast<double>(point_scale));
  sample.word4 = word4;
  if (word4 < 0) return sample;
  if (lenient && x == 0 && y == 0 && z == 0) {
    ++tally.lenient_missing;
    return sample;
  }
  sample.valid = true;
  sample.residual = ModelToFloat((word4 & 0xFF) * static_cast<double>(std::fabs(point_scale)));
  sample.camera_mask = static_cast<std::uint8_t>((word4 >> 8) & 0x7F);
  return sample;
}

// Random words, mostly those of usual samples, with every kind of odd one.
class WordSource {
 public:
  explicit WordSource(std::uint32_t seed) : random_(seed) {}

  float Coordinate() {
    switch (Pick(40)) {
      case 0: return std::numeric_limits<float>::quiet_NaN();
      case 1: return std::numeric_limits<float>::infinity();
      case 2: return -std::numeric_limits<float>::infinity();
      case 3: return 0.0f;
      case 4: return -0.0f;
      case 5: return std::bit_cast<float>(static_cast<std::uint32_t>(random_()));
      case 6: return 1e-40f;  // an IEEE denormal (DEC: rare bits)
      default: return std::uniform_real_distribution<float>(-5000.0f, 5000.0f)(random_);
    }
  }
  float Word4() {
    switch (Pick(30)) {
      case 0: return -1.0f;
      case 1: return 65535.0f;
      case 2: return 32768.0f;
      case 3: return 0x18000 + 3.0f;  // low 16 bits 0x8003
      case 4: return 12.5f;
      case 5: return 1e20f;
      case 6: return std::numeric_limits<float>::quiet_NaN();
      case 7: return std::numeric_limits<float>::infinity();
      case 8: return -0.0f;
      case 9: return 65536.0f + 7.0f;
      case 10: return 0x1p41f;
      case 11: return std::bit_cast<float>(static_cast<std::uint32_t>(random_()));
      default: return static_cast<float>(Pick(32768));
    }
  }
  // Raw VAX bits with exponent 0..3 (zero, reserved operand, denormals).
  std::uint32_t RareVax() {
    return (static_cast<std::uint32_t>(random_()) & 0x807FFFFFu) | (Pick(4) << 23);
  }
  std::uint32_t Pick(std::uint32_t n) { return static_cast<std::uint32_t>(random_() % n); }
  std::uint16_t Word16() {
    switch (Pick(8)) {
      case 0: return 0;
      case 1: return 0xFFFF;
      case 2: return 0x8000;
      default: return static_cast<std::uint16_t>(random_());
    }
  }

 private:
  std::mt19937 random_;
};

struct Case {
  C3dProcessor processor;
  C3dStorage storage;
  bool lenient;
  int points;
  int frames;
  int channels;
  int samples_per_frame;
  float scale;
};

std::string Describe(const Case& c) {
  return std::string(ToString(c.processor)) + " " + std::string(ToString(c.storage)) +
         (c.lenient ? " lenient" : "") + " points " + std::to_string(c.points) + " frames " +
         std::to_string(c.frames) + " analog " + std::to_string(c.channels) + "x" +
         std::to_string(c.samples_per_frame) + " scale " + std::to_string(c.scale);
}

void ExpectSameSample(const C3dPointSample& actual, const C3dPointSample& expected,
                      const std::string& where) {
  EXPECT_EQ(std::bit_cast<std::uint32_t>(actual.x), std::bit_cast<std::uint32_t>(expected.x))
      << where;
  EXPECT_EQ(std::bit_cast<std::uint32_t>(actual.y), std::bit_cast<std::uint32_t>(expected.y))
      << where;
  EXPECT_EQ(std::bit_cast<std::uint32_t>(actual.z), std::bit_cast<std::uint32_t>(expected.z))
      << where;
  EXPECT_EQ(std::bit_cast<std::uint32_t>(actual.word4),
            std::bit_cast<std::uint32_t>(expected.word4))
      << where;
  EXPECT_EQ(actual.valid, expected.valid) << where;
  EXPECT_EQ(std::bit_cast<std::uint32_t>(actual.residual),
            std::bit_cast<std::uint32_t>(expected.residual))
      << where;
  EXPECT_EQ(actual.camera_mask, expected.camera_mask) << where;
}

// Builds random frames for `c`, decodes them with both kernels and checks
// both against the model.
void CheckCase(const Case& c, WordSource& words) {
  C3dFrameLayout layout;
  layout.storage = c.storage;
  layout.point_count = c.points;
  layout.analog_channel_count = c.channels;
  layout.analog_samples_per_frame = c.samples_per_frame;
  layout.frame_count = c.frames;
  layout.point_scale = c.scale;
  layout.analog_gen_scale = 0.5;
  for (int i = 0; i < c.channels; ++i) {
    layout.analog_offset.push_back(i * 3.0);
    layout.analog_scale.push_back(0.25 + i);
  }
  layout.analog_unsigned = c.channels > 1 && c.storage == C3dStorage::kInteger;

  std::vector<std::uint8_t> bytes;
  std::vector<C3dPointSample> expected_points;
  std::vector<float> expected_analog;
  ModelTally expected_tally;
  const bool is_float = c.storage == C3dStorage::kFloat;
  for (int f = 0; f < c.frames; ++f) {
    for (int p = 0; p < c.points; ++p) {
      if (is_float) {
        std::uint32_t bits[4];
        for (int k = 0; k < 3; ++k) bits[k] = FileBits(c.processor, words.Coordinate());
        bits[3] = FileBits(c.processor, words.Word4());
        if (c.processor == C3dProcessor::kDec && words.Pick(20) == 0) {
          bits[words.Pick(4)] = words.RareVax();
        }
        for (std::uint32_t word : bits) AppendWord32(c.processor, word, bytes);
        expected_points.push_back(ModelFloatSample(
            ModelFloat(c.processor, bits[0]), ModelFloat(c.processor, bits[1]),
            ModelFloat(c.processor, bits[2]), ModelFloat(c.processor, bits[3]), c.lenient,
            c.scale, expected_tally));
      } else {
        std::uint16_t value[4];
        for (std::uint16_t& v : value) v = words.Word16();
        if (words.Pick(10) == 0) value[0] = value[1] = value[2] = 0;
        for (std::uint16_t v : value) AppendWord16(c.processor, v, bytes);
        expected_points.push_back(ModelIntegerSample(
            static_cast<std::int16_t>(value[0]), static_cast<std::int16_t>(value[1]),
            static_cast<std::int16_t>(value[2]), static_cast<std::int16_t>(value[3]), c.lenient,
            c.scale, expected_tally));
      }
    }
    for (int s = 0; s < c.samples_per_frame; ++s) {
      for (int ch = 0; ch < c.channels; ++ch) {
        double raw;
        if (is_float) {
          const float value = words.Coordinate();
          const std::uint32_t bits = FileBits(c.processor, value);
          AppendWord32(c.processor, bits, bytes);
          raw = ModelFloat(c.processor, bits);
        } else {
          const std::uint16_t value = words.Word16();
          AppendWord16(c.processor, value, bytes);
          raw = layout.analog_unsigned ? value : static_cast<std::int16_t>(value);
        }
        const auto channel = static_cast<std::size_t>(ch);
        expected_analog.push_back(ModelToFloat((raw - layout.analog_offset[channel]) *
                                               layout.analog_scale[channel] *
                                               layout.analog_gen_scale));
      }
    }
  }

  for (C3dDecodeKernel kernel : {C3dDecodeKernel::kFastest, C3dDecodeKernel::kScalar}) {
    const C3dFrameDecoder decoder(layout, c.processor, C3dReadOptions{c.lenient}, kernel);
    ASSERT_EQ(decoder.FrameBytes() * static_cast<std::size_t>(c.frames), bytes.size());
    std::vector<C3dPointSample> points(expected_points.size());
    std::vector<float> analog(expected_analog.size());
    C3dWord4Tally tally;
    decoder.Decode(bytes, points, analog, &tally);
    const std::string where =
        Describe(c) + (kernel == C3dDecodeKernel::kScalar ? " scalar" : " fastest");
    for (std::size_t i = 0; i < points.size(); ++i) {
      ExpectSameSample(points[i], expected_points[i], where + " sample " + std::to_string(i));
    }
    for (std::size_t i = 0; i < analog.size(); ++i) {
      EXPECT_EQ(std::bit_cast<std::uint32_t>(analog[i]),
                std::bit_cast<std::uint32_t>(expected_analog[i]))
          << where << " analog " << i;
    }
    EXPECT_EQ(tally.unsigned_minus_one, expected_tally.unsigned_minus_one) << where;
    EXPECT_EQ(tally.not_integral, expected_tally.not_integral) << where;
    EXPECT_EQ(tally.lenient_missing, expected_tally.lenient_missing) << where;
  }
}

TEST(C3dFrameDecoder, MatchesTheModelOnRandomFrames) {
  WordSource words(20240611);
  for (C3dProcessor processor :
       {C3dProcessor::kIntel, C3dProcessor::kDec, C3dProcessor::kSgiMips}) {
    for (C3dStorage storage : {C3dStorage::kFloat, C3dStorage::kInteger}) {
      for (bool lenient : {false, true}) {
        // Point counts around the vector width (1..7 alone, 8, 9..15 with
        // an overlapping last group) and a larger one.
        for (int points : {1, 3, 7, 8, 9, 12, 15, 16, 17, 44}) {
          for (int channels : {0, 2}) {
            const float scale = storage == C3dStorage::kFloat ? -0.125f : 0.0625f;
            CheckCase({processor, storage, lenient, points, 5, channels, 2, scale}, words);
          }
        }
        // Residuals beyond float's range (255 * 3e36 > FLT_MAX) and a scale
        // whose products need rounding.
        const float sign = storage == C3dStorage::kFloat ? -1.0f : 1.0f;
        CheckCase({processor, storage, lenient, 20, 3, 0, 1, sign * 3e36f}, words);
        CheckCase({processor, storage, lenient, 20, 3, 0, 1, sign * 0.1f}, words);
      }
    }
  }
}

TEST(C3dFrameDecoder, MostlyUsualSamplesMatchTheModel) {
  // Long runs of usual samples take the vector decoding's shortest way;
  // a few odd ones sit anywhere in them.
  WordSource words(7);
  for (C3dProcessor processor :
       {C3dProcessor::kIntel, C3dProcessor::kDec, C3dProcessor::kSgiMips}) {
    for (bool lenient : {false, true}) {
      C3dFrameLayout layout;
      layout.storage = C3dStorage::kFloat;
      layout.point_count = 37;
      layout.frame_count = 40;
      layout.point_scale = -0.5f;
      std::vector<std::uint8_t> bytes;
      std::vector<C3dPointSample> expected;
      ModelTally expected_tally;
      for (int i = 0; i < layout.point_count * layout.frame_count; ++i) {
        std::uint32_t bits[4];
        for (int k = 0; k < 3; ++k) {
          bits[k] = FileBits(processor, static_cast<float>(words.Pick(20000)) * 0.25f - 2500.0f);
        }
        bits[3] = FileBits(processor, static_cast<float>(words.Pick(32768)));
        if (words.Pick(50) == 0) bits[words.Pick(3)] = FileBits(processor, words.Coordinate());
        if (words.Pick(50) == 0) bits[3] = FileBits(processor, words.Word4());
        if (words.Pick(100) == 0) bits[0] = bits[1] = bits[2] = 0;
        for (std::uint32_t word : bits) AppendWord32(processor, word, bytes);
        expected.push_back(ModelFloatSample(ModelFloat(processor, bits[0]),
                                            ModelFloat(processor, bits[1]),
                                            ModelFloat(processor, bits[2]),
                                            ModelFloat(processor, bits[3]), lenient,
                                            layout.point_scale, expected_tally));
      }
      const C3dFrameDecoder decoder(layout, processor, C3dReadOptions{lenient});
      std::vector<C3dPointSample> points(expected.size());
      C3dWord4Tally tally;
      // All frames at once, and frame by frame (as the stream reader does).
      decoder.Decode(bytes, points, {}, &tally);
      for (std::size_t i = 0; i < points.size(); ++i) {
        ExpectSameSample(points[i], expected[i], "sample " + std::to_string(i));
      }
      EXPECT_EQ(tally.unsigned_minus_one, expected_tally.unsigned_minus_one);
      EXPECT_EQ(tally.not_integral, expected_tally.not_integral);
      EXPECT_EQ(tally.lenient_missing, expected_tally.lenient_missing);
      std::vector<C3dPointSample> frame(static_cast<std::size_t>(layout.point_count));
      for (int f = 0; f < layout.frame_count; ++f) {
        decoder.Decode(std::span(bytes).subspan(static_cast<std::size_t>(f) * decoder.FrameBytes(),
                                                decoder.FrameBytes()),
                       frame, {});
        for (std::size_t p = 0; p < frame.size(); ++p) {
          ExpectSameSample(frame[p], expected[static_cast<std::size_t>(f) * frame.size() + p],
                           "frame " + std::to_string(f) + " point " + std::to_string(p));
        }
      }
    }
  }
}

TEST(C3dFrameDecoder, RejectsSpansThatDoNotFitTheLayout) {
  C3dFrameLayout layout;
  layout.storage = C3dStorage::kFloat;
  layout.point_count = 2;
  layout.frame_count = 1;
  const C3dFrameDecoder decoder(layout, C3dProcessor::kIntel, {});
  std::vector<std::uint8_t> bytes(decoder.FrameBytes());
  std::vector<C3dPointSample> points(3);
  EXPECT_THROW(decoder.Decode(bytes, points, {}), std::logic_error);
  bytes.push_back(0);
  points.resize(2);
  EXPECT_THROW(decoder.Decode(bytes, points, {}), std::logic_error);
}

}  // namespace
}  // namespace opticap::io::internal
