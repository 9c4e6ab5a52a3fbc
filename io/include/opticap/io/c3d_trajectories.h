#pragma once
// Conversions between a C3dFile (the file's own units and words) and
// core::MarkerTrajectories (metres, sample states).
//
// Sample states and the residual word. In C3D a valid sample's residual of
// 0 conventionally means "not measured: interpolated, filtered or computed",
// but many writers store 0 for every sample (CMU, HDM05 and Motion Analysis
// files do), so a zero residual alone does not prove a sample was filled.
// opticap's convention, used by C3dFromTrajectories:
//   kMeasured  fourth word = camera_mask << 8 | residual byte, the residual
//              byte round(residual / |POINT:SCALE|) clamped to 1..255: a
//              measured sample never has residual 0;
//   kFilled    fourth word = camera_mask << 8 | 0 (residual 0);
//   kMissing   fourth word -1, x = y = z = 0.
// Reading (TrajectoriesFromC3d): invalid → kMissing; valid with a non-zero
// residual → kMeasured; valid with residual 0 → kFilled when the file follows
// opticap's convention (MANUFACTURER:SOFTWARE starts with "opticap") or the
// options say so, kMeasured otherwise. A valid sample whose residual the
// file does not state (a float fourth word that is no integer) is kMeasured
// with residual 0.
//
// Camera masks: C3D keeps 7 bits, cameras 1 to 7 (core's bits 0 to 6);
// higher cameras are dropped when writing.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "opticap/core/trajectories.h"
#include "opticap/io/c3d_file.h"

namespace opticap::io {

// Metres per unit of a POINT:UNITS string. Case-insensitive, surrounding
// blanks ignored; accepts mm, cm, dm, m, in, ft and the words millimetre(s),
// millimeter(s), centimetre(s), centimeter(s), metre(s), meter(s), inch(es),
// foot, feet, including their 4-character truncations (e.g. "mete") that
// fixed-width writers leave. Throws core::Error for anything else.
double MetresPerC3dUnit(std::string_view units);

// The canonical short name (mm, cm, dm, m, in, ft) of a POINT:UNITS string;
// throws core::Error like MetresPerC3dUnit.
std::string CanonicalC3dUnit(std::string_view units);

// One unique, non-empty name per point, from PointLabels(): a blank label
// becomes "point_<n>" (n = 1-based point index), a label used before gets
// "_2", "_3", ... appended; each change adds a warning. Names never collide
// with another point's label.
std::vector<std::string> UniqueC3dPointNames(const C3dFile& file,
                                             std::vector<C3dWarning>* warnings = nullptr);

enum class C3dZeroResidual {
  kAuto,      // kFilled for files that follow opticap's convention, else kMeasured
  kMeasured,  // a zero residual is a measured sample with residual 0
  kFilled,    // a zero residual marks a filled (interpolated) sample
};

struct C3dTrajectoriesOptions {
  C3dZeroResidual zero_residual = C3dZeroResidual::kAuto;
};

// Whether `file` says it follows opticap's residual convention.
bool FollowsOpticapResidualConvention(const C3dFile& file);

// Trajectories in metres, first frame FirstFrame(), rate PointRateHz(),
// names from UniqueC3dPointNames. Throws core::Error for unknown units.
core::MarkerTrajectories TrajectoriesFromC3d(const C3dFile& file,
                                             const C3dTrajectoriesOptions& options = {},
                                             std::vector<C3dWarning>* warnings = nullptr);

// A complete C3dFile for `trajectories`: Intel float storage, coordinates in
// `units` (see MetresPerC3dUnit), |POINT:SCALE| = largest |coordinate| /
// 32000 (0.1 mm when there is none); groups POINT (USED, SCALE, RATE,
// DATA_START, FRAMES, UNITS, LABELS/LABELS2..., DESCRIPTIONS..., X_SCREEN,
// Y_SCREEN), ANALOG (USED 0), FORCE_PLATFORM (USED 0), TRIAL
// (ACTUAL_START_FIELD, ACTUAL_END_FIELD, CAMERA_RATE) and MANUFACTURER
// (SOFTWARE "opticap"); fourth words by opticap's convention above. The data
// is what reading the written file gives back. Names longer than 255
// characters are cut. Throws core::Error for unknown units.
C3dFile C3dFromTrajectories(const core::MarkerTrajectories& trajectories,
                            std::string_view units = "mm");

}  // namespace opticap::io
