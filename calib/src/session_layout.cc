#include "opticap/calib/session_layout.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <map>
#include <system_error>

#include "opticap/core/error.h"
#include "opticap/core/natural_order.h"

namespace opticap::calib {

namespace fs = std::filesystem;

std::optional<std::int64_t> FrameNumberFromFileName(std::string_view file_name) {
  const std::size_t dot = file_name.find_last_of('.');
  const std::string_view stem = dot == std::string_view::npos || dot == 0 ? file_name : file_name.substr(0, dot);
  std::size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  if (end == 0) return std::nullopt;
  std::size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  std::int64_t frame = 0;
  const auto [ptr, error] = std::from_chars(stem.data() + begin, stem.data() + end, frame);
  if (error != std::errc() || ptr != stem.data() + end) return std::nullopt;
  return frame;
}

bool IsSessionImage(const fs::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension == ".png" || extension == ".jpg" || extension == ".jpeg" || extension == ".pgm";
}

std::vector<CameraImages> ListCameraImages(const fs::path& images_dir) {
  std::error_code error;
  std::vector<fs::path> folders;
  for (fs::directory_iterator it(images_dir, error), end; !error && it != end; it.increment(error)) {
    if (it->is_directory(error)) folders.push_back(it->path());
  }
  if (error) throw core::FileError(images_dir, "cannot be listed: " + error.message());
  std::sort(folders.begin(), folders.end(), [](const fs::path& a, const fs::path& b) {
    return core::NaturalLess(a.filename().string(), b.filename().string());
  });

  std::vector<CameraImages> cameras;
  for (const fs::path& folder : folders) {
    CameraImages camera;
    camera.camera = folder.filename().string();
    std::map<std::int64_t, fs::path> frames;
    for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
      if (!it->is_regular_file(error) || !IsSessionImage(it->path())) continue;
      const std::optional<std::int64_t> frame = FrameNumberFromFileName(it->path().filename().string());
      if (!frame) {
        throw core::FileError(it->path(), "no frame number in the file name (the last run of digits is the frame)");
      }
      const auto [place, inserted] = frames.emplace(*frame, it->path());
      if (!inserted) {
        const auto [first, second] = std::minmax(place->second, it->path());
        throw core::FileError(second, "stands for frame " + std::to_string(*frame) + " as " +
                                          first.filename().string() + " does");
      }
    }
    if (error) throw core::FileError(folder, "cannot be listed: " + error.message());
    if (frames.empty()) throw core::FileError(folder, "holds no image (png, jpg, jpeg or pgm)");
    for (const auto& [frame, path] : frames) camera.frames.push_back({frame, path});
    cameras.push_back(std::move(camera));
  }
  return cameras;
}

}  // namespace opticap::calib
