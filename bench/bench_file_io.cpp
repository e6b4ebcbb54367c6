// What durable writes cost (sim/base/file_io.h): a small file written with
// Sync::kNow (fsync of the file and its folder), the same without syncing
// (Sync::kByCaller), a StagedDir of four such files committed with its own
// syncfs (play_3d's one episode), and sixteen such folders committed unsynced
// with one sync_filesystem after them (env2d / scene3d --count).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "sim/base/file_io.h"

namespace fs = std::filesystem;

namespace {

fs::path scratch() {
  const fs::path d = fs::temp_directory_path() / "relnav_bench_file_io";
  fs::create_directories(d);
  return d;
}

void BM_WriteFile(benchmark::State& state) {
  const auto sync = state.range(0) ? relnav::Sync::kNow : relnav::Sync::kByCaller;
  const std::string text(static_cast<size_t>(state.range(1)), 'x');
  const fs::path d = scratch();
  int i = 0;
  for (auto _ : state) relnav::write_file_atomic(d / ("f" + std::to_string(i++ % 64)), text, sync);
  state.SetLabel(sync == relnav::Sync::kNow ? "synced" : "not synced");
}
BENCHMARK(BM_WriteFile)->Args({1, 1024})->Args({0, 1024})->Args({1, 65536})->Args({0, 65536})->UseRealTime();

void BM_StagedFolderOfFourFiles(benchmark::State& state) {
  const std::string text(1024, 'x');
  const fs::path d = scratch();
  int i = 0;
  for (auto _ : state) {
    relnav::StagedDir staged(d / ("e" + std::to_string(i++ % 16)));
    for (const char* name : {"a", "b", "c", "d"}) relnav::write_file_atomic(staged.path() / name, text, relnav::Sync::kByCaller);
    staged.commit();
  }
}
BENCHMARK(BM_StagedFolderOfFourFiles)->UseRealTime();

void BM_SixteenFoldersOneSync(benchmark::State& state) {
  const std::string text(1024, 'x');
  const fs::path d = scratch();
  for (auto _ : state) {
    for (int e = 0; e < 16; ++e) {
      relnav::StagedDir staged(d / ("batch" + std::to_string(e)));
      for (const char* name : {"a", "b", "c", "d"})
        relnav::write_file_atomic(staged.path() / name, text, relnav::Sync::kByCaller);
      staged.commit(relnav::Sync::kByCaller);
    }
    relnav::sync_filesystem(d);
  }
}
BENCHMARK(BM_SixteenFoldersOneSync)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
