#pragma once
// The report of a calibration session as JSON (`opticap calibrate --report
// FILE.json`, docs/formats.md "Calibration report"): per camera its board
// views, intrinsics with their 1 sigma and coverage, image and world RMS,
// wand frames and pose 1 sigma; the wand's length error; the L-frame fit;
// the warnings.

#include <filesystem>
#include <string>

#include "opticap/calib/session_calibration.h"

namespace opticap::calib {

// The report as JSON text (two-space indented).
std::string FormatSessionReportJson(const SessionCalibrationReport& report);

// Writes FormatSessionReportJson through a temporary file renamed into
// place, and beside it the two pictures (calibration_pictures.h):
// <stem>_rig.png, the rig from above and from the side, and
// <stem>_residuals.png, each camera's board residuals over its image (when
// the intrinsics were calibrated from boards). Errors: core::FileError
// naming the file.
void WriteSessionReport(const SessionCalibrationReport& report, const std::filesystem::path& path);

// The pictures' paths for a report at `path`.
std::filesystem::path RigPicturePath(const std::filesystem::path& path);
std::filesystem::path ResidualPicturePath(const std::filesystem::path& path);

}  // namespace opticap::calib
