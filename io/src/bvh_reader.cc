#include "opticap/io/bvh_reader.h"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <unordered_map>
#include <vector>

#include "opticap/core/error.h"

namespace opticap::io {
namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }
bool IsLineBreak(char c) { return c == '\n' || c == '\r'; }
bool IsSpace(char c) { return IsBlank(c) || IsLineBreak(c); }

char Lower(char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); }

bool KeywordEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (Lower(a[i]) != Lower(b[i])) return false;
  }
  return true;
}

// Shows a piece of the input inside a one-line message: control characters
// escaped, long text cut.
std::string Quote(std::string_view text) {
  constexpr std::size_t kMaxShown = 40;
  std::string quoted = "'";
  for (std::size_t i = 0; i < text.size() && i < kMaxShown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7f) {
      constexpr char kHex[] = "0123456789abcdef";
      quoted += "\\x";
      quoted.push_back(kHex[c >> 4]);
      quoted.push_back(kHex[c & 0xf]);
    } else {
      quoted.push_back(static_cast<char>(c));
    }
  }
  if (text.size() > kMaxShown) quoted += "...";
  quoted += "'";
  return quoted;
}

// Walks the text token by token (runs of non-blank characters), counting
// lines. "\r\n", "\n" and a lone "\r" each end a line.
class Scanner {
 public:
  explicit Scanner(std::string_view text) : text_(text) {}

  // The next token, or an empty view at the end of the text. line() is then
  // the token's line (or the last line at the end).
  std::string_view Next() {
    SkipSpace();
    const std::size_t start = position_;
    while (position_ < text_.size() && !IsSpace(text_[position_])) ++position_;
    token_line_ = line_;
    return text_.substr(start, position_ - start);
  }

  // The rest of the current line after the last token, without the line
  // break; the scanner moves to the line break.
  std::string_view RestOfLine() {
    const std::size_t start = position_;
    while (position_ < text_.size() && !IsLineBreak(text_[position_])) ++position_;
    return text_.substr(start, position_ - start);
  }

  // The next line holding something other than blanks, without its line
  // break; the scanner moves past it. Empty at the end of the text.
  std::string_view NextNonBlankLine() {
    SkipSpace();
    token_line_ = line_;
    return RestOfLine();
  }

  int line() const { return token_line_; }
  std::size_t RemainingBytes() const { return text_.size() - position_; }

  // Line breaks left in the text.
  std::size_t RemainingLineBreaks() const {
    std::size_t count = 0;
    for (std::size_t i = position_; i < text_.size(); ++i) {
      if (text_[i] == '\n' || (text_[i] == '\r' && (i + 1 == text_.size() || text_[i + 1] != '\n'))) ++count;
    }
    return count;
  }

 private:
  void SkipSpace() {
    while (position_ < text_.size() && IsSpace(text_[position_])) {
      const char c = text_[position_++];
      if (c == '\n' || (c == '\r' && (position_ == text_.size() || text_[position_] != '\n'))) ++line_;
    }
  }

  std::string_view text_;
  std::size_t position_ = 0;
  int line_ = 1;
  int token_line_ = 1;
};

std::string_view Trim(std::string_view text) {
  while (!text.empty() && IsSpace(text.front())) text.remove_prefix(1);
  while (!text.empty() && IsSpace(text.back())) text.remove_suffix(1);
  return text;
}

// Parses the whole token as a double; std::nullopt when it is not one or
// lies outside a double's range.
std::optional<double> ParseDouble(std::string_view token) {
  if (token.size() > 1 && token.front() == '+' && token[1] != '-' && token[1] != '+') token.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

// Parses the whole token as a non-negative integer no larger than `max`.
std::optional<std::int64_t> ParseCount(std::string_view token, std::int64_t max) {
  if (token.size() > 1 && token.front() == '+') token.remove_prefix(1);
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size() || value < 0 || value > max) return std::nullopt;
  return value;
}

// A joint whose block is open while the hierarchy is parsed.
struct OpenBlock {
  int joint = 0;
  int open_line = 0;
  bool has_offset = false;
  bool has_channels = false;
};

