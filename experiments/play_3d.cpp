#include "experiments/play_3d.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/env/episode_loop.h"
#include "sim/io/episode_io_2d.h"
#include "sim/io/episode_io_3d.h"
#include "sim/base/file_io.h"
#include "sim/io/graph_json.h"
#include "sim/io/graph_picture.h"

namespace relnav::experiments {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

double r4(double v) { return std::round(v * 1e4) / 1e4; }

// "shelf#6 cup#8": what the agent sees enough of now, by category and body id
// (names would give the target away).
std::string visible_text(const Env3D& env, json* ids) {
  const int thr = env.config().visible_pixel_threshold();
  std::string s;
  for (const BodyInfo& b : env.world().infos()) {
    if (b.kind == AssetKind::kStructure || env.pixel_counts()[static_cast<size_t>(b.id)] < thr) continue;
    s += (s.empty() ? "" : " ") + b.category + "#" + std::to_string(b.id);
    ids->push_back(b.id);
  }
  return s.empty() ? "nothing" : s;
}

// The frames of the current observation into DIR/step_###/.
void write_frames(const Env3D& env, const fs::path& dir, int step) {
  char name[32];
  std::snprintf(name, sizeof name, "step_%03d", step);
  const fs::path d = dir / name;
  fs::create_directory(d);
  const Observation& obs = env.observation();
  // The files keep the renderer's convention, 0 = nothing (the env gives +inf).
  ImageF32 depth = obs.depth;
  for (float& v : depth.data)
    if (!std::isfinite(v)) v = 0.f;
  write_file_atomic(d / "rgb.png", encode_png_rgb(obs.rgb), Sync::kByCaller);
  write_file_atomic(d / "depth.png", encode_png_u16(depth_to_millimetres(depth)), Sync::kByCaller);
  write_file_atomic(d / "seg.png", encode_png_u16(env.segmentation()), Sync::kByCaller);
  const Vocabulary& vocab = env.spec().vocabulary;
  write_file_atomic(d / "graph.json", graph_to_json(obs.graph, vocab).dump(1) + "\n", Sync::kByCaller);
  write_file_atomic(d / "graph.png", render_graph_png(obs.graph, vocab), Sync::kByCaller);
  write_file_atomic(d / "topdown.png", encode_png_rgb(render_topdown_3d(env.scene(), 512, {}, home_view(env))),
                    Sync::kByCaller);
}

}  // namespace

void play_episode_3d(const PlayOptions3D& o) {
  BatchedEnv envs(1, [&o](int) { return o.task.make_env(); }, 0, 1, kManualReset);
  const Env3D& env = static_cast<const Env3D&>(envs.env(0));
  std::unique_ptr<StagedDir> staged;  // removed unless committed: no half-written episode
  json steps = json::array(), actions = json::array(), rewards = json::array();
  StepOutput last;
  double total = 0;
  EpisodeHooks hooks;
  hooks.on_start = [&](int, int64_t) {
    staged = std::make_unique<StagedDir>(o.dir);
    const fs::path& p = staged->path();
    write_file_atomic(p / "state.json", scene_3d_state_json(env.scene(), home_view(env)).dump(1) + "\n",
                      Sync::kByCaller);
    write_frames(env, p, 0);
    json ids0 = json::array();
    std::printf("seed %llu: %s (%s); actions: w/f forward, a/l left, d/r right, c choose%s\n",
                static_cast<unsigned long long>(o.seed), env.scene().goal.text.c_str(), env.scene().furniture.c_str(),
                o.quit_hint ? ", q quit" : "");
    std::printf("step 0: at (%.2f, %.2f) yaw %.0f, sees %s\n", env.agent().position[0], env.agent().position[1],
                env.yaw_deg(), visible_text(env, &ids0).c_str());
  };
  hooks.act = [&](const std::vector<int>&, std::vector<int>* out) { (*out)[0] = o.next_action(env); };
  hooks.on_step = [&](int, int64_t, int action, const StepOutput& out) {
    last = out;
    total += last.reward;
    write_frames(env, staged->path(), env.episode_steps());
    json ids = json::array();
    const std::string seen = visible_text(env, &ids);
    const std::string& name = env.spec().action_names[static_cast<size_t>(action)];
    actions.push_back(name);
    rewards.push_back(r4(last.reward));
    steps.push_back({{"step", env.episode_steps()},
                     {"action", name},
                     {"reward", r4(last.reward)},
                     {"position", json::array({r4(env.agent().position[0]), r4(env.agent().position[1])})},
                     {"yaw_deg", r4(env.yaw_deg())},
                     {"goal_distance", r4(env.goal_distance())},
                     {"visible_ids", ids},
                     {"done", last.done}});
    std::printf("step %d: %-12s reward %+.4f  at (%.2f, %.2f) yaw %.0f  sees %s\n", env.episode_steps(),
                name.c_str(), last.reward, env.agent().position[0], env.agent().position[1], env.yaw_deg(),
                seen.c_str());
    if (last.done) {
      const int chosen = env.chosen_id();
      const std::string what = last.truncated ? "step limit reached"
                               : chosen ? "chose " + env.world().info(chosen).category + "#" + std::to_string(chosen)
                                        : "nothing to choose within reach";
      std::printf("done: %s (%s), SPL %.3f\n", last.info.success ? "SUCCESS" : "FAILURE", what.c_str(),
                  last.info.spl);
    }
  };
  play_episodes(envs, 1, [&o](int64_t) { return o.seed; }, hooks);
  if (o.before_commit) o.before_commit();

  const Goal& g = env.scene().goal;
  const Vocabulary& vocab = env.spec().vocabulary;
  json episode = {
      {"format", "relnav-env3d-1"},
      {"seed", o.seed},
      {"goal",
       {{"text", g.text},
        {"relation", edge_type_name(g.relation)},
        {"relation_id", static_cast<int>(g.relation)},
        {"target", vocab.name(g.target_category)},
        {"target_id", g.target_category},
        {"reference", vocab.name(g.reference_category)},
        {"reference_id", g.reference_category}}},
      {"furniture", env.scene().furniture},
      {"target_body_id", env.scene().target_id},
      {"twin_body_id", env.scene().twin_id},
      {"max_episode_steps", o.task.episode_step_limit()},
      {"actions", actions},
      {"rewards", rewards},
      {"return", r4(total)},
      {"episode_steps", env.episode_steps()},
      {"done", env.done()},
      {"truncated", env.done() && last.truncated},
      {"success", env.done() && last.info.success},
      {"chosen_body_id", env.chosen_id()},
      {"spl", env.done() ? r4(last.info.spl) : 0.0},
      {"shortest_path", r4(env.shortest_path())},
      {"path_length", r4(env.path_length())},
      {"steps", steps}};
  if (env.config().explore) {
    episode["goal"]["room"] = vocab.name(g.room_category);
    episode["goal"]["room_id"] = g.room_category;
    episode["start_room"] = env.start_room();
    episode["target_room"] = env.target_room();
  }
  write_file_atomic(staged->path() / "episode.json", episode.dump(1) + "\n", Sync::kByCaller);
  staged->commit();
  std::printf("wrote %d step%s to %s\n", env.episode_steps() + 1, env.episode_steps() == 0 ? "" : "s",
              fs::absolute(o.dir).c_str());
}

}  // namespace relnav::experiments
