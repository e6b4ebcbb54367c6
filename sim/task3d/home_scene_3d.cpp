#include "sim/task3d/home_scene_3d.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <utility>

#include "sim/asset/vocabulary_3d.h"
#include "sim/base/rng.h"
#include "sim/home/home_world.h"
#include "sim/task3d/placement_3d.h"

namespace relnav {

namespace {

constexpr uint64_t kHomeSceneStream = 0x40E5CE7E;  // derive_seed stream of the home scene sampler
constexpr float kWallGap = 0.02f;                  // furniture stands this far from its wall

// One piece of furniture as placed.
struct Piece {
  std::string kind;
  int room = 0;
  int body_id = 0;
  Rect2 footprint;  // x-y of its world AABB
  Rect2 approach;   // the floor kept free in front of it
};

// One sampled attempt, before physics.
struct HomeDraft {
  WorldSpec spec;
  std::vector<Piece> pieces;
  int target_piece = 0, twin_piece = 0;
  EdgeType goal_rel = EdgeType::kOnTop, twin_rel = EdgeType::kOnTop;
  std::string target_category;
  int target_id = 0, twin_id = 0;
  std::vector<int> distractor_ids;
  int start_room = 0;
  AgentPose3 start;
};

Rect2 grown(const Rect2& r, float d) { return {r.x0 - d, r.y0 - d, r.x1 + d, r.y1 + d}; }
bool inside(const Rect2& a, const Rect2& outer) {
  return a.x0 >= outer.x0 && a.y0 >= outer.y0 && a.x1 <= outer.x1 && a.y1 <= outer.y1;
}

// The relations a piece's slots offer, in slot order, each once.
std::vector<EdgeType> offered(const std::vector<Slot>& slots, int piece) {
  std::vector<EdgeType> out;
  for (const Slot& s : slots)
    if (s.furniture == piece && std::find(out.begin(), out.end(), s.relation) == out.end()) out.push_back(s.relation);
  return out;
}

class HomeSampler {
 public:
  HomeSampler(const Scene3DConfig& base, const HomeSceneConfig& cfg, const AssetCatalog& cat, const HomeLayout& home,
              Rng* rng)
      : base_(base),
        cfg_(cfg),
        cat_(cat),
        home_(home),
        rng_(*rng),
        placer_(cat, {base.drop_height, base.edge_margin, base.object_gap, base.max_placement_tries}, rng) {}

  std::optional<HomeDraft> sample(std::string* why) {
    HomeDraft d;
    d.spec = home_world_spec(home_);
    for (int r = 0; r < static_cast<int>(home_.rooms.size()); ++r) furnish(r, &d);
    if (d.pieces.empty()) return fail(why, "no furniture fits the home");
    if (!choose_goal(&d, why)) return std::nullopt;
    if (!choose_start(&d)) return fail(why, "no free start outside the target's room");
    if (!place_target_and_twin(&d, why)) return std::nullopt;
    if (!place_distractors(&d, why)) return std::nullopt;
    return d;
  }

 private:
  static std::optional<HomeDraft> fail(std::string* why, const std::string& text) {
    *why = text;
    return std::nullopt;
  }

  // Kinds drawn without repeats from the room type's list.
  void furnish(int room, HomeDraft* d) {
    std::vector<std::string> kinds = furniture_for_room(home_.rooms[room].type);
    for (size_t i = kinds.size(); i > 1; --i) std::swap(kinds[i - 1], kinds[rng_.uniform_int(0, i - 1)]);
    const int n = std::min(static_cast<int>(kinds.size()),
                           static_cast<int>(rng_.uniform_int(cfg_.min_furniture, cfg_.max_furniture)));
    for (int i = 0; i < n; ++i) place_piece(kinds[i], room, d);
  }

