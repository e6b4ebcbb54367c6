#include "experiments/record.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "experiments/decision.h"
#include "experiments/video.h"
#include "sim/env/evaluation.h"
#include "sim/task2d/env_2d.h"
#include "sim/task3d/env_3d.h"
#include "sim/env/episode_loop.h"
#include "sim/base/rng.h"
#include "sim/io/episode_io_3d.h"
#include "sim/task3d/oracle_3d.h"

namespace relnav::experiments {

namespace {

namespace fs = std::filesystem;

// 2D frame layout: a title bar, the agent's view, the graph panel, a status bar.
constexpr int kView = 256, kGraphW = 480, kGraphH = 256, kPad = 8, kTop = 30, kBottom = 44;
constexpr int kFrameW = kPad + kView + kPad + kGraphW + kPad;  // 760: even, as H.264's 4:2:0 needs
constexpr int kFrameH = kTop + kView + kBottom;                // 330
constexpr int kGraphShown = 12;  // nodes a 2D graph panel draws at most

// 3D frame layout: RGB over depth on the left, then the top-down map (its
// legend below it: 96 px) and the graph, all kCol3 high, two status lines.
constexpr int kView3 = 256, kTopdown3 = 424, kGraph3W = 480, kBottom3 = 52;
constexpr int kCol3 = 2 * kView3 + kPad;  // 520 = kTopdown3 + its 96 px legend
constexpr int kFrame3W = kPad + kView3 + kPad + kTopdown3 + kPad + kGraph3W + kPad;  // 1192
constexpr int kFrame3H = kTop + kCol3 + kBottom3;                                    // 602

std::string who_of(const LoadedCheckpoint& ck, const std::string& policy, bool sample) {
  if (!ck.model) return policy;
  return ck.meta.config.model + " (" + std::to_string(ck.meta.counters.env_steps) + " steps" +
         (sample ? ", sampled actions)" : ")");
}

// What ended a 3D episode, for the last frame and the summary line.
std::string outcome_3d(const Env3D& env, const StepOutput& so) {
  if (so.truncated) return "step limit reached";
  const int id = env.chosen_id();
  if (id == 0) return "nothing to choose within reach";
  const std::string what = env.world().info(id).category + "#" + std::to_string(id);
  return "chose " + what + (id == env.scene().target_id ? ", the target" : ", the twin");
}

void record_2d(RecordPlan& p) {
  const RecordPlan& a = p;
  LoadedCheckpoint& ck = p.checkpoint;
  const TaskConfig& task = p.task;
  const std::string who = who_of(ck, a.policy, a.sample);
  BatchedEnv envs(1, [&task](int) { return task.make_env(); }, 0, 1, kManualReset);
  const Env2D& env = static_cast<const Env2D&>(envs.env(0));
  const EnvSpec& spec = env.spec();

  const fs::path out(a.out);
  VideoSink sink(out, a.frames_dir, a.fps, {kFrameW, kFrameH});
  const int hold_frames = std::max(1, static_cast<int>(a.fps * a.hold + 0.5));
  int wins = 0;
  auto compose = [&](const cv::Mat& view, const cv::Mat& graph, const std::string& title, const std::string& status,
                     cv::Scalar border) {
    cv::Mat f(kFrameH, kFrameW, CV_8UC3, cv::Scalar(255, 255, 255));
    view.copyTo(f(cv::Rect(kPad, kTop, kView, kView)));
    graph.copyTo(f(cv::Rect(kPad + kView + kPad, kTop, kGraphW, kGraphH)));
    cv::rectangle(f, cv::Rect(kPad - 3, kTop - 3, kView + 6, kView + 6), border, 3);
    text(f, title, {kPad, 20}, 0.55);
    text(f, status, {kPad, kTop + kView + 28}, 0.5);
    return f;
  };

  Decision d;
  cv::Mat view, graph;
  std::string title;
  int64_t episode = 0;
  torch::Tensor memory;  // the recurrent state, with memory
  EpisodeHooks hooks;
  hooks.act = [&](const std::vector<int>&, std::vector<int>* actions) {
    const int k = static_cast<int>(episode);
    const Observation& obs = env.observation();
    const int correct = env.scene().correct_action();
    d = Decision{};
    d.probs.assign(static_cast<size_t>(spec.num_actions()), 1.f / spec.num_actions());
    if (ck.model) {
      d = model_decision(ck.model, obs, &memory);
      if (a.sample) {
        Rng rng(derive_seed(static_cast<uint64_t>(a.seed), static_cast<uint64_t>(k)));
        d.action = sampled_action(d.probs, rng);
      }
    } else if (a.policy == "oracle") {
      d.action = correct;
      std::fill(d.probs.begin(), d.probs.end(), 0.f);
      d.probs[static_cast<size_t>(correct)] = 1.f;
    } else {
      d.action = static_cast<int>(derive_seed(static_cast<uint64_t>(a.seed), static_cast<uint64_t>(k)) % 2);
    }
    cv::resize(to_bgr(obs.rgb), view, {kView, kView}, 0, 0, cv::INTER_NEAREST);
    // Up to 75 distractors: the goal's shapes and those the policy attends to
    // drawn large, the rest counted.
    const FocusedGraph shown = focus_graph(obs.graph, obs.goal, d.node_weights, kGraphShown);
    graph = graph_panel(shown.graph, spec.vocabulary, shown.weights, kGraphW, kGraphH);
    if (shown.left_out > 0) {
      char more[120];
      if (shown.weights.empty())
        std::snprintf(more, sizeof more, "+ %d distractors, not drawn", shown.left_out);
      else
        std::snprintf(more, sizeof more, "+ %d distractors, not drawn: %.0f%% of the attention", shown.left_out,
                      100.0 * shown.left_out_weight);
      text(graph, more, {8, kGraphH - 10}, 0.45, {90, 90, 90});
    }
    title = "goal: " + obs.goal.text + "    policy: " + who;
    char status[160];
    std::snprintf(status, sizeof status, "episode %d/%d  step 0  P(left) %.2f  P(right) %.2f", k + 1, a.episodes,
                  d.probs[0], d.probs[1]);
    sink.emit(compose(view, graph, title, status, {200, 200, 200}), hold_frames);
    (*actions)[0] = d.action;
  };
  // The choice: an arrow over the chosen half, the outcome in the border.
  hooks.on_step = [&](int, int64_t k, int, const StepOutput& so) {
    wins += so.info.success;
    cv::Mat chosen = view.clone();
    const int cx = d.action == 0 ? kView / 4 : 3 * kView / 4;
    const cv::Scalar col = so.info.success ? cv::Scalar(40, 160, 40) : cv::Scalar(40, 40, 200);
    cv::arrowedLine(chosen, {cx, kView - 12}, {cx, kView - 60}, col, 4, cv::LINE_AA, 0, 0.35);
    char status[160];
    std::snprintf(status, sizeof status, "episode %d/%d  step 1  action %s (p %.2f)  reward %.0f  %s",
                  static_cast<int>(k) + 1, a.episodes, spec.action_names[static_cast<size_t>(d.action)].c_str(),
                  d.probs[static_cast<size_t>(d.action)], so.reward, so.info.success ? "SUCCESS" : "FAILURE");
    sink.emit(compose(chosen, graph, title, status, col), hold_frames);
  };
  hooks.on_start = [&](int, int64_t k) {
    episode = k;
    if (ck.model) memory = ck.model->initial_memory(1);
  };
  play_episodes(envs, a.episodes, [&a](int64_t k) { return eval_episode_seed(static_cast<uint64_t>(a.seed), k); },
                hooks);
  sink.commit();
  std::printf("recorded %d episodes (%d successes), %d frames of %dx%d at %g fps -> %s\n", a.episodes, wins,
              sink.frames(), kFrameW, kFrameH, a.fps, fs::absolute(out).c_str());
}

// A 3D recording: the panels of each step's frame, the episode's end held,
// a line per episode and the summary.
class Recorder3D {
 public:
  explicit Recorder3D(RecordPlan& p)
      : a_(p),
        ck_(p.checkpoint),
        env_cfg_(p.task.env_3d()),
        who_(who_of(ck_, p.policy, p.sample)),
        envs_(1, [&task = p.task](int) { return task.make_env(); }, 0, 1, kManualReset),
        env_(static_cast<const Env3D&>(envs_.env(0))),
        spec_(env_.spec()),
        sink_(fs::path(p.out), p.frames_dir, p.fps, {kFrame3W, kFrame3H}),
        hold_frames_(std::max(1, static_cast<int>(p.fps * p.hold + 0.5))) {
    // One fixed scale for the whole video (per-frame scaling would flicker):
    // the room's longer side, so most of the room spans the colours; farther is red.
    // A home: two rooms' depth, what a view through a doorway reaches.
    max_depth_ = env_cfg_.explore ? 2 * env_cfg_.home.layout.max_room_side
                                  : std::max(env_cfg_.scene.room_size[0], env_cfg_.scene.room_size[1]);
    std::snprintf(depth_label_, sizeof depth_label_, "depth: blue 0 m .. red %.1f m", max_depth_);
  }

