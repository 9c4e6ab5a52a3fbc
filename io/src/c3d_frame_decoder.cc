#include "c3d_frame_decoder.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "c3d_byte_order.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define OPTICAP_C3D_AVX2 1
#else
#define OPTICAP_C3D_AVX2 0
#endif

namespace opticap::io::internal {
namespace {

// The AVX2 path stores x, y, z, word4 as one 16-byte block, then the
// residual as a 32-bit lane and valid, camera mask (and the padding) as
// another.
static_assert(offsetof(C3dPointSample, y) == 4 && offsetof(C3dPointSample, z) == 8 &&
              offsetof(C3dPointSample, word4) == 12 &&
              offsetof(C3dPointSample, residual) == 16 && offsetof(C3dPointSample, valid) == 20 &&
              offsetof(C3dPointSample, camera_mask) == 21 && sizeof(C3dPointSample) == 24);

// A double as the nearest float; values beyond float's range become
// infinities (a plain conversion would be undefined for them).
float ToFloat(double value) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (value > kMax) return std::numeric_limits<float>::infinity();
  if (value < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(value);
}

// Whether a float is neither infinite nor NaN, from its exponent bits.
bool IsFiniteFloat(float value) {
  constexpr std::uint32_t kExponentMask = 0x7F800000u;
  return (std::bit_cast<std::uint32_t>(value) & kExponentMask) != kExponentMask;
}

// The low 16 bits of trunc(word4) for a finite word4 >= 0. At 2^40 and above
// a float is a multiple of 2^17, so its low 16 bits are 0; below, the
// conversion to uint64 truncates exactly.
std::uint32_t Low16Bits(float word4) {
  constexpr float kAllMultiplesOf2To16 = 0x1p40f;
  if (word4 >= kAllMultiplesOf2To16) return 0;
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(word4) & 0xFFFF);
}

// Decodes a usual float sample (finite x, y, z, a fourth word that is an
// integer 0..32767 and, when lenient, x, y, z not all 0) as
// C3dFrameDecoder::DecodeFloatPoint would; false, with `sample` untouched,
// for any other.
template <bool kLenient>
bool DecodeUsualFloatPoint(float x, float y, float z, float word4, const float* residuals,
                           C3dPointSample& sample) {
  if (!(IsFiniteFloat(x) && IsFiniteFloat(y) && IsFiniteFloat(z) && word4 >= 0.0f &&
        word4 <= 32767.0f)) {
    return false;
  }
  const auto bits = static_cast<std::int32_t>(word4);
  if (static_cast<float>(bits) != word4 || (kLenient && x == 0.0f && y == 0.0f && z == 0.0f)) {
    return false;
  }
  sample.x = x;
  sample.y = y;
  sample.z = z;
  sample.word4 = word4;
  sample.valid = true;
  sample.residual = residuals[bits & 0xFF];
  sample.camera_mask = static_cast<std::uint8_t>(bits >> 8);  // bits <= 0x7FFF
  return true;
}

#if OPTICAP_C3D_AVX2
#define OPTICAP_AVX2 __attribute__((target("avx2")))
#define OPTICAP_AVX2_INLINE [[gnu::always_inline]] inline __attribute__((target("avx2")))

// The AVX2 decoding of float samples, eight at a time, for CPUs that have
// it (checked at run time). Most samples of most files are usual: x, y, z
// finite and a fourth word that is an integer 0..32767 (so valid, no -1
// stored as 65535.0, residual and mask known), and, when lenient, x, y, z
// not all 0. Those are decoded here; any other sample, and samples with
// words the vector conversion cannot give (DEC numbers with exponent 0, 1
// or 2 other than +0, "rare"), go to the scalar decoding.
//
// The eight samples lie two per 256-bit vector (words[k]: samples 2k and
// 2k + 1). Values with one lane per sample (word4, word4_bits) have sample
// 2j in lane j and sample 2j + 1 in lane 4 + j.
struct EightFloatSamples {
  __m256i words[4];     // IEEE single bits
  __m256i rare[4];      // all ones in rare lanes (DEC only)
  __m256 word4;         // the fourth words
  __m256i word4_bits;   // trunc(word4) & 0x7FFF
  __m256 usual_word4;   // all ones where word4 == word4_bits (an integer 0..32767)
};

template <class Words>
OPTICAP_AVX2_INLINE __m256i LoadIeeeBits(const std::uint8_t* bytes, __m256i& rare) {
  const __m256i words = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(bytes));
  rare = _mm256_setzero_si256();
  if constexpr (Words::kProcessor == C3dProcessor::kIntel) {
    return words;
  } else if constexpr (Words::kProcessor == C3dProcessor::kSgiMips) {
    // Big-endian: reverse the bytes of each word.
    const __m256i order = _mm256_setr_epi8(3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12,
                                           3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12);
    return _mm256_shuffle_epi8(words, order);
  } else {
    // VAX: the more significant 16-bit half first, then exponent - 2 (see
    // DecodeVaxFloatBits); +0 stays; anything else with exponent <= 2 is rare.
    const __m256i order = _mm256_setr_epi8(2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13,
                                           2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13);
    const __m256i bits = _mm256_shuffle_epi8(words, order);
    const __m256i two_in_exponent = _mm256_set1_epi32(2 << 23);
    const __m256i exponent = _mm256_and_si256(bits, _mm256_set1_epi32(0x7F800000));
    const __m256i shifted = _mm256_cmpgt_epi32(exponent, two_in_exponent);
    const __m256i zero = _mm256_cmpeq_epi32(bits, _mm256_setzero_si256());
    rare = _mm256_andnot_si256(_mm256_or_si256(shifted, zero), _mm256_set1_epi32(-1));
    return _mm256_sub_epi32(bits, _mm256_and_si256(shifted, two_in_exponent));
  }
}

