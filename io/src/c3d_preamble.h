#pragma once
// Everything of a C3D file before its data block (internal to io): header,
// parameter section, events, and the frame layout decided from them. ReadC3d
// and C3dStreamReader both start here.

#include "c3d_byte_source.h"
#include "c3d_frame_layout.h"
#include "opticap/io/c3d_file.h"

namespace opticap::io::internal {

struct C3dPreamble {
  C3dFile file;  // all but data.points and data.analog (counts are set)
  C3dFrameLayout layout;
};

// Throws core::FileError for a file that is no readable C3D file.
C3dPreamble ReadC3dPreamble(C3dByteSource& source);

}  // namespace opticap::io::internal