class BvhParser {
 public:
  BvhParser(std::string_view text, const std::filesystem::path& path) : scanner_(text), path_(path) {}

  BvhFile Parse() {
    ParseHierarchy();
    ParseMotionHeader();
    ParseFrames();
    return std::move(file_);
  }

 private:
  [[noreturn]] void Fail(int line, const std::string& problem) const {
    throw core::FileError(path_, "line " + std::to_string(line) + ": " + problem);
  }

  std::string JointLabel(int joint) const {
    const BvhJoint& j = file_.joints[joint];
    return j.end_site ? "End Site of " + Quote(file_.joints[j.parent].name) : "joint " + Quote(j.name);
  }

  void ParseHierarchy() {
    std::string_view token = scanner_.Next();
    if (token.empty()) Fail(scanner_.line(), "empty file, expected HIERARCHY");
    if (!KeywordEquals(token, "HIERARCHY")) Fail(scanner_.line(), "expected HIERARCHY, found " + Quote(token));
    while (true) {
      token = scanner_.Next();
      if (KeywordEquals(token, "ROOT")) {
        ParseRoot();
      } else if (KeywordEquals(token, "MOTION")) {
        if (file_.joints.empty()) Fail(scanner_.line(), "MOTION before any ROOT");
        const std::string_view rest = Trim(scanner_.RestOfLine());
        if (!rest.empty()) Fail(scanner_.line(), "unexpected " + Quote(rest) + " after MOTION");
        return;
      } else if (token.empty()) {
        Fail(scanner_.line(), file_.joints.empty() ? "file ends before any ROOT" : "file ends before MOTION");
      } else {
        Fail(scanner_.line(), "expected ROOT or MOTION, found " + Quote(token));
      }
    }
  }

  // Reads the name on the line of a ROOT/JOINT keyword; returns whether the
  // line also opened the block with "{".
  bool ReadName(std::string_view keyword, std::string& name) {
    const int line = scanner_.line();
    std::string_view rest = Trim(scanner_.RestOfLine());
    bool opened = false;
    if (!rest.empty() && rest.back() == '{' && (rest.size() == 1 || IsBlank(rest[rest.size() - 2]))) {
      opened = true;
      rest = Trim(rest.substr(0, rest.size() - 1));
    }
    name.clear();
    for (const char c : rest) {
      if (IsBlank(c)) {
        if (!name.empty() && name.back() != ' ') name.push_back(' ');
      } else {
        name.push_back(c);
      }
    }
    if (name.empty()) Fail(line, std::string(keyword) + " without a name");
    return opened;
  }

  void ExpectOpeningBrace(bool already_opened, const std::string& what) {
    if (already_opened) return;
    const std::string_view token = scanner_.Next();
    if (token != "{") {
      Fail(scanner_.line(), "expected '{' after " + what + ", found " + (token.empty() ? "end of file" : Quote(token)));
    }
  }

  int AddJoint(BvhJoint joint) {
    const auto [it, inserted] = first_line_of_name_.emplace(joint.name, joint.line);
    if (!inserted) {
      Fail(joint.line, "joint name " + Quote(joint.name) + " used twice (first on line " + std::to_string(it->second) + ")");
    }
    file_.joints.push_back(std::move(joint));
    return static_cast<int>(file_.joints.size()) - 1;
  }

  void Push(int joint, int line) {
    if (static_cast<int>(stack_.size()) >= kMaxBvhNestingDepth) {
      Fail(line, "joints nested deeper than " + std::to_string(kMaxBvhNestingDepth) + " levels");
    }
    stack_.push_back(OpenBlock{joint, line});
  }

  void ParseRoot() {
    BvhJoint root;
    root.line = scanner_.line();
    const bool opened = ReadName("ROOT", root.name);
    ExpectOpeningBrace(opened, "ROOT " + Quote(root.name));
    const int line = root.line;
    Push(AddJoint(std::move(root)), line);
    ParseBlocks();
  }

