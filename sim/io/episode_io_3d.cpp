#include "sim/io/episode_io_3d.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "sim/io/graph_json.h"
#include "sim/io/graph_picture.h"
#include "sim/io/episode_io_2d.h"
#include "sim/base/file_io.h"

namespace relnav {

using json = nlohmann::ordered_json;  // keys in the order written: a readable state.json

namespace {

// Floats rounded to micrometres so the JSON does not print float->double noise.
double r6(float v) {
  const double r = std::round(double(v) * 1e6) / 1e6;
  return r == 0.0 ? 0.0 : r;
}
json vec(const Vec3f& v) { return json::array({r6(v[0]), r6(v[1]), r6(v[2])}); }
json quat(const Quat& q) { return json::array({r6(q[0]), r6(q[1]), r6(q[2]), r6(q[3])}); }

json regions(const std::vector<WorldRegion>& rs) {
  json a = json::array();
  for (const WorldRegion& r : rs)
    a.push_back({{"name", r.name}, {"relation", edge_type_name(r.relation)}, {"min", vec(r.box.min)},
                 {"max", vec(r.box.max)}});
  return a;
}

// The mean colour of an asset's parts (linear RGB in [0, 1]) as 0-255 BGR.
cv::Scalar asset_bgr(const Asset& a) {
  float c[3] = {0, 0, 0};
  for (const MeshPart& p : a.mesh.parts)
    for (int k = 0; k < 3; ++k) c[k] += p.colour[static_cast<size_t>(k)];
  const float n = a.mesh.parts.empty() ? 1.f : float(a.mesh.parts.size());
  auto u = [&](int k) { return std::clamp(std::round(255.f * c[k] / n), 0.f, 255.f); };
  return cv::Scalar(u(2), u(1), u(0));
}

}  // namespace

HomeView home_view(const Env3D& env) {
  if (!env.config().explore) return {};
  return {&env.home(), env.start_room(), env.target_room()};
}

namespace {

json xy(float x, float y) { return json::array({r6(x), r6(y)}); }

// The home's rooms and doorways for state.json.
void add_home_json(const HomeLayout& L, json* rooms, json* doors) {
  for (const RoomPlan& r : L.rooms)
    rooms->push_back({{"type", room_type_name(r.type)},
                      {"min", xy(r.interior.x0, r.interior.y0)},
                      {"max", xy(r.interior.x1, r.interior.y1)}});
  for (const Doorway& d : L.doors)
    doors->push_back({{"rooms", json::array({d.room_a, d.room_b})},
                      {"min", xy(d.opening.x0, d.opening.y0)},
                      {"max", xy(d.opening.x1, d.opening.y1)}});
}

}  // namespace

json scene_3d_state_json(const Scene3D& sc, const HomeView& home) {
  const World3D& w = *sc.world;
  const Vocabulary& vocab = home.layout ? vocabulary_home() : vocabulary_3d();
  const Camera& cam = sc.camera;
  json bodies = json::array();
  for (const BodyInfo& b : w.infos()) {
    const BodyState& s = w.body(b.id);
    json jb = {{"id", b.id},
               {"name", b.name},
               {"category", b.category},
               {"category_id", b.category_id},
               {"kind", asset_kind_name(b.kind)},
               {"position", vec(s.pose.position)},
               {"orientation", quat(s.pose.orientation)},
               {"aabb_min", vec(s.aabb.min)},
               {"aabb_max", vec(s.aabb.max)}};
    if (b.kind == AssetKind::kFurniture) {
      jb["cavities"] = regions(b.cavities);
      jb["supports"] = regions(b.supports);
    }
    bodies.push_back(std::move(jb));
  }
  json distractors = json::array();
  for (int id : sc.distractor_ids) distractors.push_back(id);
  json state = {{"format", "relnav-scene3d-1"},
          {"frame", "metres; agent at the origin facing +x, +y left, +z up"},
          {"quaternion_order", "xyzw"},
          {"seed", sc.seed},
          {"attempts", sc.attempts},
          {"rejections", sc.rejections},
          {"settled", sc.settle.settled},
          {"settle_steps", sc.settle.steps},
          {"time_step", r6(w.options().time_step)},
          {"furniture", sc.furniture},
          {"camera",
           {{"position", vec(cam.position)},
            {"forward", vec(cam.forward)},
            {"up", vec(cam.up)},
            {"hfov_deg", r6(cam.hfov_deg)},
            {"width", sc.width},
            {"height", sc.height},
            {"near", r6(cam.near_m)},
            {"far", r6(cam.far_m)}}},
          {"agent", {{"position", vec(sc.agent.position)}, {"yaw", r6(sc.agent.yaw)}}},
          {"room", {{"min", vec(w.spec().rooms_extent().min)}, {"max", vec(w.spec().rooms_extent().max)}}},
          {"goal",
           {{"text", sc.goal.text},
            {"relation", edge_type_name(sc.goal.relation)},
            {"relation_id", static_cast<int>(sc.goal.relation)},
            {"target_category", vocab.name(sc.goal.target_category)},
            {"target_category_id", sc.goal.target_category},
            {"reference_category", vocab.name(sc.goal.reference_category)},
            {"reference_category_id", sc.goal.reference_category}}},
          {"target_id", sc.target_id},
          {"twin_id", sc.twin_id},
          {"twin_relation", edge_type_name(sc.twin_relation)},
          {"target_furniture_id", sc.target_furniture_id},
          {"twin_furniture_id", sc.twin_furniture_id},
          {"target_side", sc.target_left ? "left" : "right"},
          {"distractor_ids", std::move(distractors)},
          {"bodies", std::move(bodies)}};
  if (home.layout) {
    json rooms = json::array(), doors = json::array();
    add_home_json(*home.layout, &rooms, &doors);
    state["goal"]["room_category"] = vocab.name(sc.goal.room_category);
    state["goal"]["room_category_id"] = sc.goal.room_category;
    state["rooms"] = std::move(rooms);
    state["doors"] = std::move(doors);
    state["start_room"] = home.start_room;
    state["target_room"] = home.target_room;
  }
  return state;
}

ImageU16 depth_to_millimetres(const ImageF32& depth) {
  ImageU16 out;
  out.resize(depth.height, depth.width, 1);
  for (size_t i = 0; i < depth.data.size(); ++i) {
    const float d = depth.data[i];
    const double mm = std::isfinite(d) && d > 0 ? std::round(double(d) * 1000.0) : 0.0;
    // A surface closer than 0.5 mm would round to 0, "nothing": keep it at 1.
    out.data[i] = d > 0 ? static_cast<uint16_t>(std::clamp(mm, 1.0, 65535.0)) : 0;
  }
  return out;
}

std::vector<uint8_t> encode_png_u16(const ImageU16& img) {
  if (img.channels != 1) throw std::invalid_argument("encode_png_u16: image is not single-channel");
  const cv::Mat m(img.height, img.width, CV_16UC1, const_cast<uint16_t*>(img.data.data()));
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", m, png)) throw std::runtime_error("PNG encoding failed");
  return png;
}

namespace {

// The room from above on a canvas: world x up the image, world y to the
// left (the agent's view from above), a legend band below.
class TopDown {
 public:
  static constexpr int kLegendH = 96, kMargin = 16;