  // Against a wall of the room, its open front facing into the room, clear
  // of doorways and of the other pieces and the floor in front of them.
  bool place_piece(const std::string& kind, int room, HomeDraft* d) {
    const Asset& fa = cat_.at(kind);
    const Rect2& in = home_.rooms[room].interior;
    for (int t = 0; t < 30; ++t) {
      const int side = static_cast<int>(rng_.uniform_int(0, 3));  // north, east, south, west
      static constexpr int kTurns[4] = {0, -1, 2, 1};             // the asset's front (-y) turned into the room
      const int turns = kTurns[side];
      const Box3 at_origin = transform_box_quarter(fa.local_aabb, {0, 0, 0}, turns);
      const float ex = at_origin.max[0] - at_origin.min[0], ey = at_origin.max[1] - at_origin.min[1];
      const bool along_x = side % 2 == 0;  // north and south walls run along x
      const float lo = (along_x ? in.x0 + ex / 2 : in.y0 + ey / 2) + 0.05f;
      const float hi = (along_x ? in.x1 - ex / 2 : in.y1 - ey / 2) - 0.05f;
      if (lo > hi) continue;
      const float u = rng_.uniformf(lo, hi);
      // Centre of the footprint, its back kWallGap from the wall.
      float cx = 0, cy = 0;
      if (side == 0) cx = u, cy = in.y1 - kWallGap - ey / 2;
      if (side == 2) cx = u, cy = in.y0 + kWallGap + ey / 2;
      if (side == 1) cy = u, cx = in.x1 - kWallGap - ex / 2;
      if (side == 3) cy = u, cx = in.x0 + kWallGap + ex / 2;
      const Vec3f pos{cx - 0.5f * (at_origin.min[0] + at_origin.max[0]), cy - 0.5f * (at_origin.min[1] + at_origin.max[1]),
                      0.f};
      const Box3 box = transform_box_quarter(fa.local_aabb, pos, turns);
      const Rect2 fp{box.min[0], box.min[1], box.max[0], box.max[1]};
      const float a = cfg_.approach_clearance;
      const Rect2 front = side == 0   ? Rect2{fp.x0, fp.y0 - a, fp.x1, fp.y0}
                          : side == 2 ? Rect2{fp.x0, fp.y1, fp.x1, fp.y1 + a}
                          : side == 1 ? Rect2{fp.x0 - a, fp.y0, fp.x0, fp.y1}
                                      : Rect2{fp.x1, fp.y0, fp.x1 + a, fp.y1};
      if (!inside(front, in)) continue;
      bool blocked = false;
      for (const Piece& p : d->pieces)
        blocked |= rects_overlap(grown(fp, cfg_.furniture_gap), p.footprint) || rects_overlap(fp, p.approach) ||
                   rects_overlap(front, p.footprint);
      for (const Doorway& door : home_.doors) blocked |= rects_overlap(fp, grown(door.opening, cfg_.door_clearance));
      if (blocked) continue;
      const int index = static_cast<int>(d->pieces.size());
      d->spec.bodies.push_back(
          body_spec(kind + "_" + std::to_string(index), kind, pos, turns));
      d->pieces.push_back({kind, room, static_cast<int>(d->spec.bodies.size()), fp, front});
      add_furniture_slots(fa, pos, turns, index, &slots_);
      return true;
    }
    return false;
  }

  // The target's piece and relation, its category, and a twin place that
  // differs from the goal in relation, furniture kind or room type.
  bool choose_goal(HomeDraft* d, std::string* why) {
    d->target_piece = static_cast<int>(rng_.uniform_int(0, static_cast<int64_t>(d->pieces.size()) - 1));
    const std::vector<EdgeType> rels = offered(slots_, d->target_piece);
    d->goal_rel = rels[static_cast<size_t>(rng_.uniform_int(0, static_cast<int64_t>(rels.size()) - 1))];
    const std::vector<std::string>& cats = base_.object_categories;
    d->target_category = cats[static_cast<size_t>(rng_.uniform_int(0, static_cast<int64_t>(cats.size()) - 1))];
    const Piece& t = d->pieces[d->target_piece];
    std::vector<std::pair<int, EdgeType>> twins;
    for (int p = 0; p < static_cast<int>(d->pieces.size()); ++p) {
      if (p == d->target_piece) continue;
      const Piece& q = d->pieces[p];
      for (EdgeType r : offered(slots_, p))
        if (r != d->goal_rel || q.kind != t.kind || home_.rooms[q.room].type != home_.rooms[t.room].type)
          twins.emplace_back(p, r);
    }
    if (twins.empty()) {
      *why = "no place for a twin that differs from the goal";
      return false;
    }
    const auto& [p, r] = twins[static_cast<size_t>(rng_.uniform_int(0, static_cast<int64_t>(twins.size()) - 1))];
    d->twin_piece = p;
    d->twin_rel = r;
    return true;
  }

