#include "sim/io/episode_io_2d.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <stdexcept>

#include "sim/io/graph_json.h"
#include "sim/io/graph_picture.h"
#include "sim/base/file_io.h"

namespace relnav {

using nlohmann::json;

namespace {
const char* side_name(Side s) { return s == Side::kLeft ? "left" : s == Side::kRight ? "right" : "none"; }
}  // namespace

json episode_2d_json(const Env2D& env, uint64_t seed) {
  const Scene2D& sc = env.scene();
  const Goal& goal = env.observation().goal;
  const Vocabulary& vocab = vocabulary_2d();
  json shapes = json::array();
  for (size_t i = 0; i < sc.shapes.size(); ++i) {
    const Shape2D& s = sc.shapes[i];
    json js = {{"index", i},
               {"node_id", i + 1},
               {"category", vocab.name(s.category)},
               {"category_id", s.category},
               {"side", side_name(s.side)},
               {"center", {s.cx, s.cy}},
               {"bbox", {s.box.x0, s.box.y0, s.box.x1, s.box.y1}},
               {"colour", category_colour_2d(s.category)}};
    if (s.category != kCatRectangle) js["radius"] = s.radius;
    if (s.category >= kFirstDummyCategory) js["rotation"] = s.rotation;
    shapes.push_back(std::move(js));
  }
  const int correct = sc.correct_action();
  return {{"seed", seed},
          {"width", sc.width},
          {"height", sc.height},
          {"goal",
           {{"text", goal.text},
            {"relation", edge_type_name(goal.relation)},
            {"relation_id", static_cast<int>(goal.relation)},
            {"target", vocab.name(goal.target_category)},
            {"target_id", goal.target_category},
            {"reference", vocab.name(goal.reference_category)},
            {"reference_id", goal.reference_category}}},
          {"correct_action", correct},
          {"correct_side", correct == 0 ? "left" : "right"},
          {"above_side", side_name(sc.above_side)},
          {"num_distractors", sc.num_distractors()},
          {"shapes", std::move(shapes)}};
}

std::vector<uint8_t> encode_png_rgb(const ImageU8& img) {
  if (img.channels != 3) throw std::invalid_argument("encode_png_rgb: image is not RGB");
  cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<uint8_t*>(img.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", bgr, png)) throw std::runtime_error("PNG encoding failed");
  return png;
}

void write_episode_2d(const Env2D& env, uint64_t seed, const std::filesystem::path& dir, Sync sync) {
  StagedDir staged(dir / std::to_string(seed));
  const Observation& obs = env.observation();
  write_file_atomic(staged.path() / "rgb.png", encode_png_rgb(obs.rgb), Sync::kByCaller);
  write_file_atomic(staged.path() / "graph.json", graph_to_json(obs.graph, vocabulary_2d()).dump(1) + "\n", Sync::kByCaller);
  write_file_atomic(staged.path() / "graph.png", render_graph_png(obs.graph, vocabulary_2d()), Sync::kByCaller);
  write_file_atomic(staged.path() / "episode.json", episode_2d_json(env, seed).dump(1) + "\n", Sync::kByCaller);
  staged.commit(sync);
}

}  // namespace relnav
