#pragma once
// Builds small C3D files byte by byte for the reader's tests. Its encoders
// are written from the C3D layout independently of the reader's decoders
// (floats are encoded to VAX by bit arithmetic, the reader decodes them
// arithmetically), so a test compares two separate implementations.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "opticap/io/c3d_file.h"

namespace opticap::io::testing {

// prefix followed by the decimal number ("M" 12 -> "M12").
std::string Numbered(std::string_view prefix, int number);

// Bytes of one number in a processor's format.
std::vector<std::uint8_t> EncodeInt16(C3dProcessor processor, std::int16_t value);
std::vector<std::uint8_t> EncodeFloat(C3dProcessor processor, float value);

struct C3dTestParameter {
  int group_id = 1;
  std::string name;
  int type = 2;  // -1 char, 1 byte, 2 int16, 4 float (others to test rejection)
  std::vector<int> dimensions;
  std::vector<double> numbers;  // numeric types
  std::string chars;            // char type: all bytes
  bool locked = false;
  std::string description;
};

struct C3dTestGroup {
  int id = 1;
  std::string name;
  std::string description;
  bool locked = false;
};

class C3dTestFileBuilder {
 public:
  explicit C3dTestFileBuilder(C3dProcessor processor) : processor_(processor) {}

  C3dProcessor processor() const { return processor_; }

  // Header words (see c3d_header.h for their places).
  int parameter_block = 2;
  int point_count = 0;
  int analog_words_per_frame = 0;
  int first_frame = 1;
  int last_frame = 0;
  float scale_factor = -1.0f;
  int data_start_block = 0;  // 0: the block after the parameter section
  int analog_samples_per_frame = 0;
  float frame_rate_hz = 100.0f;
  std::vector<C3dEvent> header_events;

  // Parameter section.
  int processor_byte = -1;        // -1: the processor's own code
  int declared_block_count = -1;  // -1: the blocks the records fill
  bool terminate_with_zero_offset = true;  // last record's offset 0; else a 0-length name ends
  int last_record_offset = 0;              // when not 0: the last record's offset, as is
  int extra_parameter_blocks = 0;          // blank blocks after the records

  void AddGroup(C3dTestGroup group) { records_.push_back({true, std::move(group), {}}); }
  void AddParameter(C3dTestParameter parameter) {
    records_.push_back({false, {}, std::move(parameter)});
  }
  // Shorthands for common parameters.
  void AddInt16(int group_id, const std::string& name, std::vector<double> values,
                std::vector<int> dimensions = {});
  void AddFloat(int group_id, const std::string& name, std::vector<double> values,
                std::vector<int> dimensions = {});
  void AddStrings(int group_id, const std::string& name, const std::vector<std::string>& strings,
                  int length);
  // Header words 3 (analog words per frame) and 10 (samples per channel and
  // frame), and the ANALOG group (id 2) holding USED when given.
  void AddAnalogGroup(int words_per_frame, int samples_per_frame, std::optional<int> used);

  // Data block words, appended in order.
  void DataInt16(std::int16_t value);
  void DataFloat(float value);
  void DataBytes(const std::vector<std::uint8_t>& bytes) {
    data_.insert(data_.end(), bytes.begin(), bytes.end());
  }

  std::vector<std::uint8_t> Build() const;

  // Byte offset of the parameter section and of the data in the last Build().
  std::size_t parameter_start() const { return static_cast<std::size_t>(parameter_block - 1) * 512; }

 private:
  struct Record {
    bool is_group = false;
    C3dTestGroup group;
    C3dTestParameter parameter;
  };
  std::vector<std::uint8_t> EncodeRecord(const Record& record, bool last) const;

  C3dProcessor processor_;
  std::vector<Record> records_;
  std::vector<std::uint8_t> data_;
};

// A file's header point count, last frame and scale factor, and its POINT
// group (id 1) holding USED (when given), SCALE (the header's scale) and
// RATE, in that order; no data.
C3dTestFileBuilder MakePointFile(C3dProcessor processor, int points, int frames, float scale, double rate,
                                 std::optional<int> used = std::nullopt);
// The same with a POINT group holding only RATE; the header scale stays -1.
C3dTestFileBuilder MakePointFileWithoutScale(C3dProcessor processor, int points, int frames, double rate);

// A small, valid file: `points` points, `frames` frames, 2 analog channels x
// 2 samples per frame, the given storage; coordinates follow a fixed pattern
// (see the .cc) that ExpectedX/Y/Z give back.
C3dTestFileBuilder MakeSmallFile(C3dProcessor processor, C3dStorage storage, int points = 3,
                                 int frames = 4);
double SmallFileCoordinate(int frame, int point, int axis);  // as stored for float files
std::int16_t SmallFileWord4(int frame, int point);
double SmallFileAnalogRaw(int frame, int sample, int channel);
inline constexpr float kSmallFileIntegerScale = 0.25f;

}  // namespace opticap::io::testing
