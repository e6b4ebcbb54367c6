#include "sim/task3d/scene_3d.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <utility>

#include "sim/base/rng.h"
#include "sim/task3d/placement_3d.h"

namespace relnav {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr uint64_t kSceneStream = 0x3D5CE7E;  // derive_seed stream of the 3D scene sampler
const char* const kFurnitureTypes[] = {"shelf", "cabinet", "table"};

// One sampled layout, before physics.
struct Layout {
  WorldSpec spec;
  std::string furniture;
  EdgeType goal_rel = EdgeType::kOnTop, twin_rel = EdgeType::kOnTop;
  std::string target_category;
  bool target_left = true;
  int left_id = 0, right_id = 0, target_id = 0, twin_id = 0;
  std::vector<int> distractor_ids;
};

class Sampler {
 public:
  Sampler(const Scene3DConfig& cfg, const AssetCatalog& cat, Rng* rng)
      : cfg_(cfg),
        cat_(cat),
        rng_(*rng),
        placer_(cat, {cfg.drop_height, cfg.edge_margin, cfg.object_gap, cfg.max_placement_tries}, rng) {}

  // A layout, or the reason none was found this attempt.
  std::optional<Layout> sample(std::string* why) {
    Layout L;
    L.spec = room_spec(cfg_.room_size);
    L.furniture = cfg_.furniture == "random" ? kFurnitureTypes[rng_.uniform_int(0, 2)] : cfg_.furniture;
    const bool table = L.furniture == "table";
    const EdgeType pair[2] = {EdgeType::kOnTop, table ? EdgeType::kUnder : EdgeType::kInside};
    const int g = static_cast<int>(rng_.uniform_int(0, 1));
    L.goal_rel = pair[g];
    L.twin_rel = pair[1 - g];
    L.target_category = cfg_.object_categories[static_cast<size_t>(
        rng_.uniform_int(0, static_cast<int64_t>(cfg_.object_categories.size()) - 1))];
    L.target_left = rng_.bernoulli();

    // Left (+y) and right copies, turned -90 degrees: the asset's front (-y) faces -x, the agent.
    const Asset& fa = cat_.at(L.furniture);
    const Vec3f pos[2] = {{cfg_.forward_distance, cfg_.lateral_offset, 0},
                          {cfg_.forward_distance, -cfg_.lateral_offset, 0}};
    L.spec.bodies.push_back(body_spec(L.furniture + "_left", L.furniture, pos[0], -1));
    L.left_id = static_cast<int>(L.spec.bodies.size());
    L.spec.bodies.push_back(body_spec(L.furniture + "_right", L.furniture, pos[1], -1));
    L.right_id = static_cast<int>(L.spec.bodies.size());
    for (int f = 0; f < 2; ++f) {
      footprints_.push_back(transform_box_quarter(fa.local_aabb, pos[f], -1));
      add_furniture_slots(fa, pos[f], -1, f, &slots_);
    }
    const Box3& room = L.spec.rooms.front().box;
    floor_ = {{room.min[0] + 0.1f, room.min[1] + 0.1f, 0}, {room.max[0] - 0.1f, room.max[1] - 0.1f, 0}};
    floor_slot_.surface = floor_;

    // Target and twin, in random id order so that ids say nothing about the answer.
    const int target_f = L.target_left ? 0 : 1;
    const bool target_first = rng_.bernoulli();
    for (int k = 0; k < 2; ++k) {
      const bool is_target = (k == 0) == target_first;
      const int f = is_target ? target_f : 1 - target_f;
      const EdgeType rel = is_target ? L.goal_rel : L.twin_rel;
      std::vector<const Slot*> choices;
      for (const Slot& s : slots_)
        if (s.furniture == f && s.relation == rel) choices.push_back(&s);
      const std::string name = L.target_category + (is_target ? "_target" : "_twin");
      if (!place(L.target_category, name, choices, &L.spec)) {
        *why = "no room for the " + name + " (" + edge_type_name(rel) + " " + L.furniture + ")";
        return std::nullopt;
      }
      (is_target ? L.target_id : L.twin_id) = static_cast<int>(L.spec.bodies.size());
    }

    std::vector<std::string> others;
    for (const std::string& c : cfg_.object_categories)
      if (c != L.target_category) others.push_back(c);
    std::vector<const Slot*> furniture_slots, floor_slot{&floor_slot_};
    for (const Slot& s : slots_) furniture_slots.push_back(&s);
    for (int d = 0; d < cfg_.num_distractors; ++d) {
      if (others.empty()) break;
      const std::string& cat = others[static_cast<size_t>(rng_.uniform_int(0, static_cast<int64_t>(others.size()) - 1))];
      const bool on_floor = rng_.uniform() < cfg_.floor_fraction;
      const std::string name = "distractor_" + std::to_string(d) + "_" + cat;
      // Full furniture sends the distractor to the floor, which has room for many.
      if (!place(cat, name, on_floor ? floor_slot : furniture_slots, &L.spec) &&
          (on_floor || !place(cat, name, floor_slot, &L.spec))) {
        *why = "no room for " + name;
        return std::nullopt;
      }
      L.distractor_ids.push_back(static_cast<int>(L.spec.bodies.size()));
    }
    return L;
  }