template <class Words>
OPTICAP_AVX2_INLINE void LoadEightFloatSamples(const std::uint8_t* bytes, EightFloatSamples& eight) {
  for (int k = 0; k < 4; ++k) eight.words[k] = LoadIeeeBits<Words>(bytes + 32 * k, eight.rare[k]);
  // Within each 128-bit half: (z, z', w, w') of two samples, then the w's.
  const __m256 zw_01 = _mm256_unpackhi_ps(_mm256_castsi256_ps(eight.words[0]),
                                          _mm256_castsi256_ps(eight.words[1]));
  const __m256 zw_23 = _mm256_unpackhi_ps(_mm256_castsi256_ps(eight.words[2]),
                                          _mm256_castsi256_ps(eight.words[3]));
  eight.word4 = _mm256_castpd_ps(
      _mm256_unpackhi_pd(_mm256_castps_pd(zw_01), _mm256_castps_pd(zw_23)));
  // An integer 0..32767 is the only float equal to its truncation's low 15
  // bits (NaN and out-of-range values truncate to 0x80000000, low bits 0).
  eight.word4_bits = _mm256_and_si256(_mm256_cvttps_epi32(eight.word4), _mm256_set1_epi32(0x7FFF));
  eight.usual_word4 = _mm256_cmp_ps(_mm256_cvtepi32_ps(eight.word4_bits), eight.word4, _CMP_EQ_OQ);
}

// Four all-ones/zero lane masks, one per words[k], as one lane per sample:
// saturating packs keep all ones and zeros, and within each 128-bit half
// lane j then holds the four lanes of sample 2j (low half) or 2j + 1 (high
// half) as bytes, lane 0 lowest.
OPTICAP_AVX2_INLINE __m256i PerSampleBytes(const __m256i (&lanes)[4]) {
  return _mm256_packs_epi16(_mm256_packs_epi32(lanes[0], lanes[1]),
                            _mm256_packs_epi32(lanes[2], lanes[3]));
}