  void run() {
    EpisodeHooks hooks;
    hooks.on_start = [this](int, int64_t k) { start(k); };
    hooks.act = [this](const std::vector<int>&, std::vector<int>* actions) { (*actions)[0] = act(); };
    hooks.on_step = [this](int, int64_t k, int, const StepOutput& so) { stepped(k, so); };
    play_episodes(envs_, a_.episodes,
                  [this](int64_t k) { return eval_episode_seed(static_cast<uint64_t>(a_.seed), k); }, hooks);
    sink_.commit();
    std::string lens;
    for (int l : lengths_) lens += (lens.empty() ? "" : ",") + std::to_string(l);
    std::printf("recorded %d episodes (%d successes, mean SPL %.3f, steps %s), %d frames of %dx%d at %g fps -> %s\n",
                a_.episodes, wins_, spl_sum_ / a_.episodes, lens.c_str(), sink_.frames(), kFrame3W, kFrame3H, a_.fps,
                fs::absolute(fs::path(a_.out)).c_str());
  }

 private:
  // The panels of the current observation; the text is added by the caller.
  cv::Mat panels(const Observation& obs, const std::vector<float>& weights, cv::Scalar border) const {
    cv::Mat f(kFrame3H, kFrame3W, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::Mat rgb = fit(to_bgr(obs.rgb), kView3, kView3, {0, 0, 0});
    caption(rgb, "RGB " + std::to_string(obs.rgb.width) + "x" + std::to_string(obs.rgb.height));
    cv::Mat depth = fit(depth_colour(obs.depth, max_depth_), kView3, kView3, {0, 0, 0});
    caption(depth, depth_label_);
    const cv::Mat map = to_bgr(render_topdown_3d(env_.scene(), kTopdown3, path_, home_view(env_)));
    // The partial graph is small at first: a larger dpi keeps its labels readable.
    cv::Mat graph = graph_panel(obs.graph, spec_.vocabulary, weights, kGraph3W, kCol3, 108);
    caption(graph, weights.empty() ? "partial scene graph" : "partial scene graph: attention blue low .. red high");
    const int x1 = kPad + kView3 + kPad, x2 = x1 + kTopdown3 + kPad;
    rgb.copyTo(f(cv::Rect(kPad, kTop, kView3, kView3)));
    depth.copyTo(f(cv::Rect(kPad, kTop + kView3 + kPad, kView3, kView3)));
    map.copyTo(f(cv::Rect(x1, kTop, map.cols, map.rows)));
    graph.copyTo(f(cv::Rect(x2, kTop, kGraph3W, kCol3)));
    cv::rectangle(f, cv::Rect(kPad - 3, kTop - 3, kView3 + 6, kView3 + 6), border, 3);
    return f;
  }

  void start(int64_t k) {
    if (ck_.model) memory_ = ck_.model->initial_memory(1);
    seed_ = eval_episode_seed(static_cast<uint64_t>(a_.seed), k);
    path_.assign(1, env_.agent().position);
    oracle_ = Oracle3D();
    rng_.reseed(derive_seed(static_cast<uint64_t>(a_.seed), static_cast<uint64_t>(k)));
    std::snprintf(title_, sizeof title_, "episode %d/%d   goal: %s   policy: %s", static_cast<int>(k) + 1,
                  a_.episodes, env_.observation().goal.text.c_str(), who_.c_str());
    return_ = 0;
  }

  int act() {
    const Observation& obs = env_.observation();
    d_ = Decision{};
    if (ck_.model) {
      d_ = model_decision(ck_.model, obs, &memory_);
      if (a_.sample) d_.action = sampled_action(d_.probs, rng_);  // the episode's stream, as the random policy's
    } else if (a_.policy == "oracle") {
      d_.action = oracle_.act(env_);
      d_.probs.assign(static_cast<size_t>(spec_.num_actions()), 0.f);
      d_.probs[static_cast<size_t>(d_.action)] = 1.f;
    } else {
      d_.action = static_cast<int>(rng_.uniform_int(0, spec_.num_actions() - 1));
      d_.probs.assign(static_cast<size_t>(spec_.num_actions()), 1.f / spec_.num_actions());
    }
    // The frame shows what the agent saw, what it did there and what that earned.
    frame_ = panels(obs, d_.node_weights, {200, 200, 200});
    step_ = env_.episode_steps();
    return d_.action;
  }

  void stepped(int64_t k, const StepOutput& so) {
    return_ += so.reward;
    path_.push_back(env_.agent().position);
    char line[256];
    std::snprintf(line, sizeof line, "step %d/%d   action %s (p %.2f)   reward %+.3f   return %+.3f", step_ + 1,
                  env_cfg_.max_episode_steps, spec_.action_names[static_cast<size_t>(d_.action)].c_str(),
                  d_.probs[static_cast<size_t>(d_.action)], so.reward, return_);
    std::string probs = "P:";
    for (int i = 0; i < spec_.num_actions(); ++i) {
      char one[48];
      std::snprintf(one, sizeof one, "  %s %.2f", spec_.action_names[static_cast<size_t>(i)].c_str(),
                    d_.probs[static_cast<size_t>(i)]);
      probs += one;
    }
    text(frame_, title_, {kPad, 20}, 0.55);
    text(frame_, line, {kPad, kTop + kCol3 + 20}, 0.5);
    text(frame_, probs, {kPad, kTop + kCol3 + 42}, 0.45, {90, 90, 90});
    sink_.emit(frame_, step_ == 0 ? hold_frames_ : 1);  // the first view held: time to read the goal
    if (so.done) ended(k, so);
  }

  // The end: where it stopped, the outcome in the border, held.
  void ended(int64_t k, const StepOutput& so) {
    const Observation& obs = env_.observation();
    const bool won = so.info.success;
    wins_ += won;
    spl_sum_ += so.info.spl;
    lengths_.push_back(env_.episode_steps());
    const std::vector<float> weights =
        ck_.model ? model_decision(ck_.model, obs, &memory_, false).node_weights : std::vector<float>{};
    const cv::Scalar col = won ? cv::Scalar(40, 160, 40) : cv::Scalar(40, 40, 200);
    cv::Mat f = panels(obs, weights, col);
    const std::string why = outcome_3d(env_, so);
    char line[256];
    std::snprintf(line, sizeof line, "after step %d   %s: %s   SPL %.2f   return %+.3f", env_.episode_steps(),
                  won ? "SUCCESS" : "FAILURE", why.c_str(), so.info.spl, return_);
    text(f, title_, {kPad, 20}, 0.55);
    cv::putText(f, line, {kPad, kTop + kCol3 + 26}, cv::FONT_HERSHEY_SIMPLEX, 0.6, col, 2, cv::LINE_AA);
    sink_.emit(f, hold_frames_);
    std::printf("episode %d: seed %llu, %d steps, %s (%s), SPL %.3f, return %.3f\n", static_cast<int>(k) + 1,
                static_cast<unsigned long long>(seed_), env_.episode_steps(), won ? "SUCCESS" : "FAILURE",
                why.c_str(), so.info.spl, return_);
  }

  const RecordPlan& a_;
  LoadedCheckpoint& ck_;
  const Env3DConfig env_cfg_;
  const std::string who_;
  BatchedEnv envs_;
  const Env3D& env_;
  const EnvSpec& spec_;
  VideoSink sink_;
  const int hold_frames_;
  float max_depth_ = 0;
  char depth_label_[48];
  int wins_ = 0;
  double spl_sum_ = 0;
  std::vector<int> lengths_;
  std::vector<Vec3f> path_;
  uint64_t seed_ = 0;
  Oracle3D oracle_;
  Rng rng_;
  char title_[256];
  double return_ = 0;
  Decision d_;
  cv::Mat frame_;
  int step_ = 0;
  torch::Tensor memory_;  // the recurrent state, with memory
};

void record_3d(RecordPlan& p) { Recorder3D(p).run(); }

}  // namespace

void record_video(RecordPlan plan) {
  if (plan.checkpoint.model) plan.checkpoint.model->eval();
  if (plan.task.has_navigation()) record_3d(plan);
  else record_2d(plan);
}

}  // namespace relnav::experiments
