// relnav scene3d: generate, settle and render the scenes of episode seeds,
// the standard 3D task's or the exploratory task's homes, with their pictures
// and state files.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "cli/commands.h"
#include "cli/number_flags.h"
#include "cli/scene3d_flags.h"
#include "sim/io/episode_io_3d.h"
#include "sim/base/file_io.h"
#include "sim/task/task_config.h"
#include "sim/task3d/env_3d.h"
#include "sim/task3d/scene_3d.h"
#include "sim/physics/world_3d.h"

namespace relnav::cli {

namespace {

struct Scene3DArgs {
  std::string task = "3d", rooms;
  uint64_t seed = 0;
  int count = 1;
  std::string furniture = "random";
  int distractors = 0;
  bool distractors_given = false;  // else the task's own default
  int width = 128, height = 128;
  float hfov = Scene3DConfig().hfov_deg;
  std::string out;
};

void run_scene3d(const Scene3DArgs& a) {
  // Check every flag before anything touches the disk.
  if (a.count < 1) throw std::invalid_argument("--count must be at least 1, got " + std::to_string(a.count));
  const TaskConfig task = scene_task(a.task, a.furniture, a.distractors_given ? std::optional<int>(a.distractors) : std::nullopt,
                                     a.rooms, a.width, a.height);
  if (!(a.hfov >= 10 && a.hfov <= 170))
    throw std::invalid_argument("--hfov must be in [10, 170] degrees, got " + std::to_string(a.hfov));
  // The scene an episode of this seed would play (redrawn until solvable by
  // the task's default rules: sim/task3d/env_3d.h).
  Env3DConfig env_cfg = task.env_3d();
  env_cfg.scene.hfov_deg = a.hfov;
  env_cfg.validate();
  Env3D env(env_cfg);
  const std::filesystem::path dir(a.out);
  ensure_writable_dir(dir);

  WorldRenderer renderer(a.width, a.height);
  RenderOutput view;
  SceneGraph graph;
  for (int k = 0; k < a.count; ++k) {
    const uint64_t seed = a.seed + static_cast<uint64_t>(k);
    env.reset(seed);
    const Scene3D& sc = env.scene();
    renderer.render(*sc.world, sc.camera, &view);
    // What the agent knows at its start: the directed task's first graph is
    // the whole room's; the home's, only what the first view and room show.
    if (env_cfg.explore)
      graph = env.observation().graph;
    else
      sc.world->build_graph(sc.agent, &graph);
    write_scene_3d(sc, view, graph, dir, Sync::kByCaller, home_view(env));
    if (env_cfg.explore)
      std::printf("seed %llu: %s (%zu rooms, start in room %d, attempts %d)\n", static_cast<unsigned long long>(seed),
                  sc.goal.text.c_str(), env.home().rooms.size(), env.start_room(), sc.attempts);
    else
      std::printf("seed %llu: %s (%s %s, attempts %d)\n", static_cast<unsigned long long>(seed),
                  sc.goal.text.c_str(), sc.target_left ? "left" : "right", sc.furniture.c_str(), sc.attempts);
  }
  sync_filesystem(dir);  // once for all the scene folders
  std::printf("wrote %d scene%s to %s\n", a.count, a.count == 1 ? "" : "s",
              std::filesystem::absolute(dir).c_str());
}

}  // namespace

void add_scene3d_command(CLI::App& app) {
  auto args = std::make_shared<Scene3DArgs>();
  CLI::App* c = app.add_subcommand("scene3d", "Generate 3D relational scenes (one room, or homes) with images and state");
  c->add_option("--task", args->task, "3d (one room, the default) or explore (a home of several rooms)");
  add_number_option(c, "--seed", &args->seed, "First scene seed (scenes use SEED, SEED+1, ...)");
  add_number_option(c, "--count", &args->count, 1, static_cast<int>(kMaxFileEpisodes), "Number of scenes");
  c->add_option("--furniture", args->furniture, "shelf, cabinet, table or random (3d)");
  CLI::Option* distractors =
      add_number_option(c, "--distractors", &args->distractors, "Number of distractor objects (default: 3d 4, explore 8)");
  c->add_option("--rooms", args->rooms, "explore: the home's room count, MIN:MAX or N (default 4:6)");
  add_number_option(c, "--width", &args->width, "Image width in pixels");
  add_number_option(c, "--height", &args->height, "Image height in pixels");
  add_number_option(c, "--hfov", &args->hfov, "Horizontal field of view in degrees");
  c->add_option("--out", args->out, "Output directory")->required();
  c->callback([args, distractors] {
    args->distractors_given = distractors->count() > 0;
    run_scene3d(*args);
  });
}

}  // namespace relnav::cli