  bool choose_start(HomeDraft* d) {
    const int n = static_cast<int>(home_.rooms.size());
    const int target_room = d->pieces[d->target_piece].room;
    d->start_room = static_cast<int>(rng_.uniform_int(0, n - 2));
    if (d->start_room >= target_room) ++d->start_room;
    const Rect2& in = home_.rooms[d->start_room].interior;
    const float c = cfg_.start_clearance;
    for (int t = 0; t < 100; ++t) {
      const float x = rng_.uniformf(in.x0 + c, in.x1 - c), y = rng_.uniformf(in.y0 + c, in.y1 - c);
      bool clear = true;
      for (const Piece& p : d->pieces) clear &= rect_distance(x, y, p.footprint) >= c;
      if (!clear) continue;
      d->start.position = {x, y, 0.f};
      d->start.yaw = static_cast<float>(rng_.uniform_int(0, 3) * 1.5707963267948966);
      return true;
    }
    return false;
  }

  // Target and twin, in random id order so that ids say nothing about the answer.
  bool place_target_and_twin(HomeDraft* d, std::string* why) {
    const bool target_first = rng_.bernoulli();
    for (int k = 0; k < 2; ++k) {
      const bool is_target = (k == 0) == target_first;
      const int piece = is_target ? d->target_piece : d->twin_piece;
      const EdgeType rel = is_target ? d->goal_rel : d->twin_rel;
      std::vector<const Slot*> choices;
      for (const Slot& s : slots_)
        if (s.furniture == piece && s.relation == rel) choices.push_back(&s);
      const std::string name = d->target_category + (is_target ? "_target" : "_twin");
      if (!placer_.place(d->target_category, name, choices, {}, &d->spec)) {
        *why = "no room for the " + name + " (" + edge_type_name(rel) + " " + d->pieces[piece].kind + ")";
        return false;
      }
      (is_target ? d->target_id : d->twin_id) = static_cast<int>(d->spec.bodies.size());
    }
    return true;
  }

  // Across the home: on furniture, or on a room's floor clear of the
  // furniture, the floor in front of it, the doorways and the start.
  bool place_distractors(HomeDraft* d, std::string* why) {
    std::vector<std::string> others;
    for (const std::string& c : base_.object_categories)
      if (c != d->target_category) others.push_back(c);
    std::vector<Slot> floors;
    for (const RoomPlan& r : home_.rooms)
      floors.push_back({-1, EdgeType::kOnTop, {{r.interior.x0 + 0.1f, r.interior.y0 + 0.1f, 0}, {r.interior.x1 - 0.1f, r.interior.y1 - 0.1f, 0}}, 10.f});
    std::vector<const Slot*> on_furniture, on_floor;
    for (const Slot& s : slots_) on_furniture.push_back(&s);
    for (const Slot& s : floors) on_floor.push_back(&s);
    const FloorCheck clear = [&](const Box3& box, float cx, float cy, const Vec3f& e) {
      const Rect2 fp{box.min[0], box.min[1], box.max[0], box.max[1]};
      for (const Piece& p : d->pieces)
        if (rects_overlap(fp, grown(p.footprint, 0.05f)) || rects_overlap(fp, p.approach)) return true;
      for (const Doorway& door : home_.doors)
        if (rects_overlap(fp, grown(door.opening, cfg_.door_clearance))) return true;
      const float r = cfg_.start_clearance + 0.5f * std::max(e[0], e[1]);
      const float dx = cx - d->start.position[0], dy = cy - d->start.position[1];
      return dx * dx + dy * dy < r * r;
    };
    for (int i = 0; i < cfg_.num_distractors && !others.empty(); ++i) {
      const std::string& cat = others[static_cast<size_t>(rng_.uniform_int(0, static_cast<int64_t>(others.size()) - 1))];
      const bool floor = rng_.uniform() < cfg_.floor_fraction;
      const std::string name = "distractor_" + std::to_string(i) + "_" + cat;
      if (!placer_.place(cat, name, floor ? on_floor : on_furniture, clear, &d->spec) &&
          (floor || !placer_.place(cat, name, on_floor, clear, &d->spec))) {
        *why = "no room for " + name;
        return false;
      }
      d->distractor_ids.push_back(static_cast<int>(d->spec.bodies.size()));
    }
    return true;
  }