  TopDown(const Scene3D& sc, int size, const HomeView& home)
      : sc_(sc),
        home_(home),
        w_(*sc.world),
        room_(w_.spec().rooms_extent()),
        size_(size),
        img_(size + kLegendH, size, CV_8UC3, cv::Scalar(255, 255, 255)),
        scale_(float(size - 2 * kMargin) / std::max(room_.max[0] - room_.min[0], room_.max[1] - room_.min[1])) {}

  cv::Point2f px(float x, float y) const {
    return cv::Point2f(kMargin + (room_.max[1] - y) * scale_, kMargin + (room_.max[0] - x) * scale_);
  }
  cv::Rect rect(const Box3& b) const {
    const cv::Point2f a = px(b.max[0], b.max[1]), c = px(b.min[0], b.min[1]);
    return cv::Rect(cv::Point(int(std::lround(a.x)), int(std::lround(a.y))),
                    cv::Point(int(std::lround(c.x)), int(std::lround(c.y))));
  }
  void label(const std::string& s, cv::Point at, cv::Scalar colour = cv::Scalar(0, 0, 0)) {
    cv::putText(img_, s, at, kFont, 0.4, colour, 1, cv::LINE_AA);
  }

  cv::Rect rect(const Rect2& r) const { return rect(Box3{{r.x0, r.y0, 0}, {r.x1, r.y1, 0}}); }

  void draw_room() {
    if (home_.layout) return draw_home();
    cv::rectangle(img_, rect(room_), cv::Scalar(232, 236, 238), cv::FILLED);
    cv::rectangle(img_, rect(room_), cv::Scalar(60, 60, 60), 3);
  }

