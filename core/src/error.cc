#include "opticap/core/error.h"

namespace opticap::core {

FileError::FileError(const std::filesystem::path& path, const std::string& problem)
    : Error(path.string() + ": " + problem), path_(path), problem_(problem) {}

}  // namespace opticap::core
