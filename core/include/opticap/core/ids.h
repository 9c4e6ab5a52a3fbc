#pragma once
// Strong integer ids, so a camera index cannot be passed where a marker index
// is meant.

#include <compare>
#include <cstdint>
#include <functional>

namespace opticap::core {

template <typename Tag>
class Id {
 public:
  constexpr Id() = default;
  constexpr explicit Id(std::int32_t value) : value_(value) {}

  constexpr std::int32_t value() const { return value_; }
  constexpr bool valid() const { return value_ >= 0; }

  friend constexpr auto operator<=>(Id, Id) = default;

 private:
  std::int32_t value_ = -1;
};

using CameraId = Id<struct CameraIdTag>;
using MarkerId = Id<struct MarkerIdTag>;
using JointId = Id<struct JointIdTag>;

}  // namespace opticap::core

template <typename Tag>
struct std::hash<opticap::core::Id<Tag>> {
  std::size_t operator()(opticap::core::Id<Tag> id) const noexcept {
    return std::hash<std::int32_t>{}(id.value());
  }
};
