// Env3D, the 3D navigate-and-choose task on the standard scene, with its
// settings (Env3DConfig) and actions (Action3D). Its rules (actions, choose
// rule, rewards, solvability, threads) are specified in docs/task-3d.md.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "sim/env/env.h"
#include "sim/nav/nav_grid.h"
#include "sim/base/rng.h"
#include "sim/task3d/home_scene_3d.h"
#include "sim/task3d/scene_3d.h"

namespace relnav {

enum Action3D : int { kActForward = 0, kActTurnLeft = 1, kActTurnRight = 2, kActChoose = 3 };

struct Env3DConfig {
  Scene3DConfig scene;
  // The exploratory task (docs/task-explore.md): scenes are homes drawn by
  // `home` (scene keeps the camera, image size, object categories, physics and
  // placement settings; its furniture and distractor fields are unused).
  bool explore = false;
  HomeSceneConfig home;
  // The pre-mapped graph (the iGibson project's premap variants): every room,
  // piece of furniture and object but the target and the twin is in the
  // partial graph from the first step, as if mapped before; the target and
  // the twin join it when seen. Separates memory from perception.
  bool premap = false;
  // Doorway nodes (explore only): each doorway of a room the agent has stood
  // in joins the partial graph (all of them with premap), a room-type node of
  // category "doorway" with `contains` edges from the rooms it joins that
  // the graph holds: the graph as a map of the way between rooms.
  bool doorway_nodes = false;
  int max_episode_steps = 100;
  float move_step = 0.25f;        // metres per move_forward
  float turn_deg = 15.f;          // degrees per turn
  float agent_radius = 0.2f;      // metres; collision disc and NavGrid inflation
  float choose_radius = 1.0f;     // metres, agent centre to the chosen object's AABB (x-y)
  // Pixels a body needs in the segmentation to count as seen (partial graph,
  // choose), at 128 x 128; visible_pixel_threshold() scales it with the image area.
  int min_visible_pixels = 10;
  float success_reward = 10.f;
  float failure_penalty = 5.f;    // choosing the twin or nothing valid
  float timeout_penalty = 0.f;    // reaching the step limit
  float time_penalty = 0.01f;     // every step
  float shaping_scale = 1.f;      // times the decrease of the geodesic distance
  // Training curriculum (a reverse curriculum: success first, then the walk).
  // With this probability an episode starts at a random free cell within
  // curriculum_start_distance metres (geodesic) of the choose region, facing
  // the target (nearest reachable heading), instead of the standard start.
  // The draw comes from the episode seed. evaluate() always uses 0.
  float curriculum_start_prob = 0.f;
  float curriculum_start_distance = 0.5f;
  // A far curriculum start besides (the exploratory task's long walks): with
  // this probability (drawn from the same number as the near one's, so the
  // two add up to at most 1) an episode starts at a random free cell within
  // its own distance, drawn uniformly in [0, curriculum_far_distance] so that
  // near starts stay common, facing a random heading (facing the target
  // from afar would show the way through walls). evaluate() uses 0.
  float curriculum_far_prob = 0.f;
  float curriculum_far_distance = 20.f;
  // Added on the step the agent first stands in a room of the home it has not
  // stood in this episode (the start's excluded): a reward for exploring.
  float room_reward = 0.f;
  // Episode seeds s with the same s / episodes_per_scene share one generated
  // scene (its witness included); each draws its own start as above, so an
  // episode stays a function of its seed. BatchedEnv hands such seeds out in
  // runs of this length. Evaluation uses 1 (a scene per episode).
  int episodes_per_scene = 1;
  float nav_cell = 0.05f;         // NavGrid cell, metres
  float collision_substep = 0.01f;  // a move advances in steps of at most this many metres