// All ones in the lanes (one per sample) of samples whose x, y, z are all 0
// (-0 included).
OPTICAP_AVX2_INLINE __m256i ZeroPoints(const EightFloatSamples& eight) {
  __m256i zero[4];
  for (int k = 0; k < 4; ++k) {
    zero[k] = _mm256_castps_si256(
        _mm256_cmp_ps(_mm256_castsi256_ps(eight.words[k]), _mm256_setzero_ps(), _CMP_EQ_OQ));
  }
  const __m256i xyz = _mm256_set1_epi32(0x00FFFFFF);
  return _mm256_cmpeq_epi32(_mm256_and_si256(PerSampleBytes(zero), xyz), xyz);
}

// Whether all eight samples are usual, with few instructions. A lane's
// exponent is its top byte once shifted left by one; it is 0xFF (infinity
// or NaN) in some sample iff the bytewise maximum over the samples is.
template <bool kLenient>
OPTICAP_AVX2_INLINE bool AllUsual(const EightFloatSamples& eight) {
  const __m256i highest = _mm256_max_epu8(
      _mm256_max_epu8(_mm256_slli_epi32(eight.words[0], 1), _mm256_slli_epi32(eight.words[1], 1)),
      _mm256_max_epu8(_mm256_slli_epi32(eight.words[2], 1), _mm256_slli_epi32(eight.words[3], 1)));
  const __m256i exponent_ones = _mm256_cmpeq_epi8(highest, _mm256_set1_epi8(-1));
  const __m256i rare = _mm256_or_si256(_mm256_or_si256(eight.rare[0], eight.rare[1]),
                                       _mm256_or_si256(eight.rare[2], eight.rare[3]));
  const __m256i top_bytes = _mm256_set1_epi32(static_cast<int>(0xFF000000u));
  if (!_mm256_testz_si256(_mm256_or_si256(_mm256_and_si256(exponent_ones, top_bytes), rare),
                          _mm256_set1_epi32(-1)) ||
      _mm256_movemask_ps(eight.usual_word4) != 0xFF) {
    return false;
  }
  if constexpr (kLenient) {
    const __m256i zero = ZeroPoints(eight);
    return _mm256_testz_si256(zero, zero);
  }
  return true;
}

// Which of the eight samples are usual (bit i: sample i).
template <bool kLenient>
OPTICAP_AVX2_INLINE int UsualSamples(const EightFloatSamples& eight) {
  const __m256i exponent_mask = _mm256_set1_epi32(0x7F800000);
  __m256i odd[4];  // all ones in the lanes that are rare or not finite
  for (int k = 0; k < 4; ++k) {
    odd[k] = _mm256_or_si256(
        eight.rare[k],
        _mm256_cmpeq_epi32(_mm256_and_si256(eight.words[k], exponent_mask), exponent_mask));
  }
  __m256i usual = _mm256_and_si256(
      _mm256_cmpeq_epi32(PerSampleBytes(odd), _mm256_setzero_si256()),
      _mm256_castps_si256(eight.usual_word4));
  if constexpr (kLenient) usual = _mm256_andnot_si256(ZeroPoints(eight), usual);
  // Lanes in sample order: 0 4 1 5 2 6 3 7.
  const __m256i sample_order = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
  return _mm256_movemask_ps(
      _mm256_castsi256_ps(_mm256_permutevar8x32_epi32(usual, sample_order)));
}