  // Each room's floor, tinted by its type, and the walls (doorways are their gaps).
  void draw_home() {
    static const cv::Scalar kTint[kNumRoomTypes] = {{214, 232, 242}, {206, 238, 226}, {238, 222, 230},
                                                    {242, 234, 210}, {226, 226, 240}, {230, 230, 230}};
    for (const RoomPlan& r : home_.layout->rooms)
      cv::rectangle(img_, rect(r.interior), kTint[static_cast<int>(r.type)], cv::FILLED);
    for (const Rect2& wall : home_.layout->walls) cv::rectangle(img_, rect(wall), cv::Scalar(60, 60, 60), cv::FILLED);
  }

  // Room names on a white card at each room's centre (furniture stands by
  // the walls), under the markers.
  void draw_room_names() {
    if (!home_.layout) return;
    for (size_t i = 0; i < home_.layout->rooms.size(); ++i) {
      const RoomCard c = room_card(i);
      cv::rectangle(img_, c.card, cv::Scalar(255, 255, 255), cv::FILLED);
      cv::rectangle(img_, c.card, cv::Scalar(150, 150, 150), 1);
      label(c.name, c.at, cv::Scalar(50, 50, 50));
    }
  }

  // Furniture names beside their pieces, each where it covers no room card,
  // no other name and no other piece, if such a place is found.
  void draw_furniture() {
    if (home_.layout)
      for (size_t i = 0; i < home_.layout->rooms.size(); ++i) taken_.push_back(room_card(i).card);
    std::vector<const BodyInfo*> furniture;
    std::vector<cv::Rect> pieces;
    for (const BodyInfo& b : w_.infos()) {
      if (b.kind != AssetKind::kFurniture) continue;
      furniture.push_back(&b);
      pieces.push_back(rect(w_.body(b.id).aabb));
    }
    for (size_t k = 0; k < furniture.size(); ++k) {
      cv::rectangle(img_, pieces[k], asset_bgr(w_.catalog().at(furniture[k]->category)), cv::FILLED);
      cv::rectangle(img_, pieces[k], cv::Scalar(40, 40, 40), 1);
    }
    for (size_t k = 0; k < furniture.size(); ++k) {
      const std::string& name = furniture[k]->name;
      const cv::Size t = text_size(name);
      const cv::Rect& r = pieces[k];
      std::vector<cv::Rect> others = pieces;
      others.erase(others.begin() + static_cast<std::ptrdiff_t>(k));
      label(name, place(t, {cv::Point(r.x, r.y - 4), cv::Point(r.x, r.br().y + t.height + 3),
                            cv::Point(r.br().x - t.width, r.y - 4),
                            cv::Point(r.br().x - t.width, r.br().y + t.height + 3),
                            cv::Point(r.x + 2, r.y + t.height + 2)},
                        others));
    }
  }

  // Objects, drawn low to high so the top of a stack shows.
  void draw_objects() {
    std::vector<const BodyInfo*> objects;
    for (const BodyInfo& b : w_.infos())
      if (b.kind == AssetKind::kObject) objects.push_back(&b);
    const World3D& w = w_;
    std::stable_sort(objects.begin(), objects.end(), [&w](const BodyInfo* a, const BodyInfo* b) {
      return w.body(a->id).aabb.max[2] < w.body(b->id).aabb.max[2];
    });
    for (const BodyInfo* b : objects) {
      const cv::Scalar colour = asset_bgr(w_.catalog().at(b->category));
      legend_.emplace(b->category, colour);
      const cv::Rect r = rect(w_.body(b->id).aabb);
      cv::rectangle(img_, r, colour, cv::FILLED);
      cv::rectangle(img_, r, cv::Scalar(0, 0, 0), 1);
    }
  }

  void draw_target_and_twin() {
    for (int k = 0; k < 2; ++k) {
      const BodyState& b = w_.body(k == 0 ? sc_.target_id : sc_.twin_id);
      const cv::Scalar ring = k == 0 ? cv::Scalar(40, 170, 40) : cv::Scalar(40, 40, 210);
      const cv::Point2f c = px(b.aabb.centre()[0], b.aabb.centre()[1]);
      const Vec3f e = b.aabb.size();
      const int radius = int(std::lround(0.5f * std::max(e[0], e[1]) * scale_)) + 6;
      cv::circle(img_, c, radius, ring, 2, cv::LINE_AA);
      const char* name = k == 0 ? "target" : "twin";
      const cv::Size t = text_size(name);
      const int x = int(c.x), y = int(c.y);
      label(name,
            place(t, {cv::Point(x - t.width / 2, y + radius + 12), cv::Point(x - t.width / 2, y - radius - 4),
                      cv::Point(x + radius + 3, y + t.height / 2),
                      cv::Point(x - radius - 3 - t.width, y + t.height / 2)}),
            ring);
    }
  }