  const Scene3DConfig& base_;
  const HomeSceneConfig& cfg_;
  const AssetCatalog& cat_;
  const HomeLayout& home_;
  Rng& rng_;
  ObjectPlacer placer_;
  std::vector<Slot> slots_;
};

// The room whose interior holds body `id`'s AABB centre, or -1.
int room_of(const HomeLayout& home, const World3D& w, int id) {
  const Vec3f c = w.body(id).aabb.centre();
  return home.room_at(c[0], c[1]);
}

}  // namespace

const std::vector<std::string>& furniture_for_room(RoomType t) {
  static const std::vector<std::string> kinds[kNumRoomTypes] = {
      {"sofa", "table", "shelf", "cabinet"},        // living room
      {"counter", "table", "cabinet", "shelf"},     // kitchen
      {"bed", "nightstand", "cabinet", "shelf"},    // bedroom
      {"cabinet", "shelf"},                         // bathroom
      {"table", "shelf", "cabinet"},                // study
      {"shelf", "cabinet"}};                        // corridor
  return kinds[static_cast<int>(t)];
}

void HomeSceneConfig::validate() const {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("HomeSceneConfig: " + what);
  };
  layout.validate();
  need(num_distractors >= 0 && num_distractors <= kMaxDistractorsHome,
       "num_distractors must be in [0, " + std::to_string(kMaxDistractorsHome) + "], got " +
           std::to_string(num_distractors));
  need(floor_fraction >= 0 && floor_fraction <= 1, "floor_fraction must be in [0, 1]");
  need(min_furniture >= 1 && min_furniture <= max_furniture && max_furniture <= 4,
       "furniture per room must be a range within 1..4, not " + std::to_string(min_furniture) + ":" +
           std::to_string(max_furniture));
  for (auto [name, v] : {std::pair<const char*, float>{"approach_clearance", approach_clearance},
                         {"furniture_gap", furniture_gap},
                         {"door_clearance", door_clearance},
                         {"start_clearance", start_clearance}})
    need(v >= 0 && v <= 2, std::string(name) + " must be in [0, 2] metres");
}

std::string goal_text_home(const std::string& target, EdgeType relation, const std::string& furniture, RoomType room) {
  std::string where = room_type_name(room);
  std::replace(where.begin(), where.end(), '_', ' ');
  return goal_text_3d(target, relation, furniture) + " in " + where;
}

std::string verify_home_scene_3d(const HomeScene3D& home) {
  const Scene3D& sc = home.scene;
  const World3D& w = *sc.world;
  const auto name = [](std::optional<EdgeType> r) { return r ? std::string(edge_type_name(*r)) : std::string("none"); };
  if (const auto t = w.relation(sc.target_id, sc.target_furniture_id); t != sc.goal.relation)
    return "target reads " + name(t) + ", wanted " + edge_type_name(sc.goal.relation);
  if (const auto tw = w.relation(sc.twin_id, sc.twin_furniture_id); tw != sc.twin_relation)
    return "twin reads " + name(tw) + ", wanted " + edge_type_name(sc.twin_relation);
  const HomeLayout& L = home.layout;
  if (room_of(L, w, sc.target_id) != home.target_room) return "the target left its room";
  const RoomType goal_room = L.rooms[home.target_room].type;
  for (int f : home.furniture_ids) {
    const BodyInfo& b = w.info(f);
    const int r = room_of(L, w, f);
    if (b.category == sc.furniture && r >= 0 && L.rooms[r].type == goal_room && w.relation(sc.twin_id, f) == sc.goal.relation)
      return "the twin is " + name(sc.goal.relation) + " " + b.name + ", as the goal says";
  }
  for (const BodyInfo& b : w.infos())
    if (b.kind == AssetKind::kObject && (room_of(L, w, b.id) < 0 || w.body(b.id).aabb.min[2] < -0.05f))
      return b.name + " left the rooms";
  const int start = L.room_at(sc.agent.position[0], sc.agent.position[1]);
  if (start != home.start_room || start == home.target_room) return "the start is not in another room than the target's";
  return "";
}