// The 32 bytes from each usual sample's start: x y z word4, the residual,
// valid and camera mask bytes (and zero padding) as one 32-bit lane, and 8
// bytes that the next sample's own bytes overwrite. The residual is computed as
// (word4 & 0xFF) * residual_scale in float: the exact product (8 by 24
// bits) rounded once, as the table holds it when no product exceeds
// float's range.
OPTICAP_AVX2_INLINE void UsualSampleBytes(const EightFloatSamples& eight, __m256 residual_scale,
                                          __m256i (&bytes)[8]) {
  const __m256i residual = _mm256_castps_si256(_mm256_mul_ps(
      _mm256_cvtepi32_ps(_mm256_and_si256(eight.word4_bits, _mm256_set1_epi32(0xFF))),
      residual_scale));
  // valid = 1 in the low byte, the camera mask in the next (word4_bits <=
  // 0x7FFF, so mask < 0x80 and the padding bytes stay 0).
  const __m256i valid_mask = _mm256_or_si256(
      _mm256_set1_epi32(1),
      _mm256_and_si256(eight.word4_bits, _mm256_set1_epi32(0x7F00)));
  // Per 128-bit half, as lanes 0..3 hold samples 0, 2, 4, 6 (low half)
  // and 1, 3, 5, 7 (high half).
  const __m256i tail_0 = _mm256_unpacklo_epi32(residual, valid_mask);  // samples 0 2 | 1 3
  const __m256i tail_1 = _mm256_unpackhi_epi32(residual, valid_mask);  // samples 4 6 | 5 7
  const __m256i tails[4] = {tail_0,                                     // 0 | 1
                            _mm256_unpackhi_epi64(tail_0, tail_0),      // 2 | 3
                            tail_1,                                     // 4 | 5
                            _mm256_unpackhi_epi64(tail_1, tail_1)};     // 6 | 7
  for (int k = 0; k < 4; ++k) {
    bytes[2 * k] = _mm256_permute2x128_si256(eight.words[k], tails[k], 0x20);
    bytes[2 * k + 1] = _mm256_permute2x128_si256(eight.words[k], tails[k], 0x31);
  }
}

// Stores a usual sample's 32 bytes (UsualSampleBytes) at `sample`; with
// `next_written` false (the sample after it is not decoded later) only its
// own 24.
OPTICAP_AVX2_INLINE void StoreUsualSample(__m256i bytes, bool next_written, C3dPointSample& sample) {
  auto* to = reinterpret_cast<std::uint8_t*>(&sample);
  if (next_written) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(to), bytes);
  } else {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(to), _mm256_castsi256_si128(bytes));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(to + 16), _mm256_extracti128_si256(bytes, 1));
  }
}

// Decodes eight samples loaded from `group_bytes`, which hold the same
// bytes as `bytes` (where `decode_one`, which decodes any one sample the
// scalar way, reads them), except samples [0, first): those are decoded
// already, and are only stored again, unchanged, when all eight are usual.
// `in_group` (1..8) samples exist. `next_written`: the sample after these
// is decoded later.
template <class Words, bool kLenient, class DecodeOne>
OPTICAP_AVX2_INLINE void DecodeEightFloatSamples(const std::uint8_t* group_bytes,
                                                 const std::uint8_t* bytes, int first,
                                                 int in_group, bool next_written,
                                                 __m256 residual_scale,
                                                 const DecodeOne& decode_one,
                                                 C3dPointSample* out) {
  EightFloatSamples eight;
  LoadEightFloatSamples<Words>(group_bytes, eight);
  __m256i sample_bytes[8];
  if (in_group == 8 && AllUsual<kLenient>(eight)) {
    UsualSampleBytes(eight, residual_scale, sample_bytes);
    for (int i = 0; i < 7; ++i) StoreUsualSample(sample_bytes[i], true, out[i]);
    StoreUsualSample(sample_bytes[7], next_written, out[7]);
    return;
  }
  const int usual = UsualSamples<kLenient>(eight);
  if (usual != 0) UsualSampleBytes(eight, residual_scale, sample_bytes);
  const int last = in_group - 1;
  for (int i = first; i <= last; ++i) {
    if ((usual >> i) & 1) {
      StoreUsualSample(sample_bytes[i], i < last || next_written, out[i]);
    } else {
      out[i] = decode_one(bytes + 16 * i);
    }
  }
}