  // The path so far, under the agent, with a dot where it started.
  void draw_path(const std::vector<Vec3f>& path) {
    if (path.empty()) return;
    std::vector<cv::Point> pts;
    for (const Vec3f& p : path) {
      const cv::Point2f q = px(p[0], p[1]);
      pts.emplace_back(int(std::lround(q.x)), int(std::lround(q.y)));
    }
    cv::polylines(img_, pts, false, cv::Scalar(0, 140, 255), 2, cv::LINE_AA);
    cv::circle(img_, pts.front(), 4, cv::Scalar(0, 100, 200), cv::FILLED, cv::LINE_AA);
  }

  // The agent: a disc, its heading and the camera's horizontal field of view.
  void draw_agent() {
    const Vec3f& at = sc_.agent.position;
    const double yaw = sc_.agent.yaw;
    const cv::Point2f a = px(at[0], at[1]);
    const double half = 0.5 * sc_.camera.hfov_deg * 3.14159265358979323846 / 180;
    for (double s : {-1.0, 1.0}) {
      const double ang = yaw + s * half;
      const cv::Point2f end = px(at[0] + float(2.0 * std::cos(ang)), at[1] + float(2.0 * std::sin(ang)));
      cv::line(img_, a, end, cv::Scalar(200, 150, 90), 1, cv::LINE_AA);
    }
    const cv::Point2f head = px(at[0] + float(0.6 * std::cos(yaw)), at[1] + float(0.6 * std::sin(yaw)));
    cv::circle(img_, a, int(std::lround(0.2f * scale_)), cv::Scalar(200, 110, 30), cv::FILLED, cv::LINE_AA);
    cv::arrowedLine(img_, a, head, cv::Scalar(120, 50, 0), 2, cv::LINE_AA, 0, 0.3);
    const cv::Size t = text_size("agent");
    const int x = int(a.x), y = int(a.y);
    label("agent",
          place(t, {cv::Point(x + 12, y + 16), cv::Point(x - 12 - t.width, y + 16), cv::Point(x + 12, y - 10),
                    cv::Point(x - 12 - t.width, y - 10)}),
          cv::Scalar(120, 50, 0));
  }

