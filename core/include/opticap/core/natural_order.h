#pragma once
// Names ordered as people number things: runs of digits compared by value,
// so cam_2 comes before cam_10 and left9 before left10.

#include <string_view>

namespace opticap::core {

// Strict weak order: character by character, except that two runs of digits
// compare by their value (leading zeros aside). Names equal but for leading
// zeros are ordered by plain comparison, so the order is total.
bool NaturalLess(std::string_view a, std::string_view b);

}  // namespace opticap::core