// Decodes `count` samples; `decode_one(bytes)` decodes any one sample (the
// scalar way). Nothing is read past `count` samples: when count is no
// multiple of 8, the last group is the last eight samples (overlapping the
// group before), or, for fewer than eight in all, a zeroed copy.
template <class Words, bool kLenient, class DecodeOne>
OPTICAP_AVX2 void DecodeFloatSamplesAvx2(const std::uint8_t* bytes, std::size_t count,
                                         C3dPointSample* points, float residual_scale,
                                         const DecodeOne& decode_one) {
  const __m256 scale = _mm256_set1_ps(residual_scale);
  std::size_t p = 0;
  for (; p + 8 <= count; p += 8) {
    DecodeEightFloatSamples<Words, kLenient>(bytes + 16 * p, bytes + 16 * p, 0, 8, p + 8 < count,
                                             scale, decode_one, points + p);
  }
  if (p == count) return;
  if (count >= 8) {
    const std::size_t group = count - 8;
    DecodeEightFloatSamples<Words, kLenient>(bytes + 16 * group, bytes + 16 * group,
                                             static_cast<int>(p - group), 8, false, scale,
                                             decode_one, points + group);
  } else {
    alignas(32) std::uint8_t copy[128] = {};
    std::memcpy(copy, bytes, 16 * count);
    DecodeEightFloatSamples<Words, kLenient>(copy, bytes, 0, static_cast<int>(count), false,
                                             scale, decode_one, points);
  }
}
#endif  // OPTICAP_C3D_AVX2

}  // namespace

C3dFrameDecoder::C3dFrameDecoder(const C3dFrameLayout& layout, C3dProcessor processor,
                                 const C3dReadOptions& options, C3dDecodeKernel kernel)
    : processor_(processor),
      storage_(layout.storage),
      lenient_(options.lenient_missing),
      scale_(layout.point_scale),
      residual_scale_(std::fabs(layout.point_scale)),
      residual_by_multiply_(255.0 * static_cast<double>(residual_scale_) <=
                            std::numeric_limits<float>::max()),
      integer_may_overflow_(32768.0 * static_cast<double>(residual_scale_) >
                            std::numeric_limits<float>::max()),
      point_count_(static_cast<std::size_t>(layout.point_count)),
      channel_count_(static_cast<std::size_t>(layout.analog_channel_count)),
      samples_per_frame_(static_cast<std::size_t>(layout.analog_samples_per_frame)),
      analog_values_(channel_count_ * samples_per_frame_),
      frame_bytes_(static_cast<std::size_t>(layout.FrameBytes())),
      point_bytes_(4 * point_count_ * static_cast<std::size_t>(layout.WordBytes())),
      analog_offset_(layout.analog_offset),
      analog_scale_(layout.analog_scale),
      analog_gen_scale_(layout.analog_gen_scale),
      analog_unsigned_(layout.analog_unsigned) {
#if OPTICAP_C3D_AVX2
  if (kernel == C3dDecodeKernel::kFastest) {
    __builtin_cpu_init();
    avx2_ = __builtin_cpu_supports("avx2") != 0;
  }
#else
  static_cast<void>(kernel);
#endif
  for (int low_byte = 0; low_byte < 256; ++low_byte) {
    residual_by_low_byte_[static_cast<std::size_t>(low_byte)] =
        ToFloat(low_byte * static_cast<double>(residual_scale_));
  }
  analog_offset_.resize(channel_count_, 0.0);
  analog_scale_.resize(channel_count_, 1.0);
}