HomeScene3D generate_home_scene_3d(const Scene3DConfig& base, const HomeSceneConfig& cfg,
                                   std::shared_ptr<const AssetCatalog> catalog, uint64_t seed,
                                   const HomeSceneCheck& accept) {
  base.validate();
  cfg.validate();
  if (!catalog) throw std::invalid_argument("generate_home_scene_3d: no asset catalog");
  const Vocabulary& vocab = vocabulary_home();
  HomeScene3D home;
  home.layout = generate_home_layout(cfg.layout, seed);
  Rng rng(derive_seed(seed, kHomeSceneStream));
  std::vector<std::string> rejections;
  for (int attempt = 1; attempt <= base.max_attempts; ++attempt) {
    std::string why;
    HomeSampler sampler(base, cfg, *catalog, home.layout, &rng);
    std::optional<HomeDraft> d = sampler.sample(&why);
    if (!d) {
      rejections.push_back(why);
      continue;
    }
    const Piece& tp = d->pieces[d->target_piece];
    const Piece& wp = d->pieces[d->twin_piece];
    Scene3D& sc = home.scene;
    sc.seed = seed;
    sc.attempts = attempt;
    sc.furniture = tp.kind;
    sc.goal.relation = d->goal_rel;
    sc.goal.target_category = vocab.id(d->target_category);
    sc.goal.reference_category = vocab.id(tp.kind);
    sc.goal.room_category = vocab.id(room_type_name(home.layout.rooms[tp.room].type));
    sc.goal.text = goal_text_home(d->target_category, d->goal_rel, tp.kind, home.layout.rooms[tp.room].type);
    sc.twin_relation = d->twin_rel;
    sc.target_left = false;
    sc.target_furniture_id = sc.left_furniture_id = tp.body_id;
    sc.twin_furniture_id = sc.right_furniture_id = wp.body_id;
    sc.target_id = d->target_id;
    sc.twin_id = d->twin_id;
    sc.distractor_ids = d->distractor_ids;
    sc.agent = d->start;
    sc.camera = agent_camera(sc.agent, base);
    sc.width = base.width;
    sc.height = base.height;
    home.target_room = tp.room;
    home.twin_room = wp.room;
    home.start_room = d->start_room;
    home.twin_furniture = wp.kind;
    home.furniture_ids.clear();
    for (const Piece& p : d->pieces) home.furniture_ids.push_back(p.body_id);
    sc.world = std::make_unique<World3D>(catalog, std::move(d->spec), base.physics);
    sc.settle = sc.world->settle(base.settle);
    if (!sc.settle.settled) {
      rejections.push_back("did not settle within " + std::to_string(base.settle.max_steps) + " steps");
      continue;
    }
    why = verify_home_scene_3d(home);
    if (why.empty() && accept) why = accept(home);
    if (!why.empty()) {
      rejections.push_back(why);
      continue;
    }
    sc.rejections = std::move(rejections);
    return home;
  }
  const std::string last = rejections.empty() ? "" : "; last: " + rejections.back();
  throw std::runtime_error("generate_home_scene_3d: no valid scene for seed " + std::to_string(seed) + " in " +
                           std::to_string(base.max_attempts) + " attempts" + last);
}

}  // namespace relnav
