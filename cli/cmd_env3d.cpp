// relnav env3d: play one episode of the 3D navigate-and-choose task from the
// terminal (interactive), from a scripted action list, or by the oracle, and
// write every step's frames and the episode record.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/scene3d_flags.h"
#include "sim/io/graph_json.h"
#include "sim/io/graph_picture.h"
#include "sim/env/episode_loop.h"
#include "sim/task3d/env_3d.h"
#include "sim/task3d/oracle_3d.h"
#include "sim/io/episode_io_2d.h"
#include "sim/io/episode_io_3d.h"
#include "sim/io/file_io.h"

namespace relnav::cli {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

struct Env3DArgs {
  uint64_t seed = 0;
  std::string out;
  std::string actions;
  bool actions_given = false;
  bool interactive = false;
  bool oracle = false;
  std::string furniture = "random";
  int distractors = Scene3DConfig().num_distractors;
  int width = 128, height = 128;
  int max_steps = Env3DConfig().max_episode_steps;
};

// One action name or letter; -1 when unknown. Letters follow both the flag's
// f/l/r/c and the keyboard's w/a/d.
int parse_action(const std::string& s) {
  if (s == "f" || s == "w" || s == "forward" || s == "move_forward") return kActForward;
  if (s == "l" || s == "a" || s == "left" || s == "turn_left") return kActTurnLeft;
  if (s == "r" || s == "d" || s == "right" || s == "turn_right") return kActTurnRight;
  if (s == "c" || s == "choose") return kActChoose;
  return -1;
}

std::vector<int> parse_action_list(const std::string& list) {
  std::vector<int> out;
  std::string tok;
  auto flush = [&] {
    if (tok.empty()) return;
    const int a = parse_action(tok);
    if (a < 0)
      throw std::invalid_argument("--actions: unknown action '" + tok +
                                  "' (f/forward, l/left, r/right, c/choose, comma-separated)");
    out.push_back(a);
    tok.clear();
  };
  for (char c : list) {
    if (c == ',' || c == ' ') flush();
    else tok += c;
  }
  flush();
  if (out.empty()) throw std::invalid_argument("--actions: no actions given");
  return out;
}

double r4(double v) { return std::round(v * 1e4) / 1e4; }

// "shelf#6 cup#8": what the agent sees enough of now, by category and body id
// (names would give the target away).
std::string visible_text(const Env3D& env, json* ids) {
  const int thr = env.config().visible_pixel_threshold();
  std::string s;
  for (const BodyState& b : env.world().bodies()) {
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
  write_file_atomic(d / "rgb.png", encode_png_rgb(obs.rgb));
  write_file_atomic(d / "depth.png", encode_png_u16(depth_to_millimetres(depth)));
  write_file_atomic(d / "seg.png", encode_png_u16(env.segmentation()));
  write_file_atomic(d / "graph.json", graph_to_json(obs.graph, vocabulary_3d()).dump(1) + "\n");
  write_file_atomic(d / "graph.png", render_graph_png(obs.graph, vocabulary_3d()));
  write_file_atomic(d / "topdown.png", encode_png_rgb(render_topdown_3d(env.scene())));
}

// Refuses to replace a folder that is not an earlier env3d episode: --out names
// the episode folder itself, and replacing it deletes what was there.
void check_out_dir(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    ensure_writable_dir(dir.has_parent_path() ? dir.parent_path() : fs::path("."));
    return;
  }
  if (!fs::is_directory(dir, ec)) throw std::runtime_error("--out " + dir.string() + " is not a directory");
  if (!fs::is_empty(dir, ec) && !fs::exists(dir / "episode.json", ec))
    throw std::runtime_error("--out " + dir.string() +
                             " is not empty and holds no episode.json: refusing to replace it");
  ensure_writable_dir(dir.has_parent_path() ? dir.parent_path() : fs::path("."));
}

void run_env3d(const Env3DArgs& a) {
  // Check every flag before anything touches the disk.
  const int modes = int(a.actions_given) + int(a.interactive) + int(a.oracle);
  if (modes != 1) throw std::invalid_argument("give exactly one of --actions, --interactive, --oracle");
  std::vector<int> script;
  if (a.actions_given) script = parse_action_list(a.actions);
  check_scene3d_flags(a.furniture, a.distractors, a.width, a.height);
  if (a.max_steps < 1)
    throw std::invalid_argument("--max-steps must be at least 1, got " + std::to_string(a.max_steps));
  Env3DConfig cfg;
  cfg.scene.furniture = a.furniture;
  cfg.scene.num_distractors = a.distractors;
  cfg.scene.width = a.width;
  cfg.scene.height = a.height;
  cfg.max_episode_steps = a.max_steps;
  cfg.validate();
  fs::path dir(a.out);
  if (!dir.has_filename()) dir = dir.parent_path();  // "runs/ep/" names runs/ep
  if (dir.empty() || dir.filename() == "." || dir.filename() == "..")
    throw std::invalid_argument("--out must name a folder, got '" + a.out + "'");
  check_out_dir(dir);

  BatchedEnv envs(1, [&cfg](int) { return std::make_unique<Env3D>(cfg); }, 0, 1, kManualReset);
  const Env3D& env = static_cast<const Env3D&>(envs.env(0));
  std::unique_ptr<StagedDir> staged;  // removed unless committed: no half-written episode
  json steps = json::array(), actions = json::array(), rewards = json::array();
  StepOutput last;
  double total = 0;
  Oracle3D oracle;
  size_t next = 0;
  EpisodeHooks hooks;
  hooks.on_start = [&](int, int64_t) {
    staged = std::make_unique<StagedDir>(dir);
    const fs::path& p = staged->path();
    write_file_atomic(p / "state.json", scene_3d_state_json(env.scene()).dump(1) + "\n");
    write_frames(env, p, 0);
    json ids0 = json::array();
    std::printf("seed %llu: %s (%s); actions: w/f forward, a/l left, d/r right, c choose%s\n",
                static_cast<unsigned long long>(a.seed), env.scene().goal.text.c_str(), env.scene().furniture.c_str(),
                a.interactive ? ", q quit" : "");
    std::printf("step 0: at (%.2f, %.2f) yaw %.0f, sees %s\n", env.agent().position[0], env.agent().position[1],
                env.yaw_deg(), visible_text(env, &ids0).c_str());
  };
  hooks.act = [&](const std::vector<int>&, std::vector<int>* out) {
    int action = kStopEpisode;
    if (a.interactive) {
      while (true) {
        std::printf("> ");
        std::fflush(stdout);
        std::string line;
        if (!std::getline(std::cin, line)) break;  // end of input: stop like q
        const size_t b = line.find_first_not_of(" \t\r"), e = line.find_last_not_of(" \t\r");
        line = b == std::string::npos ? "" : line.substr(b, e - b + 1);
        if (line == "q" || line == "quit") break;
        action = parse_action(line);
        if (action >= 0) break;
        std::printf("unknown command '%s': w forward, a left, d right, c choose, q quit\n", line.c_str());
        action = kStopEpisode;
      }
    } else if (a.oracle) {
      action = oracle.act(env);
    } else if (next < script.size()) {
      action = script[next++];
    }
    (*out)[0] = action;
  };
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
                               : chosen ? "chose " + env.world().body(chosen).category + "#" + std::to_string(chosen)
                                        : "nothing to choose within reach";
      std::printf("done: %s (%s), SPL %.3f\n", last.info.success ? "SUCCESS" : "FAILURE", what.c_str(),
                  last.info.spl);
    }
  };
  play_episodes(envs, 1, [&a](int64_t) { return static_cast<uint64_t>(a.seed); }, hooks);
  if (a.actions_given && next < script.size())
    throw std::invalid_argument("--actions: the episode ended after action " + std::to_string(next) + " of " +
                                std::to_string(script.size()));

  const Goal& g = env.scene().goal;
  const json episode = {
      {"format", "relnav-env3d-1"},
      {"seed", a.seed},
      {"goal",
       {{"text", g.text},
        {"relation", edge_type_name(g.relation)},
        {"relation_id", static_cast<int>(g.relation)},
        {"target", vocabulary_3d().name(g.target_category)},
        {"target_id", g.target_category},
        {"reference", vocabulary_3d().name(g.reference_category)},
        {"reference_id", g.reference_category}}},
      {"furniture", env.scene().furniture},
      {"target_body_id", env.scene().target_id},
      {"twin_body_id", env.scene().twin_id},
      {"max_episode_steps", cfg.max_episode_steps},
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
  write_file_atomic(staged->path() / "episode.json", episode.dump(1) + "\n");
  staged->commit();
  std::printf("wrote %d step%s to %s\n", env.episode_steps() + 1, env.episode_steps() == 0 ? "" : "s",
              fs::absolute(dir).c_str());
}

}  // namespace

void add_env3d_command(CLI::App& app) {
  auto args = std::make_shared<Env3DArgs>();
  CLI::App* c = app.add_subcommand("env3d", "Play one 3D navigate-and-choose episode and write its frames");
  c->add_option("--seed", args->seed, "Episode seed");
  c->add_option("--out", args->out, "Episode folder (step_###/ frames, episode.json)")->required();
  c->add_option_function<std::string>(
      "--actions",
      [args](const std::string& s) {
        args->actions = s;
        args->actions_given = true;
      },
      "Scripted actions, e.g. \"f,f,l,r,c\" (f forward, l left, r right, c choose)");
  c->add_flag("--interactive", args->interactive, "Read w/a/d/c/q commands from stdin, one per line");
  c->add_flag("--oracle", args->oracle, "Let the privileged oracle play");
  c->add_option("--furniture", args->furniture, "shelf, cabinet, table or random");
  c->add_option("--distractors", args->distractors, "Number of distractor objects");
  c->add_option("--width", args->width, "Image width in pixels");
  c->add_option("--height", args->height, "Image height in pixels");
  c->add_option("--max-steps", args->max_steps, "Step limit of the episode");
  c->callback([args] { run_env3d(*args); });
}

}  // namespace relnav::cli
