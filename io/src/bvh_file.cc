#include "opticap/io/bvh_file.h"

#include <array>
#include <cctype>

namespace opticap::io {
namespace {

constexpr std::array<std::string_view, 6> kChannelNames = {"Xposition", "Yposition", "Zposition",
                                                            "Xrotation", "Yrotation", "Zrotation"};

bool ChannelNameEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

}  // namespace

std::string_view ToString(BvhChannel channel) { return kChannelNames[static_cast<int>(channel)]; }

std::optional<BvhChannel> ParseBvhChannel(std::string_view text) {
  for (std::size_t i = 0; i < kChannelNames.size(); ++i) {
    if (ChannelNameEquals(text, kChannelNames[i])) return static_cast<BvhChannel>(i);
  }
  return std::nullopt;
}

bool IsPosition(BvhChannel channel) { return static_cast<int>(channel) < 3; }

int ChannelAxis(BvhChannel channel) { return static_cast<int>(channel) % 3; }

std::span<const double> BvhFile::Frame(int frame) const {
  const auto width = static_cast<std::size_t>(channel_count);
  return std::span<const double>(values).subspan(static_cast<std::size_t>(frame) * width, width);
}

double BvhFile::Value(int frame, int joint, int channel) const {
  return values[static_cast<std::size_t>(frame) * static_cast<std::size_t>(channel_count) +
                static_cast<std::size_t>(joints[joint].first_channel + channel)];
}

int BvhFile::FindJoint(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::vector<int> BvhFile::Roots() const {
  std::vector<int> roots;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].parent < 0) roots.push_back(static_cast<int>(i));
  }
  return roots;
}

std::optional<core::EulerOrder> BvhRotationOrder(const BvhJoint& joint) {
  const std::string letters = BvhRotationChannelLetters(joint);
  if (letters.size() != 3) return std::nullopt;
  return core::ParseEulerOrder(letters);  // rejects repeated axes
}

std::string BvhRotationChannelLetters(const BvhJoint& joint) {
  std::string letters;
  for (const BvhChannel channel : joint.channels) {
    if (!IsPosition(channel)) letters.push_back(static_cast<char>('X' + ChannelAxis(channel)));
  }
  return letters;
}

}  // namespace opticap::io