  // Parses until the block of the ROOT on top of the stack closes. Iterative:
  // nesting lives in stack_, not on the call stack.
  void ParseBlocks() {
    while (!stack_.empty()) {
      OpenBlock& block = stack_.back();
      const bool end_site = file_.joints[block.joint].end_site;
      const std::string_view token = scanner_.Next();
      const int line = scanner_.line();
      if (KeywordEquals(token, "OFFSET")) {
        if (block.has_offset) Fail(line, "second OFFSET in " + JointLabel(block.joint));
        ReadOffset(block.joint);
        block.has_offset = true;
      } else if (KeywordEquals(token, "CHANNELS")) {
        if (end_site) Fail(line, "CHANNELS in an End Site");
        if (block.has_channels) Fail(line, "second CHANNELS line in " + JointLabel(block.joint));
        ReadChannels(block.joint);
        block.has_channels = true;
      } else if (KeywordEquals(token, "JOINT") || KeywordEquals(token, "End")) {
        if (end_site) Fail(line, "an End Site cannot have children");
        CheckHeader(block, line);
        const int parent = block.joint;  // `block` may dangle once the stack grows
        if (KeywordEquals(token, "JOINT")) {
          OpenJoint(parent, line);
        } else {
          OpenEndSite(parent, line);
        }
      } else if (token == "}") {
        CheckHeader(block, line);
        stack_.pop_back();
      } else if (token.empty() || KeywordEquals(token, "ROOT") || KeywordEquals(token, "MOTION")) {
        Fail(line, "missing '}' of " + JointLabel(block.joint) + " (opened on line " + std::to_string(block.open_line) +
                       "), found " + (token.empty() ? std::string("end of file") : Quote(token)));
      } else {
        Fail(line, "unexpected " + Quote(token) + " in " + JointLabel(block.joint));
      }
    }
  }

  // A block's OFFSET (and for a ROOT/JOINT its CHANNELS) must come before
  // its children and its closing brace.
  void CheckHeader(const OpenBlock& block, int line) const {
    if (!block.has_offset) Fail(line, JointLabel(block.joint) + " has no OFFSET");
    if (!file_.joints[block.joint].end_site && !block.has_channels) {
      Fail(line, JointLabel(block.joint) + " has no CHANNELS line");
    }
  }

  void OpenJoint(int parent, int line) {
    BvhJoint joint;
    joint.line = line;
    joint.parent = parent;
    const bool opened = ReadName("JOINT", joint.name);
    ExpectOpeningBrace(opened, "JOINT " + Quote(joint.name));
    Push(AddJoint(std::move(joint)), line);
  }

  void OpenEndSite(int parent, int line) {
    const std::string_view site = scanner_.Next();
    if (!KeywordEquals(site, "Site") || scanner_.line() != line) {
      Fail(line, "expected 'End Site', found 'End' followed by " + (site.empty() ? "end of file" : Quote(site)));
    }
    // Anything else on the line (some writers name End Sites) is ignored.
    const std::string_view rest = Trim(scanner_.RestOfLine());
    BvhJoint site_joint;
    site_joint.line = line;
    site_joint.parent = parent;
    site_joint.end_site = true;
    const int count = ++end_site_count_[parent];
    site_joint.name = file_.joints[parent].name + "/EndSite" + (count > 1 ? std::to_string(count) : "");
    ExpectOpeningBrace(rest == "{" || (rest.size() > 1 && rest.back() == '{' && IsBlank(rest[rest.size() - 2])),
                       "End Site");
    Push(AddJoint(std::move(site_joint)), line);
  }

  double ReadNumber(const std::string& what) {
    const std::string_view token = scanner_.Next();
    if (token.empty()) Fail(scanner_.line(), "file ends in " + what);
    const std::optional<double> value = ParseDouble(token);
    if (!value) Fail(scanner_.line(), Quote(token) + " in " + what + " is not a number");
    if (!std::isfinite(*value)) Fail(scanner_.line(), Quote(token) + " in " + what + " is not a finite number");
    return *value;
  }

  void ReadOffset(int joint) {
    const std::string what = "OFFSET of " + JointLabel(joint);
    Eigen::Vector3d offset;
    for (int i = 0; i < 3; ++i) offset[i] = ReadNumber(what);
    file_.joints[joint].offset = offset;
  }

