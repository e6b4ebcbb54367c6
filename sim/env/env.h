// The common environment API. The 2D choice task and the 3D navigate-and-choose
// task both implement Env; BatchedEnv steps many of them on a thread pool.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "graph/scene_graph.h"
#include "sim/env/image.h"

namespace relnav {

struct Goal {
  EdgeType relation = EdgeType::kAbove;
  int target_category = 0;     // e.g. circle, bowl
  int reference_category = 0;  // e.g. rectangle, shelf
  int room_category = -1;      // the exploratory task's room type (vocabulary_home()); -1 elsewhere
  std::string text;            // "circle above rectangle"
};

struct Observation {
  ImageU8 rgb;      // H x W x 3
  ImageF32 depth;   // H x W, metres; empty where the task has no depth
  SceneGraph graph; // what the agent knows (partial in 3D)
  Goal goal;
};

// Fixed facts about a task: what the policy is built for.
struct EnvSpec {
  std::string task;                       // "2d", "3d"
  int width = 0, height = 0;
  bool has_depth = false;
  std::vector<std::string> action_names;  // index = action id
  Vocabulary vocabulary;                  // node categories
  int max_episode_steps = 1;
  // Consecutive episode seeds s with the same s / episodes_per_scene share a
  // scene (the env generates it once); BatchedEnv draws seeds in such runs.
  int episodes_per_scene = 1;
  // The agent moves through a world before it chooses (SPL, geodesic
  // shaping, outcomes such as the step limit); false for a one-step choice.
  bool has_navigation = false;
  // Bounds on any observation's scene graph (padded arrays, Python spaces).
  int max_nodes = 0, max_edges = 0;
  // The goal names a room too (Goal::room_category; the exploratory task).
  bool goal_has_room = false;
  int num_actions() const { return static_cast<int>(action_names.size()); }
};

// How an episode ended: its target chosen, a look-alike in another relation
// (the twin), nothing within reach, or the step limit. kNone until done.
enum class Outcome : int { kNone = -1, kTarget = 0, kTwin, kNothing, kStepLimit };
inline constexpr int kNumOutcomes = 4;

struct EpisodeInfo {
  bool success = false;     // meaningful once done
  Outcome outcome = Outcome::kNone;  // set by every task on the episode's last step
  int correct_action = -1;  // for single-choice tasks; -1 where not defined
  int episode_steps = 0;
  int num_distractors = 0;
  uint64_t episode_seed = 0;
  // Navigation tasks (3D); 0 elsewhere. SPL (Anderson et al. 2018), the
  // geodesic start-to-goal distance and the distance actually moved, metres.
  double spl = 0;
  double shortest_path = 0;
  double path_length = 0;
  // The exploratory task: the rooms the agent has stood in this episode (its
  // start's included), and whether the goal's room is one of them; 0 and
  // false elsewhere.
  int rooms_entered = 0;
  bool goal_room_entered = false;
};

struct StepOutput {
  const Observation* observation = nullptr;  // owned by the env, valid until its next call
  float reward = 0.f;
  bool done = false;
  bool truncated = false;  // done because of the step limit
  EpisodeInfo info;
};

class Env {
 public:
  virtual ~Env() = default;
  virtual const EnvSpec& spec() const = 0;
  // Starts an episode fully determined by `seed`.
  virtual const Observation& reset(uint64_t seed) = 0;
  // Throws std::invalid_argument for an action outside the spec, std::logic_error
  // when called before reset or after the episode ended.
  virtual StepOutput step(int action) = 0;
  virtual const Observation& observation() const = 0;
  // Where the env draws its RGB frames from its next reset on: height x width
  // x 3 bytes the caller owns (a slot of a batch array), drawn there instead of
  // into observation().rgb, which stays empty; nullptr: back to its own buffer
  // from the next reset. Returns false, changing nothing, where the env
  // cannot.
  virtual bool set_rgb_target(uint8_t* rgb) {
    (void)rgb;
    return false;
  }
};

// Roughly what one env of `spec` holds in memory, in bytes: its frames and,
// for navigation, its world, meshes and nav grid. What settings that multiply
// envs are checked against (train, eval, the Python vector env).
inline double env_memory_estimate(const EnvSpec& spec) {
  const double pixels = static_cast<double>(spec.width) * spec.height;
  return spec.has_navigation ? pixels * 32 + 48.0 * (1 << 20) : pixels * 12 + (1 << 20);
}

}  // namespace relnav
