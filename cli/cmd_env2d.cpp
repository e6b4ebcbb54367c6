// relnav env2d: write K episodes of the 2D task with their pictures and files.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/number_flags.h"
#include "sim/task/task_config.h"
#include "sim/task2d/env_2d.h"
#include "sim/io/episode_io_2d.h"
#include "sim/base/file_io.h"

namespace relnav::cli {

namespace {

struct Env2DArgs {
  uint64_t seed = 0;
  int count = 1;
  std::string distractors = "0:0";
  std::string dummy_types = "1";
  int width = 128, height = 128;
  std::string out;
};

void run_env2d(const Env2DArgs& a) {
  if (a.count < 1) throw std::invalid_argument("--count must be at least 1, got " + std::to_string(a.count));
  Env2DConfig cfg;
  cfg.width = a.width;
  cfg.height = a.height;
  parse_distractor_range(a.distractors, &cfg.min_distractors, &cfg.max_distractors);
  cfg.dummy_types = parse_dummy_types(a.dummy_types);
  cfg.validate();
  const std::filesystem::path dir(a.out);
  ensure_writable_dir(dir);

  Env2D env(cfg);
  const bool tty = ::isatty(STDERR_FILENO);
  for (int k = 0; k < a.count; ++k) {
    const uint64_t seed = a.seed + static_cast<uint64_t>(k);
    env.reset(seed);
    write_episode_2d(env, seed, dir, Sync::kByCaller);
    if (tty || (k + 1) % 100 == 0 || k + 1 == a.count)
      std::fprintf(stderr, "%s[env2d] %d/%d episodes%s", tty ? "\r" : "", k + 1, a.count,
                   tty && k + 1 < a.count ? "" : "\n");
  }
  sync_filesystem(dir);  // once for all the episode folders
  std::printf("wrote %d episodes (seeds %llu..%llu) to %s\n", a.count,
              static_cast<unsigned long long>(a.seed),
              static_cast<unsigned long long>(a.seed + static_cast<uint64_t>(a.count) - 1),
              std::filesystem::absolute(dir).c_str());
}

}  // namespace

void add_env2d_command(CLI::App& app) {
  auto args = std::make_shared<Env2DArgs>();
  CLI::App* c = app.add_subcommand("env2d", "Generate 2D relational choice episodes with pictures");
  add_number_option(c, "--seed", &args->seed, "First episode seed (episodes use SEED, SEED+1, ...)");
  add_number_option(c, "--count", &args->count, 1, static_cast<int>(kMaxFileEpisodes), "Number of episodes");
  c->add_option("--distractors", args->distractors, "Distractor count range MIN:MAX (or N)");
  c->add_option("--dummy-types", args->dummy_types,
                "Number of distractor shapes (1-6) or a list such as triangle,star");
  add_number_option(c, "--width", &args->width, 32, 4096, "Image width in pixels");
  add_number_option(c, "--height", &args->height, 32, 4096, "Image height in pixels");
  c->add_option("--out", args->out, "Output directory")->required();
  c->callback([args] { run_env2d(*args); });
}

}  // namespace relnav::cli