  int visible_pixel_threshold() const;
  void validate() const;  // std::invalid_argument naming the bad field
};

EnvSpec env_3d_spec(const Env3DConfig& cfg);

// The pose that proves an episode solvable (see above).
struct Witness3D {
  Vec3f position{0, 0, 0};
  double yaw_deg = 0;
  float distance = 0;     // straight-line, from the start (x-y)
  int target_pixels = 0;  // seen from there
  int candidates = 0;     // viewpoints rendered before it was found
};

// Headings in degrees about +z, as the agent keeps them.
double wrap_deg(double deg);  // into (-180, 180]
// The reachable heading (a multiple of `turn` from the start's) nearest `deg`.
double lattice_heading(double deg, double turn);
double heading_to(const Vec3f& from, const Vec3f& to);  // x-y direction from `from` to `to`

class Env3D final : public Env {
 public:
  explicit Env3D(const Env3DConfig& cfg);  // validates cfg

  const EnvSpec& spec() const override { return spec_; }
  // Generates and settles the scene of `seed` (sim/task3d/scene_3d.h; the
  // one already there when episodes_per_scene groups the two seeds), puts the
  // agent at its start and renders the first observation.
  const Observation& reset(uint64_t seed) override;
  StepOutput step(int action) override;
  const Observation& observation() const override { return obs_; }

  const Env3DConfig& config() const { return cfg_; }
  // The scene; its agent and camera follow the agent's current pose.
  const Scene3D& scene() const { return cur_.scene; }
  const World3D& world() const { return *cur_.scene.world; }
  const AgentPose3& agent() const { return cur_.scene.agent; }
  double yaw_deg() const { return yaw_deg_; }  // heading in degrees, (-180, 180]
  // The home of an exploratory episode (its rooms, doorways and walls), the
  // rooms of the start and the target; empty / -1 for the directed task.
  const HomeLayout& home() const { return cur_.layout; }
  int start_room() const { return cur_.start_room; }
  int target_room() const { return cur_.target_room; }
  // Whether the partial graph holds room `index` (the agent has been in it or
  // seen something in it; the directed task's one room from the start).
  bool room_seen(int index) const;
  // The full ground-truth scene graph seen from the current pose.
  SceneGraph full_graph() const;
  // The last render's segmentation (body ids, 0 = nothing) and pixels per body
  // id in it (index = id).
  const ImageU16& segmentation() const { return view_.seg; }
  const std::vector<int>& pixel_counts() const { return pixels_; }
  // Bodies that have entered the partial graph this episode (index = id).
  bool seen(int body_id) const;

  const NavGrid& nav_grid() const { return *cur_.grid; }
  // Geodesic distance field to the choose region (NavGrid layout) and its value
  // at the agent now.
  const std::vector<float>& goal_field() const { return cur_.field; }
  float goal_distance() const;
  // Whether `position` (x-y, z ignored) keeps the agent's disc clear of
  // furniture footprints and walls.
  bool collision_free(const Vec3f& position) const;
  // Where move_forward from `from` along `heading_deg` ends: sub-steps of at
  // most collision_substep, stopping at the last collision-free one. The
  // step's own move model, for planners.
  Vec3f move_end(const Vec3f& from, double heading_deg) const;

  // Pixels body `body_id` would cover seen from `pose` (a render; no state
  // changes). For oracles and tools.
  int pixels_from(const AgentPose3& pose, int body_id) const;
  // The body choose would pick now (0: none qualifies), and from `pose` (a
  // render; no state changes).
  int choice_now() const { return choose_target(); }
  int choice_from(const AgentPose3& pose) const;
  // This episode's certificate of solvability.
  const Witness3D& witness() const { return cur_.witness; }

  uint64_t episode_seed() const { return episode_seed_; }
  // The seed the current scene was generated from (the episode seed rounded
  // down to a multiple of episodes_per_scene).
  uint64_t scene_seed() const { return cur_.seed; }
  // Scenes this env has generated (a scene kept for its run is not counted again).
  int64_t scenes_generated() const { return scenes_generated_; }
  int episode_steps() const { return steps_; }
  double path_length() const { return path_length_; }
  double shortest_path() const { return shortest_path_; }
  bool done() const { return !active_; }
  // The body the last choose picked, 0 when none qualified or not chosen yet.
  int chosen_id() const { return chosen_id_; }