  void ReadChannels(int joint) {
    const std::string_view count_token = scanner_.Next();
    const int line = scanner_.line();
    const std::optional<std::int64_t> count = ParseCount(count_token, std::numeric_limits<int>::max());
    if (!count) {
      Fail(line, "CHANNELS count " + (count_token.empty() ? std::string("missing") : Quote(count_token)) + " of " +
                     JointLabel(joint) + " is not a non-negative integer");
    }
    std::vector<BvhChannel>& channels = file_.joints[joint].channels;
    for (std::int64_t i = 0; i < *count; ++i) {
      const std::string_view token = scanner_.Next();
      const std::optional<BvhChannel> channel = ParseBvhChannel(token);
      if (!channel) {
        Fail(scanner_.line(), "CHANNELS of " + JointLabel(joint) + " declares " + std::to_string(*count) +
                                  " channels, but channel " + std::to_string(i + 1) + " is " +
                                  (token.empty() ? std::string("missing") : Quote(token) + ", not a channel name"));
      }
      channels.push_back(*channel);
    }
    if (static_cast<std::int64_t>(file_.channel_count) + *count > std::numeric_limits<int>::max()) {
      Fail(line, "too many channels");
    }
    file_.joints[joint].first_channel = file_.channel_count;
    file_.channel_count += static_cast<int>(*count);
  }

  // "Frames: N" and "Frame Time: t", each on a line of its own.
  void ParseMotionHeader() {
    std::string_view text = scanner_.NextNonBlankLine();
    int line = scanner_.line();
    if (text.empty()) Fail(line, "file ends before 'Frames:'");
    std::optional<std::string_view> value = AfterLabel(text, {"frames"});
    if (!value) Fail(line, "expected 'Frames:', found " + Quote(Trim(text)));
    const std::optional<std::int64_t> frames = ParseCount(*value, std::numeric_limits<int>::max());
    if (!frames) {
      Fail(line, "frame count " + (value->empty() ? std::string("missing") : Quote(*value)) +
                     " is not a non-negative integer (at most " + std::to_string(std::numeric_limits<int>::max()) + ")");
    }
    file_.frame_count = static_cast<int>(*frames);

    text = scanner_.NextNonBlankLine();
    line = scanner_.line();
    if (text.empty()) Fail(line, "file ends before 'Frame Time:'");
    value = AfterLabel(text, {"frame", "time"});
    if (!value) Fail(line, "expected 'Frame Time:', found " + Quote(Trim(text)));
    const std::optional<double> frame_time = ParseDouble(*value);
    if (!frame_time || !std::isfinite(*frame_time)) {
      Fail(line, "frame time " + (value->empty() ? std::string("missing") : Quote(*value)) + " is not a finite number");
    }
    if (*frame_time <= 0.0) Fail(line, "frame time " + Quote(*value) + " is not positive");
    file_.frame_time_s = *frame_time;
  }

  // Matches `words` (case-insensitive, blanks allowed between and after
  // them), then an optional ':'; returns the trimmed rest of the line.
  static std::optional<std::string_view> AfterLabel(std::string_view text, std::initializer_list<std::string_view> words) {
    text = Trim(text);
    for (const std::string_view word : words) {
      if (text.size() < word.size() || !KeywordEquals(text.substr(0, word.size()), word)) return std::nullopt;
      text.remove_prefix(word.size());
      while (!text.empty() && IsBlank(text.front())) text.remove_prefix(1);
    }
    if (!text.empty() && text.front() == ':') text.remove_prefix(1);
    return Trim(text);
  }