 private:
  // Sets `category` down on one of `choices`; a floor spot keeps clear of the
  // furniture and of the agent.
  bool place(const std::string& category, const std::string& name, const std::vector<const Slot*>& choices,
             WorldSpec* spec) {
    const FloorCheck clear = [this](const Box3& box, float cx, float cy, const Vec3f& e) {
      bool blocked = false;
      for (const Box3& fp : footprints_) blocked |= boxes_overlap(box, fp, 0.05f);
      const float r = cfg_.agent_clearance + 0.5f * std::max(e[0], e[1]);
      return blocked || cx * cx + cy * cy < r * r;
    };
    return placer_.place(category, name, choices, clear, spec);
  }

  const Scene3DConfig& cfg_;
  const AssetCatalog& cat_;
  Rng& rng_;
  ObjectPlacer placer_;
  std::vector<Slot> slots_;
  std::vector<Box3> footprints_;
  Box3 floor_;
  Slot floor_slot_{-1, EdgeType::kOnTop, {}, 10.f};  // surface set once the room is known
};

}  // namespace

void Scene3DConfig::validate() const {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("Scene3DConfig: " + what);
  };
  need(furniture == "random" || furniture == "shelf" || furniture == "cabinet" || furniture == "table",
       "unknown furniture '" + furniture + "' (shelf, cabinet, table or random)");
  need(!object_categories.empty(), "object_categories is empty");
  for (const std::string& c : object_categories) {
    const int id = vocabulary_3d().id(c);
    need(id >= 4, "'" + c + "' is not an object category");
  }
  need(num_distractors >= 0 && num_distractors <= kMaxDistractors3D,
       "num_distractors must be in [0, " + std::to_string(kMaxDistractors3D) + "], got " +
           std::to_string(num_distractors));
  need(lateral_offset > 0.5f && forward_distance > 0.5f, "lateral_offset and forward_distance must exceed 0.5 m");
  need(room_size[0] > 0 && room_size[1] > 0 && room_size[2] > 0, "room_size must be positive");
  need(forward_distance + 0.6f < room_size[0] / 2 && lateral_offset + 0.6f < room_size[1] / 2,
       "the furniture must fit in the room");
  need(floor_fraction >= 0 && floor_fraction <= 1, "floor_fraction must be in [0, 1]");
  need(drop_height >= 0 && drop_height < 0.5f, "drop_height must be in [0, 0.5)");
  need(edge_margin >= 0 && object_gap >= 0 && agent_clearance >= 0, "margins must be >= 0");
  need(max_attempts >= 1, "max_attempts must be >= 1");
  need(max_placement_tries >= 1, "max_placement_tries must be >= 1");
  need(camera_height > 0 && camera_height < room_size[2], "camera_height must be inside the room");
  need(camera_pitch_deg > -89 && camera_pitch_deg < 89, "camera_pitch_deg must be in (-89, 89)");
  need(hfov_deg >= 10 && hfov_deg <= 170, "hfov must be in [10, 170] degrees");
  need(width >= 16 && width <= 4096 && height >= 16 && height <= 4096, "image size must be 16-4096");
  physics.validate();
  settle.validate();
}

std::shared_ptr<const AssetCatalog> shared_default_catalog() {
  static std::mutex mu;
  static std::shared_ptr<const AssetCatalog> cat;
  std::lock_guard<std::mutex> lock(mu);
  if (!cat) cat = std::make_shared<const AssetCatalog>(load_asset_catalog(default_catalog_path()));
  return cat;
}

