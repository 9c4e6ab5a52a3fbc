#pragma once
// Marker trajectories of a C3D file as a TRC file, the tab-separated layout
// OpenSim reads (TRCFileAdapter):
//
//   PathFileType  4  (X/Y/Z)  <file name>
//   DataRate  CameraRate  NumFrames  NumMarkers  Units  OrigDataRate  OrigDataStartFrame  OrigNumFrames
//   <rate>  <rate>  <frames>  <markers>  <units>  <rate>  <first frame>  <frames>
//   Frame#  Time  <name 1>  (2 empty)  <name 2>  (2 empty) ...
//   (2 empty)  X1  Y1  Z1  X2  Y2  Z2 ...
//   (empty line)
//   1  0  x  y  z  x  y  z ...
//
// One row per frame of the data block: frame number from 1, time (frame
// index / point rate, seconds, from 0), then x, y, z per marker in the file's
// units (the shortest text that reads back to the same float32). A missing
// sample is three empty fields, which OpenSim reads as NaN. Every field
// after the first two of a marker line, the axis line and the data rows is
// followed by a tab, as OpenSim writes them; that keeps the field count right
// when the last marker is missing. Units: the canonical short name of
// POINT:UNITS (mm, cm, m, ...; an unknown one verbatim). Names: from
// UniqueC3dPointNames (c3d_trajectories.h), tabs and line breaks replaced by
// blanks. Lines end with "\n".

#include <filesystem>
#include <ostream>
#include <string_view>

#include "opticap/io/c3d_file.h"

namespace opticap::io {

// `file_name` is what the first line names. Throws core::Error when the
// file has no positive point rate.
void WriteTrc(const C3dFile& file, std::ostream& stream, std::string_view file_name);

// Atomically (atomic_file.h), naming path's file name in the first line;
// throws core::FileError naming `path`.
void WriteTrc(const C3dFile& file, const std::filesystem::path& path);

}  // namespace opticap::io
