// relnav env3d: play one episode of the 3D navigate-and-choose task from the
// terminal (interactive), from a scripted action list, or by the oracle, and
// write every step's frames and the episode record.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/number_flags.h"
#include "cli/scene3d_flags.h"
#include "experiments/play_3d.h"
#include "sim/env/episode_loop.h"
#include "sim/base/file_io.h"
#include "sim/task3d/env_3d.h"
#include "sim/task3d/oracle_3d.h"

namespace relnav::cli {

namespace {

namespace fs = std::filesystem;

struct Env3DArgs {
  std::string task = "3d", rooms;
  uint64_t seed = 0;
  std::string out;
  std::string actions;
  bool actions_given = false;
  bool interactive = false;
  bool oracle = false;
  std::string furniture = "random";
  int distractors = 0;
  bool distractors_given = false;  // else the task's own default
  int width = 128, height = 128;
  int max_steps = 0;
  bool max_steps_given = false;  // else the task's own limit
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
  TaskConfig task = scene_task(a.task, a.furniture, a.distractors_given ? std::optional<int>(a.distractors) : std::nullopt,
                               a.rooms, a.width, a.height);
  if (a.max_steps_given && a.max_steps < 1)
    throw std::invalid_argument("--max-steps must be at least 1, got " + std::to_string(a.max_steps));
  if (a.max_steps_given) task.max_episode_steps = a.max_steps;
  fs::path dir(a.out);
  if (!dir.has_filename()) dir = dir.parent_path();  // "runs/ep/" names runs/ep
  if (dir.empty() || dir.filename() == "." || dir.filename() == "..")
    throw std::invalid_argument("--out must name a folder, got '" + a.out + "'");
  check_out_dir(dir);

  experiments::PlayOptions3D o;
  o.task = task;
  o.seed = a.seed;
  o.dir = dir;
  o.quit_hint = a.interactive;
  Oracle3D oracle;
  size_t next = 0;
  o.next_action = [&](const Env3D& env) {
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
    return action;
  };
  o.before_commit = [&] {
    if (a.actions_given && next < script.size())
      throw std::invalid_argument("--actions: the episode ended after action " + std::to_string(next) + " of " +
                                  std::to_string(script.size()));
  };
  experiments::play_episode_3d(o);
}

}  // namespace

void add_env3d_command(CLI::App& app) {
  auto args = std::make_shared<Env3DArgs>();
  CLI::App* c = app.add_subcommand("env3d", "Play one 3D navigate-and-choose episode and write its frames");
  c->add_option("--task", args->task, "3d (one room, the default) or explore (a home of several rooms)");
  add_number_option(c, "--seed", &args->seed, "Episode seed");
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
  c->add_option("--furniture", args->furniture, "shelf, cabinet, table or random (3d)");
  CLI::Option* distractors =
      add_number_option(c, "--distractors", &args->distractors, "Number of distractor objects (default: 3d 4, explore 8)");
  c->add_option("--rooms", args->rooms, "explore: the home's room count, MIN:MAX or N (default 4:6)");
  add_number_option(c, "--width", &args->width, "Image width in pixels");
  add_number_option(c, "--height", &args->height, "Image height in pixels");
  CLI::Option* max_steps =
      add_number_option(c, "--max-steps", &args->max_steps, "Step limit of the episode (default: 3d 100, explore 500)");
  c->callback([args, max_steps, distractors] {
    args->max_steps_given = max_steps->count() > 0;
    args->distractors_given = distractors->count() > 0;
    run_env3d(*args);
  });
}

}  // namespace relnav::cli
