// relnav record: flags to a RecordPlan (experiments/record.h), every check
// before anything is written.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "cli/commands.h"
#include "cli/number_flags.h"
#include "cli/scene3d_flags.h"
#include "experiments/record.h"
#include "policy/checkpoint.h"
#include "policy/train_config.h"
#include "sim/base/system_memory.h"

namespace relnav::cli {

namespace {

using namespace experiments;


namespace fs = std::filesystem;

struct RecordArgs {
  std::string task = task_name(TaskConfig().kind), checkpoint, policy, out, frames_dir, distractors, dummy_types, furniture,
      rooms;
  long long seed = 0;
  int episodes = 4;
  double fps = 10, hold = 1.0;
  int width = 0, height = 0, max_steps = 0;
  bool sample = false;
  // Which of the task-specific flags were typed (a default must not count).
  bool has_distractors = false, has_dummy_types = false, has_furniture = false, has_width = false,
       has_height = false, has_max_steps = false, has_rooms = false;
};

// A checkpoint records the task it learned; playing it on the other one is a user error.
void check_checkpoint_task(const RecordArgs& a, const TrainConfig& cfg) {
  const std::string trained = task_name(cfg.task.kind);
  if (trained != a.task)
    throw std::invalid_argument("--checkpoint " + a.checkpoint + " was trained on the " + trained +
                                " task, not --task " + a.task + " (record it with --task " + trained + ")");
}

// The options every plan shares.
RecordPlan common_plan(const RecordArgs& a) {
  RecordPlan p;
  p.policy = a.policy;
  p.sample = a.sample;
  p.seed = static_cast<uint64_t>(a.seed);
  p.episodes = a.episodes;
  p.fps = a.fps;
  p.hold = a.hold;
  p.out = a.out;
  p.frames_dir = a.frames_dir;
  return p;
}

RecordPlan plan_2d(const RecordArgs& a) {
  for (auto [given, flag] : {std::pair<bool, const char*>{a.has_furniture, "--furniture"},
                             {a.has_max_steps, "--max-steps"}, {a.has_width, "--width"}, {a.has_height, "--height"},
                             {a.has_rooms, "--rooms"}})
    if (given) throw std::invalid_argument(std::string(flag) + " applies to --task 3d and explore only");
  TrainConfig cfg;
  LoadedCheckpoint ck;
  if (!a.checkpoint.empty()) {
    ck = load_checkpoint(a.checkpoint);
    cfg = ck.meta.config;
    check_checkpoint_task(a, cfg);
  }
  if (a.has_distractors) set_config_value(&cfg, "distractors", a.distractors);
  if (a.has_dummy_types) set_config_value(&cfg, "dummy_types", a.dummy_types);
  cfg.task.validate();
  RecordPlan p = common_plan(a);
  p.checkpoint = std::move(ck);
  p.task = cfg.task.for_evaluation();
  return p;
}

// The 3D scene takes one distractor count: "N" or "N:N", parsed as the
// training config parses it (parse_distractor_range).
int parse_count(const std::string& flag, const std::string& task, const std::string& v) {
  int lo = 0, hi = 0;
  try {
    parse_distractor_range(v, &lo, &hi);
  } catch (const std::invalid_argument&) {
    lo = -1;
  }
  if (lo != hi || lo < 0) throw std::invalid_argument(flag + " for --task " + task + " takes one count N, got '" + v + "'");
  return lo;
}

RecordPlan plan_3d(const RecordArgs& a, const TaskConfig& requested) {
  if (a.has_dummy_types) throw std::invalid_argument("--dummy-types applies to --task 2d only");
  TrainConfig cfg;
  cfg.task = requested;
  LoadedCheckpoint ck;
  if (!a.checkpoint.empty()) {
    cfg = read_checkpoint_meta(a.checkpoint).config;  // the task first: no model built for the wrong one
    check_checkpoint_task(a, cfg);
  }
  const Env3DConfig env_cfg = cfg.task.env_3d();
  const Scene3DConfig& scene = env_cfg.scene;
  if (a.has_rooms && !env_cfg.explore) throw std::invalid_argument("--rooms applies to --task explore only");
  const int distractors = a.has_distractors ? parse_count("--distractors", a.task, a.distractors)
                          : env_cfg.explore ? env_cfg.home.num_distractors
                                            : scene.num_distractors;
  const std::string furniture = a.has_furniture ? a.furniture : scene.furniture;
  const int width = a.has_width ? a.width : scene.width, height = a.has_height ? a.height : scene.height;
  check_scene3d_flags(furniture, distractors, width, height, env_cfg.explore);
  if (a.has_rooms) set_rooms_flag(&cfg.task, a.rooms);
  // The network was built for its training image size.
  if (!a.checkpoint.empty() && (width != scene.width || height != scene.height))
    throw std::invalid_argument("--width/--height: the checkpoint was trained on " + std::to_string(scene.width) +
                                "x" + std::to_string(scene.height) + " images");
  if (a.has_max_steps && a.max_steps < 1)
    throw std::invalid_argument("--max-steps must be at least 1, got " + std::to_string(a.max_steps));
  cfg.task.distractors = std::to_string(distractors);
  cfg.task.nav3d.scene.furniture = furniture;
  cfg.task.width = width;
  cfg.task.height = height;
  if (a.has_max_steps) cfg.task.max_episode_steps = a.max_steps;
  // Videos show the episodes evaluation plays.
  const TaskConfig task = cfg.task.for_evaluation();
  task.validate();
  if (!a.checkpoint.empty()) ck = load_checkpoint(a.checkpoint);
  RecordPlan p = common_plan(a);
  p.task = task;
  p.checkpoint = std::move(ck);
  return p;
}

// The task --task names, with its defaults.
TaskConfig requested_task(const std::string& name) {
  TaskConfig task;
  try {
    task.kind = parse_task_kind(name);
  } catch (const std::invalid_argument& e) {
    const std::string why = e.what();
    throw std::invalid_argument("--task: " + why.substr(why.find("unknown task")));
  }
  return task;
}

void run_record(const RecordArgs& a) {
  const TaskConfig requested = requested_task(a.task);
  if (a.checkpoint.empty() == a.policy.empty())
    throw std::invalid_argument("give exactly one of --checkpoint and --policy");
  if (!a.policy.empty() && a.policy != "random" && a.policy != "oracle")
    throw std::invalid_argument("--policy must be random or oracle, got '" + a.policy + "'");
  if (a.sample && !a.policy.empty())
    throw std::invalid_argument("--sample applies to a checkpoint's policy, not --policy");
  if (a.episodes < 1) throw std::invalid_argument("--episodes must be at least 1");
  if (!(a.fps >= 1 && a.fps <= 120)) throw std::invalid_argument("--fps must be in 1..120");
  if (!(a.hold > 0 && a.hold <= 10)) throw std::invalid_argument("--hold must be in (0, 10] seconds");
  if (a.seed < 0 || a.seed >= (1ll << 31)) throw std::invalid_argument("--seed must be in 0..2^31-1");
  if (fs::path(a.out).extension() != ".mp4") throw std::invalid_argument("--out must name an .mp4 file");
  RecordPlan plan = requested.has_navigation() ? plan_3d(a, requested) : plan_2d(a);
  // One env plays the episodes; its frames are what can grow.
  check_memory_fits(env_memory_estimate(plan.task.spec()), "this recording needs", "",
                    "; lower --width/--height");
  record_video(std::move(plan));
}

}  // namespace

void add_record_command(CLI::App& app) {
  auto a = std::make_shared<RecordArgs>();
  CLI::App* c = app.add_subcommand("record", "Record a video (H.264 MP4) of a policy playing held-out episodes");
  c->add_option("--task", a->task, "Task: 2d, 3d or explore");
  c->add_option("--checkpoint", a->checkpoint, "checkpoint.pt of a training run");
  c->add_option("--policy", a->policy, "Instead of a checkpoint: random or oracle");
  add_number_option(c, "--seed", &a->seed, "Evaluation seed of the episodes");
  add_number_option(c, "--episodes", &a->episodes, 1, static_cast<int>(kMaxRecordEpisodes), "Number of episodes");
  add_number_option(c, "--fps", &a->fps, "Frame rate (3D: one frame per step)");
  add_number_option(c, "--hold", &a->hold, "Seconds each state is shown (3D: the first and last of each episode)");
  c->add_option("--distractors", a->distractors, "Override the distractors: 2D a range MIN:MAX, 3D and explore a count N");
  c->add_option("--rooms", a->rooms, "explore: the home's room count, MIN:MAX or N");
  c->add_option("--dummy-types", a->dummy_types, "2D: override the dummy types");
  c->add_option("--furniture", a->furniture, "3D: shelf, cabinet, table or random");
  add_number_option(c, "--width", &a->width, "3D: image width in pixels (a checkpoint keeps its own)");
  add_number_option(c, "--height", &a->height, "3D: image height in pixels (a checkpoint keeps its own)");
  add_number_option(c, "--max-steps", &a->max_steps, "3D: step limit of an episode");
  c->add_flag("--sample", a->sample,
              "Sample a checkpoint's actions instead of taking the most likely (as eval --sample)");
  c->add_option("--frames-dir", a->frames_dir, "Also write every frame as a PNG here");
  c->add_option("--out", a->out, "Video file (.mp4)")->required();
  c->callback([a, c] {
    a->has_distractors = c->count("--distractors") > 0;
    a->has_dummy_types = c->count("--dummy-types") > 0;
    a->has_furniture = c->count("--furniture") > 0;
    a->has_width = c->count("--width") > 0;
    a->has_height = c->count("--height") > 0;
    a->has_max_steps = c->count("--max-steps") > 0;
    a->has_rooms = c->count("--rooms") > 0;
    run_record(*a);
  });
}

}  // namespace relnav::cli
