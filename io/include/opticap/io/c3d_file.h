#pragma once
// The content of a C3D file as the file states it: header, every parameter,
// point and analog samples, events. Values keep the file's own units
// (POINT:UNITS); conversion to opticap's metres happens in
// c3d_trajectories.h. The layout of the format is documented in
// docs/formats.md.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace opticap::io {

// Byte order and float format of a file, from the parameter section's
// processor byte (83 + n).
enum class C3dProcessor : std::uint8_t { kIntel = 84, kDec = 85, kSgiMips = 86 };

// Point/analog sample storage: int16 scaled by POINT:SCALE, or float32
// (POINT:SCALE < 0).
enum class C3dStorage { kInteger, kFloat };

// Parameter data types as coded in the file.
enum class C3dParameterType : std::int8_t { kChar = -1, kByte = 1, kInt16 = 2, kFloat = 4 };

std::string_view ToString(C3dProcessor processor);
std::string_view ToString(C3dStorage storage);
std::string_view ToString(C3dParameterType type);

// One parameter. `dimensions` is as stored (first dimension varies fastest;
// empty for a scalar). Numeric values are held as doubles whatever their
// stored type (bytes are read unsigned, as the spec's examples use them);
// characters as raw bytes.
struct C3dParameter {
  std::string name;  // upper case (C3D names are case-insensitive)
  std::string description;
  bool locked = false;  // stored with a negative name length
  C3dParameterType type = C3dParameterType::kInt16;
  std::vector<int> dimensions;  // each 0..255 as stored
  std::vector<double> numbers;  // numeric types, all elements in file order
  std::string chars;            // kChar: all bytes in file order

  // A numeric parameter (kByte, kInt16 or kFloat) holding `values` with
  // the given dimensions (empty for a scalar).
  static C3dParameter Numeric(std::string name, C3dParameterType type, std::vector<double> values,
                              std::vector<int> dimensions, std::string description);
  // A kChar parameter holding one string (dimensions {text.size()}).
  static C3dParameter Text(std::string name, std::string text, std::string description);

  std::size_t ElementCount() const;
  // kChar with 2 or more dimensions: one string per column of the first
  // dimension, trailing blanks and NULs removed (none when the first
  // dimension is 0). kChar with 0 or 1 dimension: the single string.
  std::vector<std::string> Strings() const;
  std::string String() const;  // first of Strings(), or empty
  // First numeric value; std::nullopt for an empty or char parameter.
  std::optional<double> Number() const;
};

struct C3dGroup {
  int id = 0;  // positive group id as stored
  std::string name;  // upper case
  std::string description;
  bool locked = false;
  std::vector<C3dParameter> parameters;  // file order

  const C3dParameter* Find(std::string_view parameter_name) const;  // case-insensitive
};

// One event: from the EVENT group (LABELS, TIMES as minutes and seconds,
// CONTEXTS, SUBJECTS, DESCRIPTIONS) or from the header's event table
// (4-character label, time, display flag).
struct C3dEvent {
  std::string label;
  double time_s = 0.0;
  bool displayed = true;
  std::string context;      // EVENT:CONTEXTS ("Left", "Right", ...); empty for header events
  std::string subject;      // EVENT:SUBJECTS; empty for header events
  std::string description;  // EVENT:DESCRIPTIONS; empty for header events
};

// The 512-byte header block, decoded.
struct C3dHeader {
  int parameter_block = 2;             // the file's first byte (1-based block)
  int point_count = 0;                 // word 2
  int analog_words_per_frame = 0;      // word 3: analog samples per point frame, all channels
  int first_frame = 1;                 // word 4 (1-based by the spec; 0 in some files)
  int last_frame = 0;                  // word 5
  int max_interpolation_gap = 0;       // word 6
  float scale_factor = -1.0f;          // words 7-8
  int data_start_block = 0;            // word 9 (1-based block)
  int analog_samples_per_frame = 0;    // word 10: per channel, per point frame
  float frame_rate_hz = 0.0f;          // words 11-12
  bool has_label_range_section = false;// word 148 == 0x3039
  int label_range_block = 0;           // word 149
  bool events_use_4char_labels = false;// word 150 == 0x3039
  std::vector<C3dEvent> header_events; // count in word 151, then words 153-234 (at most 18)
};

