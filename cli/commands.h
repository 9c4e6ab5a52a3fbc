#pragma once
// The subcommands of `opticap`. Each takes the arguments after its name and
// returns the exit status; errors are thrown (core::Error, UsageError).

#include <string>
#include <vector>

namespace opticap::cli {

using CommandHandler = int (*)(const std::vector<std::string>& args);

int RunInfo(const std::vector<std::string>& args);
int RunConvert(const std::vector<std::string>& args);
int RunSynth(const std::vector<std::string>& args);
int RunDetect(const std::vector<std::string>& args);
int RunCalibrate(const std::vector<std::string>& args);
int RunReconstruct(const std::vector<std::string>& args);
int RunSolve(const std::vector<std::string>& args);

}  // namespace opticap::cli
