#include "sim/io/episode_io_3d.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "sim/io/graph_json.h"
#include "sim/io/graph_picture.h"
#include "sim/io/episode_io_2d.h"
#include "sim/io/file_io.h"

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

json scene_3d_state_json(const Scene3D& sc) {
  const World3D& w = *sc.world;
  const Vocabulary& vocab = vocabulary_3d();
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
  return {{"format", "relnav-scene3d-1"},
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
          {"room", {{"min", vec(w.spec().room.min)}, {"max", vec(w.spec().room.max)}}},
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

ImageU8 render_topdown_3d(const Scene3D& sc, int size, const std::vector<Vec3f>& path) {
  if (size < 128 || size > 4096) throw std::invalid_argument("render_topdown_3d: size must be 128-4096");
  const World3D& w = *sc.world;
  const Box3& room = w.spec().room;
  const int legend_h = 96, margin = 16;
  const int width = size, height = size + legend_h;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const float span = std::max(room.max[0] - room.min[0], room.max[1] - room.min[1]);
  const float scale = float(size - 2 * margin) / span;  // pixels per metre
  // World x up the image, world y to the left: the agent's view from above.
  auto px = [&](float x, float y) {
    return cv::Point2f(margin + (room.max[1] - y) * scale, margin + (room.max[0] - x) * scale);
  };
  auto rect = [&](const Box3& b) {
    const cv::Point2f a = px(b.max[0], b.max[1]), c = px(b.min[0], b.min[1]);
    return cv::Rect(cv::Point(int(std::lround(a.x)), int(std::lround(a.y))),
                    cv::Point(int(std::lround(c.x)), int(std::lround(c.y))));
  };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;

  // Room floor and walls.
  cv::rectangle(img, rect(room), cv::Scalar(232, 236, 238), cv::FILLED);
  cv::rectangle(img, rect(room), cv::Scalar(60, 60, 60), 3);

  const AssetCatalog& cat = w.catalog();
  std::map<std::string, cv::Scalar> legend;  // object categories present
  for (const BodyInfo& b : w.infos()) {
    if (b.kind != AssetKind::kFurniture) continue;
    const cv::Rect r = rect(w.body(b.id).aabb);
    cv::rectangle(img, r, asset_bgr(cat.at(b.category)), cv::FILLED);
    cv::rectangle(img, r, cv::Scalar(40, 40, 40), 1);
    cv::putText(img, b.name, cv::Point(r.x, r.y - 4), font, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  // Objects, drawn low to high so the top of a stack shows.
  std::vector<const BodyInfo*> objects;
  for (const BodyInfo& b : w.infos())
    if (b.kind == AssetKind::kObject) objects.push_back(&b);
  std::stable_sort(objects.begin(), objects.end(), [&w](const BodyInfo* a, const BodyInfo* b) {
    return w.body(a->id).aabb.max[2] < w.body(b->id).aabb.max[2];
  });
  for (const BodyInfo* b : objects) {
    const cv::Scalar colour = asset_bgr(cat.at(b->category));
    legend.emplace(b->category, colour);
    const cv::Rect r = rect(w.body(b->id).aabb);
    cv::rectangle(img, r, colour, cv::FILLED);
    cv::rectangle(img, r, cv::Scalar(0, 0, 0), 1);
  }
  for (int k = 0; k < 2; ++k) {
    const BodyState& b = w.body(k == 0 ? sc.target_id : sc.twin_id);
    const cv::Scalar ring = k == 0 ? cv::Scalar(40, 170, 40) : cv::Scalar(40, 40, 210);
    const cv::Point2f c = px(b.aabb.centre()[0], b.aabb.centre()[1]);
    const Vec3f e = b.aabb.size();
    const int radius = int(std::lround(0.5f * std::max(e[0], e[1]) * scale)) + 6;
    cv::circle(img, c, radius, ring, 2, cv::LINE_AA);
    cv::putText(img, k == 0 ? "target" : "twin", cv::Point(int(c.x) - 18, int(c.y) + radius + 12), font, 0.4,
                ring, 1, cv::LINE_AA);
  }

  // The path so far, under the agent, with a dot where it started.
  if (!path.empty()) {
    std::vector<cv::Point> pts;
    for (const Vec3f& p : path) {
      const cv::Point2f q = px(p[0], p[1]);
      pts.emplace_back(int(std::lround(q.x)), int(std::lround(q.y)));
    }
    cv::polylines(img, pts, false, cv::Scalar(0, 140, 255), 2, cv::LINE_AA);
    cv::circle(img, pts.front(), 4, cv::Scalar(0, 100, 200), cv::FILLED, cv::LINE_AA);
  }

  // The agent: a disc, its heading and the camera's horizontal field of view.
  const cv::Point2f a = px(sc.agent.position[0], sc.agent.position[1]);
  const double half = 0.5 * sc.camera.hfov_deg * 3.14159265358979323846 / 180;
  for (double s : {-1.0, 1.0}) {
    const double ang = sc.agent.yaw + s * half;
    const cv::Point2f end = px(sc.agent.position[0] + float(2.0 * std::cos(ang)),
                               sc.agent.position[1] + float(2.0 * std::sin(ang)));
    cv::line(img, a, end, cv::Scalar(200, 150, 90), 1, cv::LINE_AA);
  }
  const cv::Point2f head = px(sc.agent.position[0] + float(0.6 * std::cos(sc.agent.yaw)),
                              sc.agent.position[1] + float(0.6 * std::sin(sc.agent.yaw)));
  cv::circle(img, a, int(std::lround(0.2f * scale)), cv::Scalar(200, 110, 30), cv::FILLED, cv::LINE_AA);
  cv::arrowedLine(img, a, head, cv::Scalar(120, 50, 0), 2, cv::LINE_AA, 0, 0.3);
  cv::putText(img, "agent", cv::Point(int(a.x) + 12, int(a.y) + 16), font, 0.4, cv::Scalar(120, 50, 0), 1,
              cv::LINE_AA);

  // Legend: goal, markers, then one swatch per object category present.
  const int y0 = size + 4;
  // Evaluation seeds have 19 digits: shrink the line rather than cut it off.
  const std::string goal_line = "goal: " + sc.goal.text + "   (x up, y left; seed " + std::to_string(sc.seed) + ")";
  double goal_font = 0.45;
  while (goal_font > 0.3 && cv::getTextSize(goal_line, font, goal_font, 1, nullptr).width > width - 2 * margin)
    goal_font -= 0.05;
  cv::putText(img, goal_line, cv::Point(margin, y0 + 14), font, goal_font, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::circle(img, cv::Point(margin + 6, y0 + 32), 6, cv::Scalar(40, 170, 40), 2, cv::LINE_AA);
  cv::putText(img, "target", cv::Point(margin + 18, y0 + 36), font, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::circle(img, cv::Point(margin + 86, y0 + 32), 6, cv::Scalar(40, 40, 210), 2, cv::LINE_AA);
  cv::putText(img, "twin", cv::Point(margin + 98, y0 + 36), font, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::circle(img, cv::Point(margin + 156, y0 + 32), 6, cv::Scalar(200, 110, 30), cv::FILLED, cv::LINE_AA);
  cv::putText(img, "agent + heading", cv::Point(margin + 168, y0 + 36), font, 0.4, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  if (!path.empty()) {
    cv::line(img, cv::Point(margin + 290, y0 + 32), cv::Point(margin + 306, y0 + 32), cv::Scalar(0, 140, 255), 2,
             cv::LINE_AA);
    cv::putText(img, "path", cv::Point(margin + 312, y0 + 36), font, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  int x = margin, row = y0 + 58;
  for (const auto& [name, colour] : legend) {
    if (x + 90 > width) {
      x = margin;
      row += 22;
    }
    cv::rectangle(img, cv::Rect(x, row - 10, 12, 12), colour, cv::FILLED);
    cv::rectangle(img, cv::Rect(x, row - 10, 12, 12), cv::Scalar(0, 0, 0), 1);
    cv::putText(img, name, cv::Point(x + 16, row), font, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    x += 90;
  }

  cv::Mat rgb;
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  ImageU8 out;
  out.resize(height, width, 3);
  std::copy(rgb.data, rgb.data + out.data.size(), out.data.begin());
  return out;
}

void write_scene_3d(const Scene3D& sc, const RenderOutput& view, const SceneGraph& graph,
                    const std::filesystem::path& dir, Sync sync) {
  StagedDir staged(dir / std::to_string(sc.seed));
  const std::filesystem::path& p = staged.path();
  write_file_atomic(p / "rgb.png", encode_png_rgb(view.rgb), Sync::kByCaller);
  write_file_atomic(p / "depth.png", encode_png_u16(depth_to_millimetres(view.depth)), Sync::kByCaller);
  write_file_atomic(p / "seg.png", encode_png_u16(view.seg), Sync::kByCaller);
  write_file_atomic(p / "graph.json", graph_to_json(graph, vocabulary_3d()).dump(1) + "\n", Sync::kByCaller);
  write_file_atomic(p / "graph.png", render_graph_png(graph, vocabulary_3d()), Sync::kByCaller);
  write_file_atomic(p / "topdown.png", encode_png_rgb(render_topdown_3d(sc)), Sync::kByCaller);
  write_file_atomic(p / "state.json", scene_3d_state_json(sc).dump(1) + "\n", Sync::kByCaller);
  staged.commit(sync);
}

}  // namespace relnav