// One point sample as stored. `word4` is the fourth value exactly as stored:
// negative means the sample is invalid; otherwise its low byte times
// |POINT:SCALE| is the residual and bits 8-14 the camera mask.
// x, y, z are kept as stored also for invalid samples.
struct C3dPointSample {
  float x = 0.0f, y = 0.0f, z = 0.0f;  // POINT:UNITS, already multiplied by POINT:SCALE for int16 files
  float word4 = -1.0f;
  // POINT:UNITS; -1 when invalid, and also for a valid sample of a float
  // file whose word4 is not an integer in -32768..65535 (residual unknown).
  float residual = -1.0f;
  bool valid = false;        // word4 >= 0 and x, y, z finite (C3dReadOptions::lenient_missing adds more)
  std::uint8_t camera_mask = 0;  // 0 when invalid or unknown
  // Members ordered so that a sample packs into 24 bytes: the reader writes
  // one per point per frame, and their memory traffic bounds its speed.
};
static_assert(sizeof(C3dPointSample) == 24);

// Frames × points, frames outer. Analog: frames × samples_per_frame × channels,
// already converted to physical values with ANALOG:OFFSET, SCALE, GEN_SCALE.
struct C3dData {
  int frame_count = 0;
  int point_count = 0;
  int analog_channel_count = 0;
  int analog_samples_per_frame = 0;
  std::vector<C3dPointSample> points;
  std::vector<float> analog;

  const C3dPointSample& Point(int frame, int point) const {
    return points[static_cast<std::size_t>(frame) * point_count + point];
  }
};

// What a reader decided about a file that the file does not state plainly:
// each recovery from a known defect, in words a user understands (one line,
// no file name: the caller knows which file it read).
struct C3dWarning {
  std::string message;
};

struct C3dFile {
  C3dProcessor processor = C3dProcessor::kIntel;
  C3dStorage storage = C3dStorage::kFloat;
  C3dHeader header;
  int parameter_block_count = 0;  // as declared by the parameter section's first bytes
  std::vector<C3dGroup> groups;  // file order
  C3dData data;
  std::vector<C3dEvent> events;  // EVENT group, else header events
  std::vector<C3dWarning> warnings;

  const C3dGroup* FindGroup(std::string_view group_name) const;  // case-insensitive
  const C3dParameter* Find(std::string_view group_name, std::string_view parameter_name) const;

  // Derived, in the way the better readers derive them (see docs/formats.md):
  int FirstFrame() const;                  // TRIAL:ACTUAL_START_FIELD when present, else header
  double PointRateHz() const;              // POINT:RATE when finite and > 0, else header
  double AnalogRateHz() const;             // ANALOG:RATE when finite and > 0, else point rate × samples per frame
  std::string PointUnits() const;          // POINT:UNITS, default "mm" when missing or blank
  // POINT:LABELS, LABELS2, ... concatenated and cut to the point count; a
  // missing or blank label becomes "" (callers decide what to call it).
  std::vector<std::string> PointLabels() const;
  std::vector<std::string> PointDescriptions() const;
  // The strings of NAME, NAME2, NAME3, ... of one group, concatenated, then
  // cut or padded with "" to `count` (how LABELS beyond 255 entries are kept).
  std::vector<std::string> ParameterFamilyStrings(std::string_view group_name, std::string_view name,
                                                  int count) const;  // DESCRIPTIONS, DESCRIPTIONS2, ... likewise
  std::vector<std::string> AnalogLabels() const;       // ANALOG:LABELS, LABELS2, ... cut to the channel count
};

}  // namespace opticap::io