  void ParseFrames() {
    const std::uint64_t width = static_cast<std::uint64_t>(file_.channel_count);
    const std::uint64_t frames = static_cast<std::uint64_t>(file_.frame_count);
    const std::uint64_t needed = width * frames;  // < 2^62
    const int header_line = scanner_.line();
    if (width == 0) {
      // No values to count: each frame is an (empty) line, so the declared
      // count is checked against the lines left.
      const std::size_t line_breaks = scanner_.RemainingLineBreaks();
      if (frames > line_breaks) {
        Fail(header_line, "Frames: " + std::to_string(frames) + " but the hierarchy has no channels and only " +
                              std::to_string(line_breaks) + " line breaks follow");
      }
    } else {
      // Every number takes at least one character and one separator.
      const std::uint64_t most = (static_cast<std::uint64_t>(scanner_.RemainingBytes()) + 1) / 2;
      if (needed > most) {
        Fail(header_line, "Frames: " + std::to_string(frames) + " with " + std::to_string(width) +
                              " channels needs " + std::to_string(needed) + " values, but the " +
                              std::to_string(scanner_.RemainingBytes()) + " bytes left hold at most " +
                              std::to_string(most));
      }
    }
    file_.values.reserve(static_cast<std::size_t>(needed));

    // Per-line counts, to point at the damaged line when the total is wrong.
    int current_line = 0;
    std::uint64_t on_current_line = 0;
    int odd_line = 0;
    std::uint64_t odd_count = 0;
    const auto close_line = [&] {
      if (current_line != 0 && odd_line == 0 && on_current_line != width) {
        odd_line = current_line;
        odd_count = on_current_line;
      }
    };
    const auto hint = [&] {
      close_line();
      if (odd_line == 0) return std::string();
      return " (line " + std::to_string(odd_line) + " holds " + std::to_string(odd_count) + " values, a frame has " +
             std::to_string(width) + ")";
    };

    while (true) {
      const std::string_view token = scanner_.Next();
      if (token.empty()) break;
      const int line = scanner_.line();
      if (line != current_line) {
        close_line();
        current_line = line;
        on_current_line = 0;
      }
      ++on_current_line;
      const std::uint64_t index = file_.values.size();
      if (index >= needed) {
        Fail(line, "more values than Frames: " + std::to_string(frames) + " × " + std::to_string(width) +
                       " channels" + hint());
      }
      const std::optional<double> value = ParseDouble(token);
      if (!value || !std::isfinite(*value)) {
        Fail(line, Quote(token) + " (frame " + std::to_string(index / width) + ", " + ChannelLabel(index % width) +
                       ") is not " + (value ? "a finite number" : "a number"));
      }
      file_.values.push_back(*value);
    }
    if (file_.values.size() != needed) {
      Fail(scanner_.line(), "file ends after " + std::to_string(file_.values.size()) + " of " + std::to_string(needed) +
                                " values (Frames: " + std::to_string(frames) + " × " + std::to_string(width) +
                                " channels)" + hint());
    }
  }

  std::string ChannelLabel(std::uint64_t column) const {
    for (std::size_t j = 0; j < file_.joints.size(); ++j) {
      const BvhJoint& joint = file_.joints[j];
      const auto first = static_cast<std::uint64_t>(joint.first_channel);
      if (column >= first && column < first + joint.channels.size()) {
        return "joint " + Quote(joint.name) + " " + std::string(ToString(joint.channels[column - first]));
      }
    }
    return "channel " + std::to_string(column);
  }

  Scanner scanner_;
  const std::filesystem::path& path_;
  BvhFile file_;
  std::vector<OpenBlock> stack_;
  std::unordered_map<std::string, int> first_line_of_name_;
  std::unordered_map<int, int> end_site_count_;
};

}  // namespace

BvhFile ReadBvhFromString(std::string_view text, const std::filesystem::path& display_name) {
  constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";
  if (text.substr(0, kByteOrderMark.size()) == kByteOrderMark) text.remove_prefix(kByteOrderMark.size());
  return BvhParser(text, display_name).Parse();
}

BvhFile ReadBvh(const std::filesystem::path& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw core::FileError(path, "is a directory, not a BVH file");
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw core::FileError(path, std::string("cannot open: ") + std::strerror(errno));
  std::string text;
  char buffer[1 << 16];
  while (stream.read(buffer, sizeof buffer) || stream.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(stream.gcount()));
  }
  if (stream.bad()) throw core::FileError(path, "read error");
  return ReadBvhFromString(text, path);
}

}  // namespace opticap::io
