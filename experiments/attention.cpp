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

#include "experiments/decision.h"
#include "experiments/video.h"
#include "policy/checkpoint.h"
#include "sim/env/evaluation.h"
#include "sim/env/batched_env.h"
#include "sim/env/episode_loop.h"
#include "sim/base/file_io.h"
#include "sim/io/graph_picture.h"
#include "sim/task2d/env_2d.h"
#include "sim/task2d/render_2d.h"

namespace relnav::experiments {

namespace {

namespace fs = std::filesystem;

// A picture of the figure and the two caption lines under it.
struct Panel {
  int64_t step = 0;  // env steps trained (2D) or the episode's step (3D)
  cv::Mat image;     // BGR, the same size in every panel
  std::string line1, line2;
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

// `count` of `total` items, evenly spaced, always the first and the last.
std::vector<size_t> evenly_spaced(size_t total, int count) {
  std::vector<size_t> picked;
  const size_t n = std::min(static_cast<size_t>(count), total);
  for (size_t k = 0; k < n; ++k) {
    const size_t i = n == 1 ? 0 : k * (total - 1) / (n - 1);
    if (picked.empty() || picked.back() != i) picked.push_back(i);
  }
  return picked;
}

// The two header lines over the panels in a row, their captions under them,
// written atomically as PNG.
void write_figure(const std::string& out, const std::string& head1, const std::string& head2,
                  const std::vector<Panel>& panels) {
  const int pw = panels[0].image.cols, ph = panels[0].image.rows, caption = 58, header = 46, gap = 8;
  int width = static_cast<int>(panels.size()) * (pw + gap) + gap;
  for (const auto& [line, size] : {std::pair<const std::string&, double>{head1, 0.5}, {head2, 0.45}})
    width = std::max(width, cv::getTextSize(line, cv::FONT_HERSHEY_SIMPLEX, size, 1, nullptr).width + 12);
  cv::Mat fig(header + ph + caption, width, CV_8UC3, cv::Scalar(255, 255, 255));
  put_text(fig, head1, 18, 0.5);
  put_text(fig, head2, 38, 0.45);
  for (size_t k = 0; k < panels.size(); ++k) {
    const int x = gap + static_cast<int>(k) * (pw + gap);
    panels[k].image.copyTo(fig(cv::Rect(x, header, pw, ph)));
    cv::Mat cap = fig(cv::Rect(x, header + ph, pw, caption));
    put_text(cap, panels[k].line1, 20);
    put_text(cap, panels[k].line2, 42, 0.4);
  }
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", fig, png)) throw std::runtime_error("cannot encode the attention figure as PNG");
  write_file_atomic(out, png);
}

// Throws std::invalid_argument naming `path` unless its model attends to nodes.
void require_node_attention(const LoadedCheckpoint& ck, const fs::path& path) {
  const GraphPooling pooling = ck.model->spec().pooling;
  if (pooling != GraphPooling::kLearned && pooling != GraphPooling::kTaskDriven)
    throw std::invalid_argument(path.string() + ": model '" + ck.meta.config.model +
                                "' has no node attention (use a _td or _ln model)");
}

// The share of `weights` (one per node of `g`) on the goal's nodes: the
// target's category (the twin's too), the furniture's, and the goal's room.
double goal_share(const SceneGraph& g, const Goal& goal, const std::vector<float>& weights) {
  double total = 0, on_goal = 0;
  for (size_t i = 0; i < weights.size() && i < g.nodes.size(); ++i) {
    const Node& node = g.nodes[i];
    const bool room = node.type == NodeType::kRoom;
    total += weights[i];
    if ((!room && (node.category == goal.target_category || node.category == goal.reference_category)) ||
        (room && goal.room_category >= 0 && node.category == goal.room_category))
      on_goal += weights[i];
  }
  return total > 0 ? on_goal / total : 0;
}

// One step of a 3D episode: what the agent saw, knew and attended to.
struct EpisodeStep {
  ImageU8 rgb;
  SceneGraph graph;
  std::vector<float> weights;
  int action = 0;
};

// A navigation run: its last checkpoint plays one held-out episode greedily;
// the panels, at evenly spaced steps, show the RGB view over the partial
// scene graph coloured by the node attention at that step.
void write_episode_figure(const AttentionOptions& a, int64_t trained, LoadedCheckpoint ck) {
  const TaskConfig task = ck.meta.config.task.for_evaluation();
  BatchedEnv envs(1, [&task](int) { return task.make_env(); }, 0, 1, kManualReset);
  const Env& env = envs.env(0);
  const EnvSpec& spec = env.spec();
  ck.model->eval();
  torch::Tensor memory = ck.model->initial_memory(1);
  std::vector<EpisodeStep> steps;
  Goal goal;
  std::string ending;
  EpisodeHooks hooks;
  hooks.act = [&](const std::vector<int>&, std::vector<int>* actions) {
    const Observation& obs = env.observation();
    goal = obs.goal;
    const Decision d = model_decision(ck.model, obs, &memory);
    steps.push_back({obs.rgb, obs.graph, d.node_weights, d.action});
    (*actions)[0] = d.action;
  };
  hooks.on_step = [&](int, int64_t, int, const StepOutput& so) {
    if (so.done)
      ending = std::string(so.info.success ? "success" : "failure") + " (" + outcome_name(so.info.outcome) + ") after " +
               std::to_string(steps.size()) + " steps";
  };
  const uint64_t seed = eval_episode_seed(static_cast<uint64_t>(a.seed), a.episode);
  play_episodes(envs, 1, [seed](int64_t) { return seed; }, hooks);

  const int side = 128 * a.scale;
  std::vector<Panel> panels;
  for (size_t i : evenly_spaced(steps.size(), a.panels)) {
    const EpisodeStep& st = steps[i];
    Panel p;
    p.step = static_cast<int64_t>(i);
    cv::vconcat(fit(to_bgr(st.rgb), side, side, {0, 0, 0}),
                graph_panel(st.graph, spec.vocabulary, st.weights, side, side, 108), p.image);
    char line[96];
    std::snprintf(line, sizeof line, "step %zu: %s", i, spec.action_names[static_cast<size_t>(st.action)].c_str());
    p.line1 = line;
    std::snprintf(line, sizeof line, "%d nodes, goal's %.0f%% of attention", st.graph.num_nodes(),
                  100 * goal_share(st.graph, goal, st.weights));
    p.line2 = line;
    panels.push_back(std::move(p));
  }
  const bool fixed_mask = ck.model->spec().pooling == GraphPooling::kTaskDriven;
  const std::string head1 = "goal: " + goal.text + "   (" + a.run + ", " + ck.meta.config.model + " at " +
                            std::to_string(trained) + " env steps; episode " + std::to_string(a.episode) + ": " +
                            ending + ")";
  const std::string head2 =
      fixed_mask ? "task-driven attention on the growing scene graph: a fixed mask on the goal's categories, not learned"
                 : "learned attention on the scene graph as it grows over one episode: blue lowest .. red highest";
  write_figure(a.out, head1, head2, panels);
  std::printf("attention over %zu steps of episode %lld (steps %lld..%lld) -> %s\n", panels.size(),
              static_cast<long long>(a.episode), static_cast<long long>(panels.front().step),
              static_cast<long long>(panels.back().step), a.out.c_str());
}

}  // namespace

void write_attention_figure(const AttentionOptions& a) {
  const fs::path run = a.run;
  auto cks = run_checkpoints(run);
  if (cks.empty())
    throw std::invalid_argument("run " + a.run + " has no checkpoint.pt and no snapshots/step_*.pt");
  LoadedCheckpoint last = load_checkpoint(cks.back().second);
  require_node_attention(last, cks.back().second);
  if (last.meta.config.task.has_navigation()) return write_episode_figure(a, cks.back().first, std::move(last));
  // A task-driven model's weights are a mask of the goal's categories, the
  // same at every step: shown once, from the last checkpoint.
  const bool fixed_mask = last.model->spec().pooling == GraphPooling::kTaskDriven;
  if (fixed_mask) cks.erase(cks.begin(), cks.end() - 1);

  std::vector<Panel> panels;
  std::string goal_text;
  for (size_t pick : evenly_spaced(cks.size(), a.panels)) {
    const auto& [step, path] = cks[pick];
    LoadedCheckpoint ck = load_checkpoint(path);
    require_node_attention(ck, path);
    const TaskConfig task = ck.meta.config.task.for_evaluation();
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
    double total = 0, task_share = 0;  // attention on the circles and rectangles
    for (size_t i = 0; i < scene.shapes.size(); ++i) {
      const float v = wp[i + 1];
      colours[i] = attention_colour(hi > lo ? (v - lo) / (hi - lo) : 0.5f);
      total += v;
      if (scene.shapes[i].category == kCatCircle || scene.shapes[i].category == kCatRectangle) task_share += v;
    }
    task_share = total > 0 ? task_share / total : 0;
    const double p_correct = torch::softmax(out.logits, -1)[0][scene.correct_action()].item<double>();
    ImageU8 img;
    render_scene_2d(scene, &colours, {70, 70, 70}, &img);
    cv::Mat rgb(img.height, img.width, CV_8UC3, img.data.data());
    cv::Mat big;
    cv::resize(rgb, big, {}, a.scale, a.scale, cv::INTER_NEAREST);
    Panel p;
    p.step = step;
    cv::cvtColor(big, p.image, cv::COLOR_RGB2BGR);
    char line[64];
    std::snprintf(line, sizeof line, "step %lld", static_cast<long long>(step));
    p.line1 = line;
    std::snprintf(line, sizeof line, "task shapes %.0f%%  P(ok) %.2f", 100 * task_share, p_correct);
    p.line2 = line;
    panels.push_back(std::move(p));
  }

  const std::string head1 = "goal: " + goal_text + "   (" + a.run + ", episode " + std::to_string(a.episode) + ")";
  const std::string head2 =
      fixed_mask ? "task-driven attention: a fixed mask on the goal's categories, not learned (red = kept)"
                 : "learned attention over training: blue lowest .. red highest, per picture";
  write_figure(a.out, head1, head2, panels);
  std::printf("attention over %zu checkpoints (steps %lld..%lld) -> %s\n", panels.size(),
              static_cast<long long>(panels.front().step), static_cast<long long>(panels.back().step),
              a.out.c_str());
}

}  // namespace relnav::experiments
