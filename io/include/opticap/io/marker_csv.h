#pragma once
// Marker samples of a C3D file as CSV, one row per valid sample:
//
//   frame,name,x,y,z,residual
//   0,LFHD,-12.5,304.25,1581,0.75
//
// frame     index of the frame in the data block, from 0 (add
//           C3dFile::FirstFrame() for the file's frame number);
// name      the point's name from UniqueC3dPointNames (c3d_trajectories.h),
//           quoted as RFC 4180 says when it holds a comma, a quote or a
//           line break;
// x, y, z   the stored coordinates in the file's units (POINT:UNITS), as
//           the shortest text that reads back to the same float32;
// residual  in the file's units, formatted alike; 0 when the file states 0
//           (which C3D writers use both for "interpolated" and for "no
//           residual computed"); empty when the file does not state one (a
//           float fourth word that is no integer).
// Frames outer, points in label order; invalid samples have no row. Lines
// end with "\n".

#include <filesystem>
#include <ostream>

#include "opticap/io/c3d_file.h"

namespace opticap::io {

void WriteMarkerCsv(const C3dFile& file, std::ostream& stream);

// Atomically (atomic_file.h); throws core::FileError naming `path`.
void WriteMarkerCsv(const C3dFile& file, const std::filesystem::path& path);

}  // namespace opticap::io