  // Legend: goal, markers, then one swatch per object category present.
  void draw_legend(bool with_path) {
    const int y0 = size_ + 4, m = kMargin;
    // Evaluation seeds have 19 digits: shrink the line rather than cut it off.
    const std::string goal_line = "goal: " + sc_.goal.text + "   (x up, y left; seed " + std::to_string(sc_.seed) + ")";
    double goal_font = 0.45;
    while (goal_font > 0.3 && cv::getTextSize(goal_line, kFont, goal_font, 1, nullptr).width > size_ - 2 * m)
      goal_font -= 0.05;
    cv::putText(img_, goal_line, cv::Point(m, y0 + 14), kFont, goal_font, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::circle(img_, cv::Point(m + 6, y0 + 32), 6, cv::Scalar(40, 170, 40), 2, cv::LINE_AA);
    label("target", cv::Point(m + 18, y0 + 36));
    cv::circle(img_, cv::Point(m + 86, y0 + 32), 6, cv::Scalar(40, 40, 210), 2, cv::LINE_AA);
    label("twin", cv::Point(m + 98, y0 + 36));
    cv::circle(img_, cv::Point(m + 156, y0 + 32), 6, cv::Scalar(200, 110, 30), cv::FILLED, cv::LINE_AA);
    label("agent + heading", cv::Point(m + 168, y0 + 36));
    if (with_path) {
      cv::line(img_, cv::Point(m + 290, y0 + 32), cv::Point(m + 306, y0 + 32), cv::Scalar(0, 140, 255), 2,
               cv::LINE_AA);
      label("path", cv::Point(m + 312, y0 + 36));
    }
    int x = m, row = y0 + 58;
    for (const auto& [name, colour] : legend_) {
      if (x + 90 > size_) {
        x = m;
        row += 22;
      }
      cv::rectangle(img_, cv::Rect(x, row - 10, 12, 12), colour, cv::FILLED);
      cv::rectangle(img_, cv::Rect(x, row - 10, 12, 12), cv::Scalar(0, 0, 0), 1);
      label(name, cv::Point(x + 16, row));
      x += 90;
    }
  }

  ImageU8 rgb() const {
    cv::Mat rgb;
    cv::cvtColor(img_, rgb, cv::COLOR_BGR2RGB);
    ImageU8 out;
    out.resize(img_.rows, img_.cols, 3);
    std::copy(rgb.data, rgb.data + out.data.size(), out.data.begin());
    return out;
  }

 private:
  static constexpr auto kFont = cv::FONT_HERSHEY_SIMPLEX;

  struct RoomCard {
    std::string name;
    cv::Point at;  // the text's origin
    cv::Rect card;
  };
  RoomCard room_card(size_t i) const {
    const RoomPlan& room = home_.layout->rooms[i];
    RoomCard c{room_type_name(room.type), {}, {}};
    std::replace(c.name.begin(), c.name.end(), '_', ' ');
    if (static_cast<int>(i) == home_.start_room) c.name += " (start)";
    if (static_cast<int>(i) == home_.target_room) c.name += " (target)";
    const cv::Rect r = rect(room.interior);
    int base = 0;
    const cv::Size text = cv::getTextSize(c.name, kFont, 0.4, 1, &base);
    c.at = cv::Point(r.x + (r.width - text.width) / 2, r.y + (r.height + text.height) / 2);
    c.card = cv::Rect(c.at.x - 3, c.at.y - text.height - 3, text.width + 6, text.height + base + 5);
    return c;
  }

  cv::Size text_size(const std::string& text) const {
    int base = 0;
    cv::Size t = cv::getTextSize(text, kFont, 0.4, 1, &base);
    t.height += base;
    return t;
  }

  // The first of `at` (text origins) whose text box lies on the map clear of
  // what is taken (room cards, names placed) and of `avoid`; else the first
  // clear of what is taken; else the first. Takes the box chosen.
  cv::Point place(cv::Size t, const std::vector<cv::Point>& at, const std::vector<cv::Rect>& avoid = {}) {
    const cv::Rect map(0, 0, size_, size_);
    auto box = [&](cv::Point p) { return cv::Rect(p.x, p.y - t.height, t.width, t.height); };
    auto clear_of = [](const cv::Rect& b, const std::vector<cv::Rect>& rs) {
      return std::none_of(rs.begin(), rs.end(), [&b](const cv::Rect& r) { return (b & r).area() > 0; });
    };
    auto first = [&](bool strict) {
      return std::find_if(at.begin(), at.end(), [&](cv::Point p) {
        const cv::Rect b = box(p);
        return (b & map) == b && clear_of(b, taken_) && (!strict || clear_of(b, avoid));
      });
    };
    auto it = first(true);
    if (it == at.end()) it = first(false);
    const cv::Point chosen = it == at.end() ? at.front() : *it;
    taken_.push_back(box(chosen));
    return chosen;
  }

  const Scene3D& sc_;
  const HomeView home_;
  const World3D& w_;
  const Box3 room_;  // every room's extent, a value: WorldSpec makes it on request
  const int size_;
  cv::Mat img_;
  const float scale_;  // pixels per metre
  std::map<std::string, cv::Scalar> legend_;  // object categories present
  std::vector<cv::Rect> taken_;                // room cards and the names placed
};

}  // namespace

ImageU8 render_topdown_3d(const Scene3D& sc, int size, const std::vector<Vec3f>& path, const HomeView& home) {
  if (size < 128 || size > 4096) throw std::invalid_argument("render_topdown_3d: size must be 128-4096");
  TopDown map(sc, size, home);
  map.draw_room();
  map.draw_furniture();
  map.draw_objects();
  map.draw_room_names();
  map.draw_target_and_twin();
  map.draw_path(path);
  map.draw_agent();
  map.draw_legend(!path.empty());
  return map.rgb();
}

void write_scene_3d(const Scene3D& sc, const RenderOutput& view, const SceneGraph& graph,
                    const std::filesystem::path& dir, Sync sync, const HomeView& home) {
  const Vocabulary& vocab = home.layout ? vocabulary_home() : vocabulary_3d();
  StagedDir staged(dir / std::to_string(sc.seed));
  const std::filesystem::path& p = staged.path();
  write_file_atomic(p / "rgb.png", encode_png_rgb(view.rgb), Sync::kByCaller);
  write_file_atomic(p / "depth.png", encode_png_u16(depth_to_millimetres(view.depth)), Sync::kByCaller);
  write_file_atomic(p / "seg.png", encode_png_u16(view.seg), Sync::kByCaller);
  write_file_atomic(p / "graph.json", graph_to_json(graph, vocab).dump(1) + "\n", Sync::kByCaller);
  write_file_atomic(p / "graph.png", render_graph_png(graph, vocab), Sync::kByCaller);
  write_file_atomic(p / "topdown.png", encode_png_rgb(render_topdown_3d(sc, 512, {}, home)), Sync::kByCaller);
  write_file_atomic(p / "state.json", scene_3d_state_json(sc, home).dump(1) + "\n", Sync::kByCaller);
  staged.commit(sync);
}

}  // namespace relnav
