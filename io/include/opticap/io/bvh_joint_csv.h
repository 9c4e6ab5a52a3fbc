#pragma once
// World joint positions of a BVH file as CSV, for `opticap convert x.bvh
// y.csv`:
//   frame,joint,x,y,z
// one row per joint and End Site ("<Parent>/EndSite") per frame, joints in
// file order, frame = index from 0, positions in the file's own units and
// axes (bvh_motion.h: BvhJointPositions), numbers in shortest round-trip
// form. A name holding a comma, a quote or a line break is quoted as
// RFC 4180 says.

#include <filesystem>
#include <ostream>

#include "opticap/io/bvh_file.h"

namespace opticap::io {

void WriteBvhJointPositionsCsv(const BvhFile& file, std::ostream& stream);

// Atomically (atomic_file.h); throws core::FileError naming `out`.
void WriteBvhJointPositionsCsv(const BvhFile& file, const std::filesystem::path& out);

}  // namespace opticap::io