Camera agent_camera(const AgentPose3& agent, const Scene3DConfig& cfg) {
  const double p = cfg.camera_pitch_deg * kPi / 180;
  const double c = std::cos(agent.yaw), s = std::sin(agent.yaw);
  Camera cam;
  cam.position = {agent.position[0], agent.position[1], agent.position[2] + cfg.camera_height};
  cam.forward = {float(c * std::cos(p)), float(s * std::cos(p)), float(-std::sin(p))};
  cam.up = {float(c * std::sin(p)), float(s * std::sin(p)), float(std::cos(p))};
  cam.hfov_deg = cfg.hfov_deg;
  cam.near_m = 0.05f;
  cam.far_m = 20.f;
  return cam;
}

std::string goal_text_3d(const std::string& target, EdgeType relation, const std::string& reference) {
  const char* words = relation == EdgeType::kOnTop ? "on top of" : edge_type_name(relation);
  return target + " " + words + " " + reference;
}

std::string verify_scene_3d(const Scene3D& sc) {
  const World3D& w = *sc.world;
  const auto name = [](std::optional<EdgeType> r) { return r ? std::string(edge_type_name(*r)) : std::string("none"); };
  const auto t = w.relation(sc.target_id, sc.target_furniture_id);
  if (t != sc.goal.relation)
    return "target reads " + name(t) + ", wanted " + edge_type_name(sc.goal.relation);
  const auto tw = w.relation(sc.twin_id, sc.twin_furniture_id);
  if (tw != sc.twin_relation) return "twin reads " + name(tw) + ", wanted " + edge_type_name(sc.twin_relation);
  for (const BodyInfo& b : w.infos()) {
    const Box3& box = w.body(b.id).aabb;
    if (b.kind == AssetKind::kObject && (!is_in_room_3d(box, w.spec().rooms.front().box) || box.min[2] < -0.05f))
      return b.name + " left the room";
    if (b.kind == AssetKind::kFurniture && w.relation(sc.twin_id, b.id) == sc.goal.relation)
      return "twin is " + name(sc.goal.relation) + " " + b.name;
  }
  return "";
}

Scene3D generate_scene_3d(const Scene3DConfig& cfg, std::shared_ptr<const AssetCatalog> catalog, uint64_t seed,
                          const SceneCheck3D& accept) {
  cfg.validate();
  if (!catalog) throw std::invalid_argument("generate_scene_3d: no asset catalog");
  const Vocabulary& vocab = vocabulary_3d();
  // One stream for every attempt: a rejected sample just moves the stream on.
  Rng rng(derive_seed(seed, kSceneStream));
  std::vector<std::string> rejections;
  for (int attempt = 1; attempt <= cfg.max_attempts; ++attempt) {
    std::string why;
    Sampler sampler(cfg, *catalog, &rng);
    std::optional<Layout> L = sampler.sample(&why);
    if (!L) {
      rejections.push_back(why);
      continue;
    }
    Scene3D sc;
    sc.seed = seed;
    sc.attempts = attempt;
    sc.furniture = L->furniture;
    sc.goal.relation = L->goal_rel;
    sc.goal.target_category = vocab.id(L->target_category);
    sc.goal.reference_category = vocab.id(L->furniture);
    sc.goal.text = goal_text_3d(L->target_category, L->goal_rel, L->furniture);
    sc.twin_relation = L->twin_rel;
    sc.target_left = L->target_left;
    sc.left_furniture_id = L->left_id;
    sc.right_furniture_id = L->right_id;
    sc.target_id = L->target_id;
    sc.twin_id = L->twin_id;
    sc.target_furniture_id = L->target_left ? L->left_id : L->right_id;
    sc.twin_furniture_id = L->target_left ? L->right_id : L->left_id;
    sc.distractor_ids = L->distractor_ids;
    sc.camera = agent_camera(sc.agent, cfg);
    sc.width = cfg.width;
    sc.height = cfg.height;
    sc.world = std::make_unique<World3D>(catalog, std::move(L->spec), cfg.physics);
    sc.settle = sc.world->settle(cfg.settle);
    if (!sc.settle.settled) {
      rejections.push_back("did not settle within " + std::to_string(cfg.settle.max_steps) + " steps");
      continue;
    }
    why = verify_scene_3d(sc);
    if (why.empty() && accept) why = accept(sc);
    if (!why.empty()) {
      rejections.push_back(why);
      continue;
    }
    sc.rejections = std::move(rejections);
    return sc;
  }
  std::string last = rejections.empty() ? "" : "; last: " + rejections.back();
  throw std::runtime_error("generate_scene_3d: no valid scene for seed " + std::to_string(seed) + " in " +
                           std::to_string(cfg.max_attempts) + " attempts" + last);
}

}  // namespace relnav
