#pragma once
// Length units of a BVH file. The format does not record them: a file's
// numbers are in whatever unit its writer chose (centimetres for most motion
// capture exports, inches for some). opticap works in metres and converts
// at the boundary with a factor the caller gives.

#include <optional>
#include <string_view>

namespace opticap::io {

// File units per metre for "m" (1), "cm" (100), "mm" (1000) and "in"
// (1 / 0.0254), or a plain positive finite number taken as that factor
// ("2.5" = 2.5 file units per metre). std::nullopt for anything else.
std::optional<double> ParseBvhUnits(std::string_view text);

}  // namespace opticap::io
