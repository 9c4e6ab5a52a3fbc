// C3D read time of the largest real C3D file, beside reading its raw bytes
// into memory in the same run. Goal: ReadC3d ≤ 2 × the raw read.
//
// usage: c3d_read_bench [--benchmark_*] (data from OPTICAP_SHARED_DATA_DIR/c3d)

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "baseline_ratio.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_stream.h"

namespace {

std::filesystem::path LargestC3d() {
  const std::filesystem::path folder = std::filesystem::path(OPTICAP_SHARED_DATA_DIR) / "c3d";
  std::filesystem::path largest;
  std::uintmax_t largest_size = 0;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
    if (entry.path().extension() != ".c3d") continue;
    if (entry.file_size() > largest_size) {
      largest_size = entry.file_size();
      largest = entry.path();
    }
  }
  return largest;
}

const std::filesystem::path& BenchFile() {
  static const std::filesystem::path path = LargestC3d();
  return path;
}

// Baseline: the bytes of the file into memory, nothing decoded.
void BM_RawRead(benchmark::State& state) {
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::ifstream in(BenchFile(), std::ios::binary);
    in.seekg(0, std::ios::end);
    std::vector<char> buffer(static_cast<std::size_t>(in.tellg()));
    in.seekg(0);
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    benchmark::DoNotOptimize(buffer.data());
    bytes = buffer.size();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
}

void BM_ReadC3d(benchmark::State& state) {
  std::size_t bytes = std::filesystem::file_size(BenchFile());
  for (auto _ : state) {
    opticap::io::C3dFile file = opticap::io::ReadC3d(BenchFile());
    benchmark::DoNotOptimize(file.data.points.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
}

void BM_StreamC3d(benchmark::State& state) {
  std::size_t bytes = std::filesystem::file_size(BenchFile());
  for (auto _ : state) {
    opticap::io::C3dStreamReader reader(BenchFile());
    opticap::io::C3dFrame frame;
    while (reader.ReadFrame(frame)) benchmark::DoNotOptimize(frame.points.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
}

BENCHMARK(BM_RawRead)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadC3d)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StreamC3d)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  if (BenchFile().empty()) {
    std::fprintf(stderr, "c3d_read_bench: no .c3d file in %s/c3d; nothing measured\n", OPTICAP_SHARED_DATA_DIR);
    return 1;
  }
  std::printf("file: %s (%ju bytes)\n", BenchFile().string().c_str(),
              static_cast<std::uintmax_t>(std::filesystem::file_size(BenchFile())));
  opticap::bench::BaselineRatioReporter reporter;
  reporter.AddRatio("BM_ReadC3d", "BM_RawRead", "<= 2");
  reporter.AddRatio("BM_StreamC3d", "BM_RawRead");
  return opticap::bench::RunWithRatios(argc, argv, reporter);
}
