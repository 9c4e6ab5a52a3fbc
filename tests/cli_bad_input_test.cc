// The command line on bad input: truncated, bit-flipped and hostile files
// give one line on stderr naming the file and a non-zero exit status, never a
// crash; usage mistakes give exit status 2.

#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "run_command.h"
#include "shared_data.h"

namespace opticap::tests {
namespace {

std::vector<char> ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const std::filesystem::path& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

int LineCount(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// A read either succeeds or fails with exactly one error line naming the
// file (warnings before it are allowed); it never crashes.
void ExpectCleanOutcome(const std::filesystem::path& file, const CommandResult& result) {
  ASSERT_LT(result.exit_status, 128) << "crashed: " << result.err;
  if (result.exit_status == 0) return;
  EXPECT_EQ(result.exit_status, 1) << result.err;
  ASSERT_FALSE(result.err.empty());
  const std::size_t last_line_start = result.err.rfind('\n', result.err.size() - 2);
  const std::string last_line = result.err.substr(last_line_start == std::string::npos ? 0 : last_line_start + 1);
  EXPECT_NE(last_line.find(file.string()), std::string::npos) << last_line;
  EXPECT_EQ(last_line.rfind("opticap info: ", 0), 0u) << last_line;
}

TEST(CliBadInput, TruncatedAndBitFlippedC3dFiles) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("c3d");
  const auto folder = MakeTempFolder("opticap-bad-c3d");
  const auto bad = folder / "bad.c3d";
  std::mt19937 random(2024);
  for (const char* name : {"85_02.c3d", "sample01_Eb015vi.c3d", "sample02_sgi_int.c3d", "sample15_FP1.c3d"}) {
    SCOPED_TRACE(name);
    const std::vector<char> original = ReadBytes(SharedDataDir() / "c3d" / name);
    ASSERT_GT(original.size(), 2048u);
    // Truncations through the header, the parameter section and the data.
    for (const std::size_t length : {std::size_t{0}, std::size_t{1}, std::size_t{100}, std::size_t{511},
                                     std::size_t{512}, std::size_t{700}, std::size_t{1500}, original.size() / 2,
                                     original.size() - 1}) {
      WriteBytes(bad, std::vector<char>(original.begin(), original.begin() + static_cast<long>(length)));
      ExpectCleanOutcome(bad, RunOpticap({"info", bad.string()}));
    }
    // Bit flips in the header and parameter section.
    for (int trial = 0; trial < 25; ++trial) {
      std::vector<char> flipped = original;
      std::uniform_int_distribution<std::size_t> position(0, std::min<std::size_t>(flipped.size(), 4096) - 1);
      for (int flip = 0; flip < 4; ++flip) flipped[position(random)] ^= static_cast<char>(1 << (random() % 8));
      WriteBytes(bad, flipped);
      ExpectCleanOutcome(bad, RunOpticap({"info", bad.string()}));
    }
  }
  std::filesystem::remove_all(folder);
}

TEST(CliBadInput, HostileFilesOfEitherKind) {
  const auto folder = MakeTempFolder("opticap-hostile");
  const std::vector<std::pair<std::string, std::string>> files = {
      {"empty.c3d", ""},
      {"text.c3d", "this is not a C3D file at all, just some words padding it out...."},
      {"empty.bvh", ""},
      {"truncated.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition"},
      {"huge_frames.bvh",
       "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n End Site\n {\n  OFFSET 0 1 0\n }\n}\n"
       "MOTION\nFrames: 2000000000\nFrame Time: 0.01\n0 0 0\n"},
      {"nan.bvh",
       "HIERARCHY\nROOT Hips\n{\n OFFSET 0 nan 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0\n"},
      {"zero_rate.bvh",
       "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0\n0 0 0\n"},
  };
  for (const auto& [name, content] : files) {
    SCOPED_TRACE(name);
    const auto path = folder / name;
    std::ofstream(path, std::ios::binary) << content;
    const CommandResult result = RunOpticap({"info", path.string()});
    EXPECT_EQ(result.exit_status, 1) << result.err;
    EXPECT_EQ(LineCount(result.err), 1) << result.err;
    EXPECT_NE(result.err.find(path.string()), std::string::npos) << result.err;
  }
  std::filesystem::remove_all(folder);
}

TEST(CliBadInput, MissingFilesAndUsageMistakes) {
  const CommandResult missing = RunOpticap({"info", "/nonexistent/take.c3d"});
  EXPECT_EQ(missing.exit_status, 1);
  EXPECT_NE(missing.err.find("/nonexistent/take.c3d"), std::string::npos) << missing.err;
  EXPECT_EQ(LineCount(missing.err), 1);

  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {},
           {"no-such-command"},
           {"info"},
           {"info", "a.c3d", "b.c3d"},
           {"info", "--bogus", "a.c3d"},
           {"convert", "a.c3d"},
           {"convert", "a.c3d", "b.bvh"},
           {"convert", "a.bvh", "b.bvh", "--order", "XXY"},
           {"convert", "a.bvh", "b.bvh", "--scale", "-1"},
           {"convert", "a.bvh", "b.bvh", "--up", "x"},
           {"convert", "a.c3d", "b.csv", "--order", "XYZ"},
           {"convert", "a.bvh", "b.bvh", "--order"},
       }) {
    SCOPED_TRACE(::testing::PrintToString(args));
    const CommandResult result = RunOpticap(args);
    EXPECT_EQ(result.exit_status, 2) << result.err;
    EXPECT_GE(LineCount(result.err), 1);
  }
}

TEST(CliBadInput, UnknownFileTypes) {
  const auto folder = MakeTempFolder("opticap-unknown");
  const auto path = folder / "take.xyz";
  std::ofstream(path) << "hello";
  const CommandResult result = RunOpticap({"info", path.string()});
  EXPECT_EQ(result.exit_status, 1);
  EXPECT_NE(result.err.find("unknown file type"), std::string::npos) << result.err;
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace opticap::tests
