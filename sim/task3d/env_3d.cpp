#include "sim/task3d/env_3d.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace relnav {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kWitnessSlack = 0.15f;     // metres about the witness that must work too
constexpr uint64_t kCurriculumStream = 0xC1A551C;  // derive_seed stream of the curriculum start

// One renderer per thread and image size: an OSMesa context is current on one
// thread only, and BatchedEnv may step an env from any of its pool threads.
// Created on first use; destroyed when its thread exits.
WorldRenderer& thread_renderer(int width, int height) {
  thread_local std::vector<std::pair<std::array<int, 2>, std::unique_ptr<WorldRenderer>>> renderers;
  for (auto& [size, r] : renderers)
    if (size[0] == width && size[1] == height) return *r;
  renderers.emplace_back(std::array<int, 2>{width, height}, std::make_unique<WorldRenderer>(width, height));
  return *renderers.back().second;
}

// Pixels per body id in a segmentation (index = id; ids above n ignored).
void count_pixels(const ImageU16& seg, int n, std::vector<int>* pixels) {
  pixels->assign(static_cast<size_t>(n) + 1, 0);
  for (uint16_t id : seg.data)
    if (id <= n) ++(*pixels)[id];
}

// Pixels per body id of `world` seen by the agent camera at `pose` (on the
// floor), for renders that change no state (witness search, oracles).
void pixels_seen_from(const World3D& world, const AgentPose3& pose, const Scene3DConfig& scene,
                      std::vector<int>* pixels) {
  AgentPose3 p = pose;
  p.position[2] = 0.f;
  thread_local ImageU16 seg;  // reused: these renders come many at a time
  thread_renderer(scene.width, scene.height).render_ids(world, agent_camera(p, scene), &seg);
  count_pixels(seg, world.num_bodies(), pixels);
}

}  // namespace