  // Teleports the agent (tools and tests): no step, no path length, no reward.
  // The view, seen set and partial graph update as after a step. Throws
  // std::invalid_argument where the disc would collide, std::logic_error when
  // no episode is running.
  void set_agent_pose(const AgentPose3& pose);

 private:
  // A scene and what stays fixed in it: the current one, and those kept while
  // other seed runs play (episodes_per_scene runs are handed out interleaved,
  // BatchedEnv).
  struct SceneState {
    uint64_t seed = 0;
    Scene3D scene;                  // its agent and camera follow the agent's current pose
    std::vector<Body3> bodies;      // World3D::graph_bodies()
    std::vector<Contact3> contacts;
    std::vector<Rect2> obstacles;   // furniture footprints, and a home's walls
    HomeLayout layout;              // a home's plan (explore); empty otherwise
    std::vector<Body3> doorways;    // with doorway nodes: its doorways as graph bodies, in layout.doors' order
    int start_room = -1, target_room = -1;
    Rect2 bounds;                   // the room's interior
    std::unique_ptr<NavGrid> grid;
    std::vector<float> field;
    Witness3D witness;
    AgentPose3 standard_start;      // the scene's own start
  };
  // Makes the scene of `scene_seed` current: kept, parked or generated.
  void use_scene(uint64_t scene_seed);
  // Generates and settles the scene of `scene_seed` and reads what stays
  // fixed in it (grid, field, witness, bodies, contacts).
  void generate(uint64_t scene_seed);
  void set_pose(const Vec3f& position, double yaw_deg);
  // A curriculum start: a random free cell within `reach` of the choose
  // region, facing the target or a random heading.
  void start_near_target(Rng* rng, const Vec3f& target_centre, float reach, bool face_target);
  // Whether the agent's disc reaches into room `r` (in a doorway, both rooms).
  bool stands_in_room(size_t r) const;
  // Marks the rooms the agent stands in; how many of them are new. With
  // doorway nodes, a new room's doorways join the graph's bodies.
  int enter_rooms();
  void render_and_observe();
  int choose_target() const;
  // Builds the grid, field and obstacles of `sc` and finds its witness: "" or
  // why there is none.
  std::string prepare(const Scene3D& sc, const std::vector<Rect2>& walls);
  // Marks the rooms the agent stands in or has seen a body in; true when one
  // is new.
  bool see_rooms();
  // The bodies the partial graph holds: the rooms seen and the bodies seen;
  // with doorway nodes, the doorways of the rooms entered.
  void collect_seen_bodies();
  // The choose rule over `pixels` (index = body id) at (x, y).
  int choose_rule(const Scene3D& sc, const std::vector<int>& pixels, float x, float y) const;

  Env3DConfig cfg_;
  EnvSpec spec_;
  SceneState cur_;
  Observation obs_;
  RenderOutput view_;
  std::vector<int> pixels_;
  std::vector<uint8_t> seen_;       // index = body id
  std::vector<uint8_t> rooms_seen_; // index = room (the first graph bodies)
  std::vector<uint8_t> rooms_entered_;  // index = room; the agent has stood in it
  std::vector<Body3> seen_bodies_;  // the room and the seen ones, in graph_bodies order
  double yaw_deg_ = 0;
  uint64_t episode_seed_ = 0;
  std::vector<SceneState> parked_;  // at most episodes_per_scene - 1, oldest first
  int64_t scenes_generated_ = 0;
  int steps_ = 0;
  double path_length_ = 0, shortest_path_ = 0;
  int chosen_id_ = 0;
  bool active_ = false;
};

}  // namespace relnav