template <class Words, bool kMayOverflow>
void C3dFrameDecoder::DecodeIntegerPoints(const std::uint8_t* bytes, std::size_t count,
                                          C3dPointSample* points, C3dWord4Tally& tally) const {
  const double scale = scale_;
  const bool lenient = lenient_;
  const float* residuals = residual_by_low_byte_.data();
  // int16 * scale as float: ToFloat, or a plain conversion when no product
  // can exceed float's range.
  const auto coordinate = [scale](std::int16_t value) {
    if constexpr (kMayOverflow) {
      return ToFloat(value * scale);
    } else {
      return static_cast<float>(value * scale);
    }
  };
  std::uint64_t lenient_missing = 0;
  for (std::size_t p = 0; p < count; ++p, bytes += 8) {
    const auto x = static_cast<std::int16_t>(Words::U16(bytes));
    const auto y = static_cast<std::int16_t>(Words::U16(bytes + 2));
    const auto z = static_cast<std::int16_t>(Words::U16(bytes + 4));
    const auto word4 = static_cast<std::int16_t>(Words::U16(bytes + 6));
    C3dPointSample sample;
    sample.x = coordinate(x);
    sample.y = coordinate(y);
    sample.z = coordinate(z);
    sample.word4 = word4;
    if (word4 >= 0) {
      if (lenient && x == 0 && y == 0 && z == 0) {
        ++lenient_missing;
      } else {
        sample.valid = true;
        sample.residual = residuals[word4 & 0xFF];
        sample.camera_mask = static_cast<std::uint8_t>(word4 >> 8);  // word4 <= 0x7FFF
      }
    }
    points[p] = sample;
  }
  tally.lenient_missing += lenient_missing;
}

C3dPointSample C3dFrameDecoder::DecodeFloatPoint(float x, float y, float z, float word4,
                                                 C3dWord4Tally& tally) const {
  C3dPointSample sample;
  sample.x = x;
  sample.y = y;
  sample.z = z;
  sample.word4 = word4;
  if (!(word4 >= 0.0f && IsFiniteFloat(x) && IsFiniteFloat(y) && IsFiniteFloat(z))) {
    return sample;
  }
  // Only the low 16 bits of trunc(word4) matter for the -1-as-65535.0 test;
  // residual and mask need an integer 0..65535.
  bool integral = false;
  std::uint32_t low16 = 0;
  if (word4 <= 65535.0f) {
    const auto truncated = static_cast<std::uint32_t>(word4);
    integral = static_cast<float>(truncated) == word4;
    low16 = truncated;
  } else if (IsFiniteFloat(word4)) {
    low16 = Low16Bits(word4);
  }
  const bool minus_one_as_unsigned = low16 >= 0x8000;
  if (minus_one_as_unsigned) ++tally.unsigned_minus_one;
  if (lenient_ && (minus_one_as_unsigned || (x == 0.0f && y == 0.0f && z == 0.0f))) {
    ++tally.lenient_missing;
    return sample;
  }
  sample.valid = true;
  if (integral) {
    sample.residual = residual_by_low_byte_[low16 & 0xFF];
    sample.camera_mask = static_cast<std::uint8_t>((low16 >> 8) & 0x7F);
  } else {
    ++tally.not_integral;
  }
  return sample;
}

template <class Words, bool kLenient>
void C3dFrameDecoder::DecodeFloatPoints(const std::uint8_t* bytes, std::size_t count,
                                        C3dPointSample* points, C3dWord4Tally& tally) const {
  std::size_t p = 0;
#if OPTICAP_C3D_AVX2
  if (avx2_ && residual_by_multiply_) {
    auto decode_one = [&](const std::uint8_t* word) {
      return DecodeFloatPoint(Words::F32(word), Words::F32(word + 4), Words::F32(word + 8),
                              Words::F32(word + 12), tally);
    };
    DecodeFloatSamplesAvx2<Words, kLenient>(bytes, count, points, residual_scale_, decode_one);
    return;
  }
#endif
  const float* residuals = residual_by_low_byte_.data();
  for (; p < count; ++p, bytes += 16) {
    const float x = Words::F32(bytes);
    const float y = Words::F32(bytes + 4);
    const float z = Words::F32(bytes + 8);
    const float word4 = Words::F32(bytes + 12);
    if (!DecodeUsualFloatPoint<kLenient>(x, y, z, word4, residuals, points[p])) {
      points[p] = DecodeFloatPoint(x, y, z, word4, tally);
    }
  }
}

