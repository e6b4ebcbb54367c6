#include "experiments/attention.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <memory>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "policy/checkpoint.h"
#include "sim/env/evaluation.h"
#include "sim/env/batched_env.h"
#include "sim/base/file_io.h"
#include "sim/io/graph_picture.h"
#include "sim/task2d/env_2d.h"
#include "sim/task2d/render_2d.h"

namespace relnav::experiments {

namespace {

namespace fs = std::filesystem;

struct Panel {
  int64_t step = 0;
  cv::Mat image;  // BGR
  double task_share = 0;  // attention on the circles and rectangles
  double p_correct = 0;
};

// snapshots/step_<N>.pt by N, then checkpoint.pt.
std::vector<std::pair<int64_t, fs::path>> run_checkpoints(const fs::path& run) {
  std::vector<std::pair<int64_t, fs::path>> cks;
  const std::regex name(R"(step_(\d+)\.pt)");
  if (fs::is_directory(run / "snapshots"))
    for (const auto& e : fs::directory_iterator(run / "snapshots")) {
      std::smatch m;
      const std::string f = e.path().filename().string();
      if (std::regex_match(f, m, name)) cks.emplace_back(std::stoll(m[1]), e.path());
    }
  std::sort(cks.begin(), cks.end());
  if (fs::exists(run / "checkpoint.pt")) {
    const int64_t last = read_checkpoint_meta(run / "checkpoint.pt").counters.env_steps;
    if (cks.empty() || cks.back().first < last) cks.emplace_back(last, run / "checkpoint.pt");
  }
  return cks;
}

void put_text(cv::Mat& img, const std::string& text, int y, double size = 0.45) {
  cv::putText(img, text, {6, y}, cv::FONT_HERSHEY_SIMPLEX, size, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
}

}  // namespace

void write_attention_figure(const AttentionOptions& a) {
  const fs::path run = a.run;
  auto cks = run_checkpoints(run);
  if (cks.empty())
    throw std::invalid_argument("run " + a.run + " has no checkpoint.pt and no snapshots/step_*.pt");
  // Evenly spaced picks, always the first and the last.
  // A task-driven model's weights are a mask of the goal's categories, the
  // same at every step: shown once, from the last checkpoint.
  const bool fixed_mask = load_checkpoint(cks.back().second).model->spec().pooling == GraphPooling::kTaskDriven;
  if (fixed_mask) cks.erase(cks.begin(), cks.end() - 1);
  std::vector<std::pair<int64_t, fs::path>> picked;
  const int n = std::min<int>(a.panels, static_cast<int>(cks.size()));
  for (int k = 0; k < n; ++k) {
    const size_t i = n == 1 ? 0 : static_cast<size_t>(k) * (cks.size() - 1) / (n - 1);
    if (picked.empty() || picked.back().second != cks[i].second) picked.push_back(cks[i]);
  }

  std::vector<Panel> panels;
  std::string goal_text;
  for (const auto& [step, path] : picked) {
    LoadedCheckpoint ck = load_checkpoint(path);
    const TrainConfig& cfg = ck.meta.config;
    if (cfg.task.has_navigation())
      throw std::invalid_argument(path.string() + ": attention pictures are for the 2d task");
    if (ck.model->spec().pooling != GraphPooling::kLearned && ck.model->spec().pooling != GraphPooling::kTaskDriven)
      throw std::invalid_argument(path.string() + ": model '" + cfg.model +
                                  "' has no node attention (use a _td or _ln model)");
    const TaskConfig task = cfg.task.for_evaluation();
    BatchedEnv envs(1, [&task](int) { return task.make_env(); }, 0, 1, kManualReset);
    envs.reset({0}, {eval_episode_seed(static_cast<uint64_t>(a.seed), a.episode)});
    const Env2D& env = static_cast<const Env2D&>(envs.env(0));
    const Observation& obs = env.observation();
    goal_text = obs.goal.text;
    torch::NoGradGuard ng;
    ck.model->eval();
    PolicyInput in = ck.model->make_input({&obs});
    in.memory = ck.model->initial_memory(1);  // the episode's first (and only) step
    const PolicyOutput out = ck.model->forward(in);
    const torch::Tensor w = out.node_weights.contiguous();
    const Scene2D& scene = env.scene();
    if (w.size(0) != static_cast<int64_t>(scene.shapes.size()) + 1)
      throw std::runtime_error(path.string() + ": attention over " + std::to_string(w.size(0)) +
                               " nodes for a graph of " + std::to_string(scene.shapes.size() + 1));
    const float* wp = w.data_ptr<float>();
    // Node 0 is the room; node i + 1 is shape i (sim/task2d/scene_2d.h).
    const float lo = *std::min_element(wp + 1, wp + w.size(0)), hi = *std::max_element(wp + 1, wp + w.size(0));
    std::vector<std::array<uint8_t, 3>> colours(scene.shapes.size());
    Panel p;
    p.step = step;
    double total = 0;
    for (size_t i = 0; i < scene.shapes.size(); ++i) {
      const float v = wp[i + 1];
      colours[i] = attention_colour(hi > lo ? (v - lo) / (hi - lo) : 0.5f);
      total += v;
      if (scene.shapes[i].category == kCatCircle || scene.shapes[i].category == kCatRectangle) p.task_share += v;
    }
    p.task_share = total > 0 ? p.task_share / total : 0;
    p.p_correct = torch::softmax(out.logits, -1)[0][scene.correct_action()].item<double>();
    ImageU8 img;
    render_scene_2d(scene, &colours, {70, 70, 70}, &img);
    cv::Mat rgb(img.height, img.width, CV_8UC3, img.data.data());
    cv::Mat big;
    cv::resize(rgb, big, {}, a.scale, a.scale, cv::INTER_NEAREST);
    cv::cvtColor(big, p.image, cv::COLOR_RGB2BGR);
    panels.push_back(std::move(p));
  }

  const int pw = panels[0].image.cols, ph = panels[0].image.rows, caption = 58, header = 46, gap = 8;
  const std::string head1 = "goal: " + goal_text + "   (" + a.run + ", episode " + std::to_string(a.episode) + ")";
  const std::string head2 =
      fixed_mask ? "task-driven attention: a fixed mask on the goal's categories, not learned (red = kept)"
                 : "learned attention over training: blue lowest .. red highest, per picture";
  int width = static_cast<int>(panels.size()) * (pw + gap) + gap;
  for (const auto& [line, size] : {std::pair<const std::string&, double>{head1, 0.5}, {head2, 0.45}})
    width = std::max(width, cv::getTextSize(line, cv::FONT_HERSHEY_SIMPLEX, size, 1, nullptr).width + 12);
  cv::Mat fig(header + ph + caption, width, CV_8UC3, cv::Scalar(255, 255, 255));
  put_text(fig, head1, 18, 0.5);
  put_text(fig, head2, 38, 0.45);
  for (size_t k = 0; k < panels.size(); ++k) {
    const int x = gap + static_cast<int>(k) * (pw + gap);
    panels[k].image.copyTo(fig(cv::Rect(x, header, pw, ph)));
    char line1[64], line2[64];
    std::snprintf(line1, sizeof line1, "step %lld", static_cast<long long>(panels[k].step));
    std::snprintf(line2, sizeof line2, "task shapes %.0f%%  P(ok) %.2f", 100 * panels[k].task_share,
                  panels[k].p_correct);
    cv::Mat cap = fig(cv::Rect(x, header + ph, pw, caption));
    put_text(cap, line1, 20);
    put_text(cap, line2, 42, 0.4);
  }
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", fig, png)) throw std::runtime_error("cannot encode the attention figure as PNG");
  write_file_atomic(a.out, png);
  std::printf("attention over %zu checkpoints (steps %lld..%lld) -> %s\n", panels.size(),
              static_cast<long long>(panels.front().step), static_cast<long long>(panels.back().step),
              a.out.c_str());
}

}  // namespace relnav::experiments
