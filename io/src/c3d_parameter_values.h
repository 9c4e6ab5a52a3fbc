#pragma once
// Reading counts and frame numbers out of C3D parameters whose storage
// varies between writers (internal to io).

#include <cstdint>
#include <optional>

#include "opticap/io/c3d_file.h"

namespace opticap::io::internal {

// A non-negative whole count held by the first element of a numeric
// parameter: int16 values are read unsigned (a count above 32767 is stored
// negative), floats must be finite. nullopt for a missing, empty, char or
// negative float parameter.
std::optional<std::int64_t> C3dUnsignedCount(const C3dParameter* parameter);

// A 32-bit unsigned number stored as two int16 words, low word first, as
// TRIAL:ACTUAL_START_FIELD and ACTUAL_END_FIELD are; a single element is read
// as C3dUnsignedCount does.
std::optional<std::int64_t> C3dUnsigned32(const C3dParameter* parameter);

}  // namespace opticap::io::internal