template <class Words, C3dStorage kStorage>
void C3dFrameDecoder::DecodeAnalog(const std::uint8_t* bytes, float* analog) const {
  const double gen_scale = analog_gen_scale_;
  const double* offset = analog_offset_.data();
  const double* scale = analog_scale_.data();
  const bool analog_unsigned = analog_unsigned_;
  for (std::size_t s = 0; s < samples_per_frame_; ++s) {
    for (std::size_t c = 0; c < channel_count_; ++c) {
      double raw;
      if constexpr (kStorage == C3dStorage::kInteger) {
        const std::uint16_t word = Words::U16(bytes);
        raw = analog_unsigned ? static_cast<double>(word)
                              : static_cast<double>(static_cast<std::int16_t>(word));
        bytes += 2;
      } else {
        raw = Words::F32(bytes);
        bytes += 4;
      }
      *analog++ = ToFloat((raw - offset[c]) * scale[c] * gen_scale);
    }
  }
}

template <class Words, C3dStorage kStorage>
void C3dFrameDecoder::DecodeFrames(const std::uint8_t* bytes, std::size_t frame_count,
                                   C3dPointSample* points, float* analog,
                                   C3dWord4Tally& tally) const {
  auto decode_points = [&](const std::uint8_t* from, std::size_t count, C3dPointSample* to) {
    if constexpr (kStorage == C3dStorage::kInteger) {
      if (integer_may_overflow_) {
        DecodeIntegerPoints<Words, true>(from, count, to, tally);
      } else {
        DecodeIntegerPoints<Words, false>(from, count, to, tally);
      }
    } else if (lenient_) {
      DecodeFloatPoints<Words, true>(from, count, to, tally);
    } else {
      DecodeFloatPoints<Words, false>(from, count, to, tally);
    }
  };
  if (analog_values_ == 0) {
    // Frames of points only: one run of samples.
    decode_points(bytes, frame_count * point_count_, points);
    return;
  }
  for (std::size_t f = 0; f < frame_count; ++f) {
    decode_points(bytes, point_count_, points);
    DecodeAnalog<Words, kStorage>(bytes + point_bytes_, analog);
    bytes += frame_bytes_;
    points += point_count_;
    analog += analog_values_;
  }
}

void C3dFrameDecoder::Decode(std::span<const std::uint8_t> frames,
                             std::span<C3dPointSample> points, std::span<float> analog,
                             C3dWord4Tally* tally) const {
  if (frame_bytes_ == 0) return;
  const std::size_t frame_count = frames.size() / frame_bytes_;
  if (frames.size() % frame_bytes_ != 0 || points.size() != frame_count * point_count_ ||
      analog.size() != frame_count * analog_values_) {
    throw std::logic_error("C3dFrameDecoder::Decode: span sizes do not match the frame layout");
  }
  C3dWord4Tally counts;
  const std::uint8_t* bytes = frames.data();
  C3dPointSample* out = points.data();
  float* values = analog.data();
  const bool integer = storage_ == C3dStorage::kInteger;
  switch (processor_) {
    case C3dProcessor::kDec:
      if (integer) {
        DecodeFrames<C3dDecWords, C3dStorage::kInteger>(bytes, frame_count, out, values, counts);
      } else {
        DecodeFrames<C3dDecWords, C3dStorage::kFloat>(bytes, frame_count, out, values, counts);
      }
      break;
    case C3dProcessor::kSgiMips:
      if (integer) {
        DecodeFrames<C3dSgiWords, C3dStorage::kInteger>(bytes, frame_count, out, values, counts);
      } else {
        DecodeFrames<C3dSgiWords, C3dStorage::kFloat>(bytes, frame_count, out, values, counts);
      }
      break;
    case C3dProcessor::kIntel:
      if (integer) {
        DecodeFrames<C3dIntelWords, C3dStorage::kInteger>(bytes, frame_count, out, values, counts);
      } else {
        DecodeFrames<C3dIntelWords, C3dStorage::kFloat>(bytes, frame_count, out, values, counts);
      }
      break;
  }
  if (tally != nullptr) {
    tally->unsigned_minus_one += counts.unsigned_minus_one;
    tally->not_integral += counts.not_integral;
    tally->lenient_missing += counts.lenient_missing;
  }
}

}  // namespace opticap::io::internal