// Whole-degree turns stay exact in double.
double wrap_deg(double d) {
  d = std::fmod(d, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

double lattice_heading(double deg, double turn) { return wrap_deg(std::round(deg / turn) * turn); }

double heading_to(const Vec3f& from, const Vec3f& to) {
  return std::atan2(double(to[1]) - from[1], double(to[0]) - from[0]) * 180.0 / kPi;
}

int Env3DConfig::visible_pixel_threshold() const {
  const double area = double(scene.width) * scene.height / (128.0 * 128.0);
  return std::max(1, static_cast<int>(std::lround(min_visible_pixels * area)));
}

void Env3DConfig::validate() const {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("Env3DConfig: " + what);
  };
  auto num = [](double v) { return std::to_string(v); };
  scene.validate();
  if (explore) home.validate();
  need(max_episode_steps >= 1, "max_episode_steps must be >= 1, got " + std::to_string(max_episode_steps));
  need(move_step > 0 && move_step <= 2, "move_step must be in (0, 2] metres, got " + num(move_step));
  need(turn_deg > 0 && turn_deg <= 180, "turn_deg must be in (0, 180], got " + num(turn_deg));
  need(agent_radius > 0 && agent_radius <= 1, "agent_radius must be in (0, 1] metres, got " + num(agent_radius));
  need(choose_radius > 0 && choose_radius <= 10,
       "choose_radius must be in (0, 10] metres, got " + num(choose_radius));
  need(min_visible_pixels >= 1, "min_visible_pixels must be >= 1, got " + std::to_string(min_visible_pixels));
  for (auto [name, v] : {std::pair<const char*, float>{"success_reward", success_reward},
                         {"failure_penalty", failure_penalty},
                         {"timeout_penalty", timeout_penalty},
                         {"time_penalty", time_penalty},
                         {"shaping_scale", shaping_scale},
                         {"room_reward", room_reward}})
    need(std::isfinite(v) && v >= 0 && v <= 1e6, std::string(name) + " must be in [0, 1e6], got " + num(v));
  need(curriculum_start_prob >= 0 && curriculum_start_prob <= 1,
       "curriculum_start_prob must be in [0, 1], got " + num(curriculum_start_prob));
  need(curriculum_start_distance >= 0 && curriculum_start_distance <= 10,
       "curriculum_start_distance must be in [0, 10] metres, got " + num(curriculum_start_distance));
  need(curriculum_far_prob >= 0 && curriculum_far_prob <= 1 - curriculum_start_prob,
       "curriculum_far_prob must be in [0, 1 - curriculum_start_prob], got " + num(curriculum_far_prob));
  need(curriculum_far_distance >= 0 && curriculum_far_distance <= 50,
       "curriculum_far_distance must be in [0, 50] metres, got " + num(curriculum_far_distance));
  need(!doorway_nodes || explore, "doorway_nodes applies to the exploratory task (task=explore) only");
  need(episodes_per_scene >= 1 && episodes_per_scene <= 1024,
       "episodes_per_scene must be in [1, 1024], got " + std::to_string(episodes_per_scene));
  need(nav_cell > 0 && nav_cell <= 0.5f, "nav_cell must be in (0, 0.5] metres, got " + num(nav_cell));
  need(collision_substep > 0 && collision_substep <= 0.5f,
       "collision_substep must be in (0, 0.5] metres, got " + num(collision_substep));
}

EnvSpec env_3d_spec(const Env3DConfig& cfg) {
  EnvSpec s;
  s.task = cfg.explore ? "explore" : "3d";
  s.width = cfg.scene.width;
  s.height = cfg.scene.height;
  s.has_depth = true;
  s.has_navigation = true;
  s.action_names = {"move_forward", "turn_left", "turn_right", "choose"};
  s.vocabulary = !cfg.explore ? vocabulary_3d() : cfg.doorway_nodes ? vocabulary_home_doorways() : vocabulary_home();
  s.max_episode_steps = cfg.max_episode_steps;
  s.episodes_per_scene = cfg.episodes_per_scene;
  s.goal_has_room = cfg.explore;
  if (cfg.explore) {
    // Rooms, their furniture, target, twin and distractors; each body in one
    // room, each object relating to at most two pieces.
    const int rooms = cfg.home.layout.max_rooms, furniture = rooms * cfg.home.max_furniture;
    const int objects = 2 + cfg.home.num_distractors;
    s.max_nodes = rooms + furniture + objects;
    s.max_edges = (furniture + objects) + 2 * objects;
    if (cfg.doorway_nodes) {
      // Rooms on a grid: fewer shared walls than twice the rooms, a doorway
      // each at most, each joining two rooms.
      const int doorways = 2 * rooms;
      s.max_nodes += doorways;
      s.max_edges += 2 * doorways;
    }
    return s;
  }
  // The room, two furniture copies, target, twin and distractors; each body
  // is in the room, each object relates to at most both copies.
  const int objects = 2 + cfg.scene.num_distractors;
  s.max_nodes = 3 + objects;
  s.max_edges = (2 + objects) + 2 * objects;
  return s;
}

Env3D::Env3D(const Env3DConfig& cfg) : cfg_(cfg) {
  cfg_.validate();
  spec_ = env_3d_spec(cfg_);
}

bool Env3D::collision_free(const Vec3f& p) const {
  const float r = cfg_.agent_radius;
  if (p[0] - r < cur_.bounds.x0 || p[0] + r > cur_.bounds.x1 || p[1] - r < cur_.bounds.y0 || p[1] + r > cur_.bounds.y1)
    return false;
  for (const Rect2& o : cur_.obstacles)
    if (rect_distance(p[0], p[1], o) < r) return false;
  return true;
}

Vec3f Env3D::move_end(const Vec3f& from, double heading_deg) const {
  const double yaw = heading_deg * kPi / 180.0, cx = std::cos(yaw), sy = std::sin(yaw);
  const int n = std::max(1, static_cast<int>(std::ceil(cfg_.move_step / cfg_.collision_substep)));
  Vec3f reached = from;
  for (int k = 1; k <= n; ++k) {
    const double t = double(cfg_.move_step) * k / n;
    const Vec3f c{static_cast<float>(from[0] + t * cx), static_cast<float>(from[1] + t * sy), 0.f};
    if (!collision_free(c)) break;
    reached = c;
  }
  return reached;
}

bool Env3D::seen(int body_id) const {
  return body_id >= 0 && static_cast<size_t>(body_id) < seen_.size() && seen_[static_cast<size_t>(body_id)];
}

float Env3D::goal_distance() const {
  return cur_.grid->distance_at(cur_.field, agent().position[0], agent().position[1]);
}

SceneGraph Env3D::full_graph() const {
  SceneGraph g;
  build_graph_3d(cur_.bodies, cur_.contacts, agent(), &g);
  return g;
}

std::string Env3D::prepare(const Scene3D& sc, const std::vector<Rect2>& walls) {
  const World3D& w = *sc.world;
  // Nothing moves after settling (physics is not stepped), so bodies and
  // contacts are read once per episode.
  cur_.obstacles.clear();
  for (const BodyInfo& b : w.infos())
    if (b.kind == AssetKind::kFurniture) {
      const Box3& box = w.body(b.id).aabb;
      cur_.obstacles.push_back({box.min[0], box.min[1], box.max[0], box.max[1]});
    }
  cur_.obstacles.insert(cur_.obstacles.end(), walls.begin(), walls.end());
  const Box3 room = w.spec().rooms_extent();
  cur_.bounds = {room.min[0], room.min[1], room.max[0], room.max[1]};
  cur_.grid = std::make_unique<NavGrid>(cur_.bounds, cur_.obstacles, NavGridConfig{cfg_.nav_cell, cfg_.agent_radius});
  const Vec3f tc = w.body(sc.target_id).aabb.centre();
  cur_.field = cur_.grid->distance_field(tc[0], tc[1], cfg_.choose_radius);
  const Vec3f start{sc.agent.position[0], sc.agent.position[1], 0.f};
  if (!collision_free(start)) return "the agent's start collides (agent_radius " + std::to_string(cfg_.agent_radius) + ")";
  if (!std::isfinite(cur_.grid->distance_at(cur_.field, start[0], start[1]))) return "the target's choose region is unreachable";
  const std::vector<float> from_start = cur_.grid->reachable_from(start[0], start[1]);
  // A home's grid spans its bounding box, and the choose region can reach
  // through an outer wall: only the floor the start leads to counts, so that
  // no curriculum start lies outside the home.
  if (cfg_.explore)
    for (size_t i = 0; i < cur_.field.size(); ++i)
      if (!std::isfinite(from_start[i])) cur_.field[i] = kInf;

  // The witness: candidate viewpoints connected to the start, nearest it
  // (straight-line) first.
  const int stride = std::max(1, static_cast<int>(std::lround(0.1f / cur_.grid->cell())));
  const float reach = cfg_.choose_radius - 0.2f;
  std::vector<std::pair<float, Vec3f>> candidates;
  for (int cy = 0; cy < cur_.grid->height(); cy += stride)
    for (int cx = 0; cx < cur_.grid->width(); cx += stride) {
      const auto [x, y] = cur_.grid->cell_centre(cx, cy);
      const Vec3f p{x, y, 0.f};
      if (!cur_.grid->free_cell(cx, cy) || std::hypot(x - tc[0], y - tc[1]) > reach || !collision_free(p)) continue;
      if (cur_.grid->distance_at(from_start, x, y) == 0.f) candidates.emplace_back(std::hypot(x - start[0], y - start[1]), p);
    }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  const int thr = cfg_.visible_pixel_threshold();
  std::vector<int> pixels;
  int tried = 0, best_px = 0;
  // Target pixels from p facing the target, and whether choose picks it there.
  const auto view_from = [&](const Vec3f& p, double* yaw) {
    AgentPose3 pose;
    pose.position = p;
    *yaw = lattice_heading(heading_to(p, tc), cfg_.turn_deg);
    pose.yaw = static_cast<float>(*yaw * kPi / 180.0);
    pixels_seen_from(w, pose, cfg_.scene, &pixels);
    const int px = pixels[static_cast<size_t>(sc.target_id)];
    return std::make_pair(px, choose_rule(sc, pixels, p[0], p[1]) == sc.target_id);
  };
  for (const auto& [d, p] : candidates) {
    ++tried;
    double yaw = 0;
    const auto [px, picks] = view_from(p, &yaw);
    best_px = std::max(best_px, px);
    if (px < 2 * thr || !picks) continue;
    // An agent that arrives near the viewpoint must do as well: poses
    // kWitnessSlack from it in 8 directions, facing the target; where one
    // collides, the last walkable point on its ray (an agent pressed against
    // the furniture).
    bool robust = true;
    for (int k = 0; k < 8 && robust; ++k) {
      const double a = k * kPi / 4, r = kWitnessSlack;
      Vec3f q = p;
      for (double t = r; t > 0; t -= 0.01) {
        const Vec3f c{static_cast<float>(p[0] + t * std::cos(a)), static_cast<float>(p[1] + t * std::sin(a)), 0.f};
        if (collision_free(c)) {
          q = c;
          break;
        }
      }
      double qyaw = 0;
      robust = q == p || view_from(q, &qyaw).second;
    }
    if (robust) {
      cur_.witness = {p, yaw, d, px, tried};
      return "";
    }
  }
  return "unsolvable: no viewpoint within reach shows the target well and picks it (" + std::to_string(tried) +
         " tried, best " + std::to_string(best_px) + " px, need " + std::to_string(2 * thr) + ")";
}

const Observation& Env3D::reset(uint64_t seed) {
  active_ = false;  // stays so if anything below throws
  episode_seed_ = seed;
  const uint64_t scene_seed = seed - seed % static_cast<uint64_t>(cfg_.episodes_per_scene);
  use_scene(scene_seed);
  const World3D& w = *cur_.scene.world;
  const Vec3f tc = w.body(cur_.scene.target_id).aabb.centre();
  set_pose({cur_.standard_start.position[0], cur_.standard_start.position[1], 0.f},
           double(cur_.standard_start.yaw) * 180.0 / kPi);
  if (cfg_.curriculum_start_prob > 0 || cfg_.curriculum_far_prob > 0) {
    Rng rng(derive_seed(seed, kCurriculumStream));
    const double u = rng.uniform();
    if (u < cfg_.curriculum_start_prob) {
      start_near_target(&rng, tc, cfg_.curriculum_start_distance, true);
    } else if (u < double(cfg_.curriculum_start_prob) + cfg_.curriculum_far_prob) {
      const float reach = cfg_.curriculum_far_distance * static_cast<float>(rng.uniform());
      start_near_target(&rng, tc, reach, false);
    }
  }
  shortest_path_ = goal_distance();
  path_length_ = 0;
  steps_ = 0;
  chosen_id_ = 0;
  seen_.assign(static_cast<size_t>(w.num_bodies()) + 1, 0);
  rooms_seen_.assign(w.spec().rooms.size(), cfg_.premap ? 1 : 0);
  rooms_entered_.assign(w.spec().rooms.size(), 0);
  enter_rooms();  // the start's room earns nothing
  if (cfg_.premap)
    for (const BodyInfo& b : w.infos())
      if (b.kind != AssetKind::kStructure && b.id != cur_.scene.target_id && b.id != cur_.scene.twin_id)
        seen_[static_cast<size_t>(b.id)] = 1;
  see_rooms();  // the room the agent starts in: the directed task's one room
  collect_seen_bodies();
  obs_.goal = cur_.scene.goal;
  render_and_observe();
  active_ = true;
  return obs_;
}

void Env3D::use_scene(uint64_t scene_seed) {
  if (cur_.scene.world && scene_seed == cur_.seed) return;
  SceneState wanted;
  const auto it =
      std::find_if(parked_.begin(), parked_.end(), [&](const SceneState& p) { return p.seed == scene_seed; });
  const bool found = it != parked_.end();
  if (found) {
    wanted = std::move(*it);
    parked_.erase(it);
  }
  const size_t keep = static_cast<size_t>(cfg_.episodes_per_scene) - 1;
  if (cur_.scene.world && keep > 0) {
    if (parked_.size() == keep) parked_.erase(parked_.begin());
    parked_.emplace_back();
    std::swap(parked_.back(), cur_);
  }
  if (found) cur_ = std::move(wanted);
  else generate(scene_seed);
}

void Env3D::generate(uint64_t scene_seed) {
  cur_.scene.world.reset();  // a throw below leaves no scene to reuse
  if (cfg_.explore) {
    HomeScene3D h = generate_home_scene_3d(cfg_.scene, cfg_.home, shared_default_catalog(), scene_seed,
                                           [this](const HomeScene3D& s) { return prepare(s.scene, s.layout.walls); });
    cur_.scene = std::move(h.scene);
    cur_.layout = std::move(h.layout);
    cur_.doorways.clear();
    if (cfg_.doorway_nodes) {
      const int doorway = vocabulary_home_doorways().id("doorway");
      for (const Doorway& d : cur_.layout.doors) {
        Body3 b;
        b.kind = BodyKind3::kDoorway;
        b.category = doorway;
        b.box = Box3{{d.opening.x0, d.opening.y0, 0.f}, {d.opening.x1, d.opening.y1, cur_.layout.wall_height}};
        cur_.doorways.push_back(b);
      }
    }
    cur_.start_room = h.start_room;
    cur_.target_room = h.target_room;
  } else {
    cur_.scene = generate_scene_3d(cfg_.scene, shared_default_catalog(), scene_seed,
                                   [this](const Scene3D& s) { return prepare(s, {}); });
  }
  cur_.seed = scene_seed;
  ++scenes_generated_;
  cur_.standard_start = cur_.scene.agent;
  cur_.bodies = cur_.scene.world->graph_bodies();
  cur_.contacts = cur_.scene.world->contacts();
}

void Env3D::start_near_target(Rng* rng, const Vec3f& target_centre, float reach, bool face_target) {
  std::vector<Vec3f> starts;
  for (int cy = 0; cy < cur_.grid->height(); ++cy)
    for (int cx = 0; cx < cur_.grid->width(); ++cx) {
      const auto [x, y] = cur_.grid->cell_centre(cx, cy);
      const Vec3f p{x, y, 0.f};
      if (cur_.grid->free_cell(cx, cy) && cur_.grid->distance_at(cur_.field, x, y) <= reach && collision_free(p))
        starts.push_back(p);
    }
  if (starts.empty()) return;  // keep the standard start
  const Vec3f p = starts[static_cast<size_t>(rng->uniform_int(0, static_cast<int64_t>(starts.size()) - 1))];
  if (face_target) {
    set_pose(p, lattice_heading(heading_to(p, target_centre), cfg_.turn_deg));
    return;
  }
  const int headings = static_cast<int>(std::lround(360.0 / cfg_.turn_deg));
  set_pose(p, yaw_deg_ + cfg_.turn_deg * static_cast<double>(rng->uniform_int(0, headings - 1)));
}

void Env3D::set_pose(const Vec3f& position, double yaw_deg) {
  yaw_deg_ = wrap_deg(yaw_deg);
  cur_.scene.agent.position = {position[0], position[1], 0.f};
  cur_.scene.agent.yaw = static_cast<float>(yaw_deg_ * kPi / 180.0);
  cur_.scene.camera = agent_camera(cur_.scene.agent, cfg_.scene);
}

void Env3D::render_and_observe() {
  const World3D& w = *cur_.scene.world;
  thread_renderer(cfg_.scene.width, cfg_.scene.height).render(w, cur_.scene.camera, &view_);
  obs_.rgb = view_.rgb;
  // The renderer writes 0 where nothing was drawn; +inf says "far" to the
  // policy input (make_policy_input), which 0 would not.
  obs_.depth.resize(view_.depth.height, view_.depth.width, 1);
  for (size_t i = 0; i < view_.depth.data.size(); ++i) {
    const float d = view_.depth.data[i];
    obs_.depth.data[i] = d > 0 ? d : kInf;
  }
  const int n = w.num_bodies();
  count_pixels(view_.seg, n, &pixels_);
  // Seen once, known for the rest of the episode (the agent's memory).
  const int thr = cfg_.visible_pixel_threshold();
  bool grew = false;
  for (int id = 1; id <= n; ++id)
    if (!seen_[static_cast<size_t>(id)] && pixels_[static_cast<size_t>(id)] >= thr &&
        w.info(id).kind != AssetKind::kStructure) {
      seen_[static_cast<size_t>(id)] = 1;
      grew = true;
    }
  grew = see_rooms() || grew;
  if (grew) collect_seen_bodies();
  // Positions are in the agent frame, so the graph is rebuilt at every pose.
  build_graph_3d(seen_bodies_, cur_.contacts, cur_.scene.agent, &obs_.graph);
}

void Env3D::collect_seen_bodies() {
  seen_bodies_.clear();
  for (size_t i = 0; i < cur_.bodies.size(); ++i) {
    const Body3& b = cur_.bodies[i];
    if (b.kind == BodyKind3::kRoom ? rooms_seen_[i] != 0 : seen(b.body_id)) seen_bodies_.push_back(b);
  }
  if (!cfg_.doorway_nodes) return;
  for (size_t i = 0; i < cur_.doorways.size(); ++i) {
    const Doorway& d = cur_.layout.doors[i];
    if (cfg_.premap || rooms_entered_[static_cast<size_t>(d.room_a)] || rooms_entered_[static_cast<size_t>(d.room_b)])
      seen_bodies_.push_back(cur_.doorways[i]);
  }
}

bool Env3D::stands_in_room(size_t r) const {
  const Box3& room = cur_.bodies[r].box;
  const Vec3f& at = agent().position;
  return rect_distance(at[0], at[1], Rect2{room.min[0], room.min[1], room.max[0], room.max[1]}) < cfg_.agent_radius;
}

int Env3D::enter_rooms() {
  int entered = 0;
  for (size_t r = 0; r < rooms_entered_.size(); ++r)
    if (!rooms_entered_[r] && stands_in_room(r)) rooms_entered_[r] = 1, ++entered;
  if (entered > 0 && cfg_.doorway_nodes) collect_seen_bodies();  // the new rooms' doorways
  return entered;
}

bool Env3D::see_rooms() {
  bool grew = false;
  for (size_t r = 0; r < rooms_seen_.size(); ++r) {
    if (rooms_seen_[r]) continue;
    const Box3& room = cur_.bodies[r].box;
    bool seen_here = stands_in_room(r);
    for (size_t i = rooms_seen_.size(); i < cur_.bodies.size() && !seen_here; ++i)
      seen_here = seen(cur_.bodies[i].body_id) && is_in_room_3d(cur_.bodies[i].box, room);
    if (seen_here) rooms_seen_[r] = 1, grew = true;
  }
  return grew;
}

bool Env3D::room_seen(int index) const {
  return index >= 0 && static_cast<size_t>(index) < rooms_seen_.size() && rooms_seen_[static_cast<size_t>(index)];
}

int Env3D::choose_rule(const Scene3D& sc, const std::vector<int>& pixels, float x, float y) const {
  const World3D& w = *sc.world;
  const int thr = cfg_.visible_pixel_threshold();
  int best = 0;
  float best_d = kInf;
  for (const BodyInfo& b : w.infos()) {
    if (b.kind != AssetKind::kObject || b.category_id != sc.goal.target_category) continue;
    if (pixels[static_cast<size_t>(b.id)] < thr) continue;
    const Box3& box = w.body(b.id).aabb;
    const float d = rect_distance(x, y, Rect2{box.min[0], box.min[1], box.max[0], box.max[1]});
    if (d <= cfg_.choose_radius && d < best_d) {  // strict: the lower id wins a tie
      best = b.id;
      best_d = d;
    }
  }
  return best;
}

int Env3D::choose_target() const { return choose_rule(cur_.scene, pixels_, agent().position[0], agent().position[1]); }

int Env3D::choice_from(const AgentPose3& pose) const {
  std::vector<int> pixels;
  pixels_seen_from(world(), pose, cfg_.scene, &pixels);
  return choose_rule(cur_.scene, pixels, pose.position[0], pose.position[1]);
}

void Env3D::set_agent_pose(const AgentPose3& pose) {
  if (!active_) throw std::logic_error("Env3D::set_agent_pose: no episode running");
  const Vec3f p{pose.position[0], pose.position[1], 0.f};
  if (!collision_free(p))
    throw std::invalid_argument("Env3D::set_agent_pose: (" + std::to_string(p[0]) + ", " + std::to_string(p[1]) +
                                ") collides with furniture or a wall");
  set_pose(p, double(pose.yaw) * 180.0 / kPi);
  enter_rooms();  // a teleport pays no room reward, now or on the next move
  render_and_observe();
}

StepOutput Env3D::step(int action) {
  if (!active_) throw std::logic_error("Env3D::step: call reset() first (the episode has ended)");
  if (action < 0 || action >= spec_.num_actions())
    throw std::invalid_argument("Env3D::step: action " + std::to_string(action) +
                                " outside 0..3 (move_forward, turn_left, turn_right, choose)");
  ++steps_;
  StepOutput out;
  out.observation = &obs_;
  float reward = -cfg_.time_penalty;
  bool success = false;
  const Vec3f pos = agent().position;
  if (action == kActForward) {
    const Vec3f reached = move_end(pos, yaw_deg_);
    if (reached != pos) {
      const float before = goal_distance();
      path_length_ += std::hypot(double(reached[0]) - pos[0], double(reached[1]) - pos[1]);
      set_pose(reached, yaw_deg_);
      const float after = goal_distance();
      if (std::isfinite(before) && std::isfinite(after)) reward += cfg_.shaping_scale * (before - after);
      const int entered = enter_rooms();
      if (entered > 0 && cfg_.room_reward > 0) reward += cfg_.room_reward * static_cast<float>(entered);
      render_and_observe();
    }
  } else if (action == kActTurnLeft || action == kActTurnRight) {
    set_pose(pos, yaw_deg_ + (action == kActTurnLeft ? cfg_.turn_deg : -cfg_.turn_deg));
    render_and_observe();
  } else {
    chosen_id_ = choose_target();
    success = chosen_id_ != 0 && chosen_id_ == cur_.scene.target_id;
    reward += success ? cfg_.success_reward : -cfg_.failure_penalty;
    out.done = true;
  }
  if (!out.done && steps_ >= cfg_.max_episode_steps) {
    out.done = out.truncated = true;
    reward -= cfg_.timeout_penalty;
  }
  if (out.done) active_ = false;
  out.reward = reward;
  out.info.success = success;
  out.info.episode_steps = steps_;
  out.info.num_distractors = static_cast<int>(cur_.scene.distractor_ids.size());
  out.info.episode_seed = episode_seed_;
  out.info.shortest_path = shortest_path_;
  out.info.path_length = path_length_;
  out.info.spl = out.done ? spl(success, shortest_path_, path_length_) : 0.0;
  if (cfg_.explore) {
    out.info.rooms_entered = static_cast<int>(std::count(rooms_entered_.begin(), rooms_entered_.end(), 1));
    out.info.goal_room_entered = rooms_entered_.at(static_cast<size_t>(cur_.target_room)) != 0;
  }
  if (out.done) out.info.outcome = out.truncated ? Outcome::kStepLimit
                                   : chosen_id_ == 0 ? Outcome::kNothing
                                   : success ? Outcome::kTarget
                                             : Outcome::kTwin;
  return out;
}

int Env3D::pixels_from(const AgentPose3& pose, int body_id) const {
  std::vector<int> pixels;
  pixels_seen_from(world(), pose, cfg_.scene, &pixels);
  return body_id >= 0 && static_cast<size_t>(body_id) < pixels.size() ? pixels[static_cast<size_t>(body_id)] : 0;
}

}  // namespace relnav
