// relnav record: episode videos (H.264 in MP4) of a policy playing held-out
// episodes, each frame the agent's view beside the scene graph coloured by
// the policy's node attention, with the goal, action, probability and reward.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "cli/commands.h"
#include "graph/graph_picture.h"
#include "policy/checkpoint.h"
#include "policy/trainer.h"
#include "sim/env_2d.h"
#include "sim/file_io.h"

namespace relnav::cli {

namespace {

namespace fs = std::filesystem;

struct RecordArgs {
  std::string task = "2d", checkpoint, policy, out, frames_dir, distractors, dummy_types;
  long long seed = 0;
  int episodes = 4;
  double fps = 10, hold = 1.0;
};

// Frame layout: a title bar, the agent's view, the graph panel, a status bar.
constexpr int kView = 256, kGraphW = 480, kGraphH = 256, kPad = 8, kTop = 30, kBottom = 44;
constexpr int kFrameW = kPad + kView + kPad + kGraphW + kPad;  // 760: even, as H.264's 4:2:0 needs
constexpr int kFrameH = kTop + kView + kBottom;                // 330

struct Decision {
  int action = 0;
  std::vector<float> probs;         // per action
  std::vector<float> node_weights;  // empty when the policy has none
};

cv::Mat to_bgr(const ImageU8& img) {
  cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<uint8_t*>(img.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double size, cv::Scalar colour = {20, 20, 20}) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, size, colour, 1, cv::LINE_AA);
}

// The graph picture, scaled to fit its panel and centred on white.
cv::Mat graph_panel(const SceneGraph& g, const Vocabulary& vocab, const std::vector<float>& weights) {
  GraphPictureOptions opt;
  opt.show_contains = g.num_nodes() <= 12;  // containment edges swamp big graphs
  if (!weights.empty()) {
    const auto [lo, hi] = std::minmax_element(weights.begin(), weights.end());
    for (float w : weights) opt.node_fill.push_back(attention_colour(*hi > *lo ? (w - *lo) / (*hi - *lo) : 0.5f));
  }
  const std::vector<uint8_t> png = render_graph_png(g, vocab, opt);
  const cv::Mat pic = cv::imdecode(png, cv::IMREAD_COLOR);
  cv::Mat panel(kGraphH, kGraphW, CV_8UC3, cv::Scalar(255, 255, 255));
  if (pic.empty()) return panel;
  const double s = std::min({1.0, static_cast<double>(kGraphW) / pic.cols, static_cast<double>(kGraphH) / pic.rows});
  cv::Mat fit;
  cv::resize(pic, fit, {}, s, s, cv::INTER_AREA);
  fit.copyTo(panel(cv::Rect((kGraphW - fit.cols) / 2, (kGraphH - fit.rows) / 2, fit.cols, fit.rows)));
  return panel;
}

cv::Mat compose(const cv::Mat& view, const cv::Mat& graph, const std::string& title, const std::string& status,
                cv::Scalar border) {
  cv::Mat f(kFrameH, kFrameW, CV_8UC3, cv::Scalar(255, 255, 255));
  view.copyTo(f(cv::Rect(kPad, kTop, kView, kView)));
  graph.copyTo(f(cv::Rect(kPad + kView + kPad, kTop, kGraphW, kGraphH)));
  cv::rectangle(f, cv::Rect(kPad - 3, kTop - 3, kView + 6, kView + 6), border, 3);
  text(f, title, {kPad, 20}, 0.55);
  text(f, status, {kPad, kTop + kView + 28}, 0.5);
  return f;
}

void run_record(const RecordArgs& a) {
  if (a.task != "2d") throw std::invalid_argument("--task: unknown task '" + a.task + "' (known: 2d)");
  if (a.checkpoint.empty() == a.policy.empty())
    throw std::invalid_argument("give exactly one of --checkpoint and --policy");
  if (!a.policy.empty() && a.policy != "random" && a.policy != "oracle")
    throw std::invalid_argument("--policy must be random or oracle, got '" + a.policy + "'");
  if (a.episodes < 1) throw std::invalid_argument("--episodes must be at least 1");
  if (!(a.fps >= 1 && a.fps <= 120)) throw std::invalid_argument("--fps must be in 1..120");
  if (!(a.hold > 0 && a.hold <= 10)) throw std::invalid_argument("--hold must be in (0, 10] seconds");
  if (a.seed < 0 || a.seed >= (1ll << 31)) throw std::invalid_argument("--seed must be in 0..2^31-1");
  const fs::path out(a.out);
  if (out.extension() != ".mp4") throw std::invalid_argument("--out must name an .mp4 file");

  TrainConfig cfg;
  LoadedCheckpoint ck;
  std::string who = a.policy;
  if (!a.checkpoint.empty()) {
    ck = load_checkpoint(a.checkpoint);
    cfg = ck.meta.config;
    ck.model->eval();
    who = cfg.model + " (" + std::to_string(ck.meta.counters.env_steps) + " steps)";
  }
  if (!a.distractors.empty()) set_config_value(&cfg, "distractors", a.distractors);
  if (!a.dummy_types.empty()) set_config_value(&cfg, "dummy_types", a.dummy_types);
  cfg.env2d.validate();
  Env2D env(cfg.env2d);
  const EnvSpec& spec = env.spec();

  ensure_writable_dir(out.parent_path().empty() ? fs::path(".") : out.parent_path());
  if (!a.frames_dir.empty()) ensure_writable_dir(a.frames_dir);
  // The container follows the file name, so the temporary keeps ".mp4".
  const fs::path tmp = out.parent_path() / ("." + out.stem().string() + ".tmp.mp4");
  cv::VideoWriter video(tmp.string(), cv::VideoWriter::fourcc('a', 'v', 'c', '1'), a.fps, {kFrameW, kFrameH});
  if (!video.isOpened()) {
    fs::remove(tmp);
    throw std::runtime_error("cannot write H.264 MP4 " + out.string() +
                             ": OpenCV's video backend has no avc1 encoder (install FFmpeg with libx264 or openh264)");
  }
  const int hold_frames = std::max(1, static_cast<int>(a.fps * a.hold + 0.5));
  int frame_no = 0, wins = 0;
  auto emit = [&](const cv::Mat& f) {
    video.write(f);
    if (!a.frames_dir.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", frame_no);
      std::vector<uint8_t> png;
      cv::imencode(".png", f, png);
      write_file_atomic(fs::path(a.frames_dir) / name, png);
    }
    ++frame_no;
  };

  for (int k = 0; k < a.episodes; ++k) {
    const Observation& obs = env.reset(eval_episode_seed(static_cast<uint64_t>(a.seed), k));
    const int correct = env.scene().correct_action();
    Decision d;
    d.probs.assign(static_cast<size_t>(spec.num_actions()), 1.f / spec.num_actions());
    if (ck.model) {
      torch::NoGradGuard ng;
      const PolicyOutput po = ck.model->forward(ck.model->make_input({&obs}));
      const torch::Tensor p = torch::softmax(po.logits, -1)[0].contiguous();
      d.probs.assign(p.data_ptr<float>(), p.data_ptr<float>() + p.numel());
      d.action = static_cast<int>(po.logits.argmax(-1).item<int64_t>());
      if (po.node_weights.defined()) {
        const torch::Tensor w = po.node_weights.contiguous();
        d.node_weights.assign(w.data_ptr<float>(), w.data_ptr<float>() + w.numel());
      }
    } else if (a.policy == "oracle") {
      d.action = correct;
      std::fill(d.probs.begin(), d.probs.end(), 0.f);
      d.probs[static_cast<size_t>(correct)] = 1.f;
    } else {
      d.action = static_cast<int>(derive_seed(static_cast<uint64_t>(a.seed), static_cast<uint64_t>(k)) % 2);
    }
    cv::Mat view;
    cv::resize(to_bgr(obs.rgb), view, {kView, kView}, 0, 0, cv::INTER_NEAREST);
    const cv::Mat graph = graph_panel(obs.graph, spec.vocabulary, d.node_weights);
    const std::string title = "goal: " + obs.goal.text + "    policy: " + who;
    char status[160];
    std::snprintf(status, sizeof status, "episode %d/%d  step 0  P(left) %.2f  P(right) %.2f", k + 1, a.episodes,
                  d.probs[0], d.probs[1]);
    const cv::Mat before = compose(view, graph, title, status, {200, 200, 200});
    for (int i = 0; i < hold_frames; ++i) emit(before);

    // The choice: an arrow over the chosen half, the outcome in the border.
    const StepOutput so = env.step(d.action);
    wins += so.info.success;
    cv::Mat chosen = view.clone();
    const int cx = d.action == 0 ? kView / 4 : 3 * kView / 4;
    const cv::Scalar col = so.info.success ? cv::Scalar(40, 160, 40) : cv::Scalar(40, 40, 200);
    cv::arrowedLine(chosen, {cx, kView - 12}, {cx, kView - 60}, col, 4, cv::LINE_AA, 0, 0.35);
    std::snprintf(status, sizeof status, "episode %d/%d  step 1  action %s (p %.2f)  reward %.0f  %s", k + 1,
                  a.episodes, spec.action_names[static_cast<size_t>(d.action)].c_str(),
                  d.probs[static_cast<size_t>(d.action)], so.reward, so.info.success ? "SUCCESS" : "FAILURE");
    const cv::Mat after = compose(chosen, graph, title, status, col);
    for (int i = 0; i < hold_frames; ++i) emit(after);
  }
  video.release();
  std::error_code ec;
  fs::rename(tmp, out, ec);
  if (ec) {
    fs::remove(tmp);
    throw std::runtime_error("cannot write " + out.string() + ": " + ec.message());
  }
  std::printf("recorded %d episodes (%d successes), %d frames of %dx%d at %g fps -> %s\n", a.episodes, wins,
              frame_no, kFrameW, kFrameH, a.fps, fs::absolute(out).c_str());
}

}  // namespace

void add_record_command(CLI::App& app) {
  auto a = std::make_shared<RecordArgs>();
  CLI::App* c = app.add_subcommand("record", "Record a video (H.264 MP4) of a policy playing held-out episodes");
  c->add_option("--task", a->task, "Task: 2d");
  c->add_option("--checkpoint", a->checkpoint, "checkpoint.pt of a training run");
  c->add_option("--policy", a->policy, "Instead of a checkpoint: random or oracle");
  c->add_option("--seed", a->seed, "Evaluation seed of the episodes");
  c->add_option("--episodes", a->episodes, "Number of episodes");
  c->add_option("--fps", a->fps, "Frame rate");
  c->add_option("--hold", a->hold, "Seconds each state is shown");
  c->add_option("--distractors", a->distractors, "Override the distractor range MIN:MAX");
  c->add_option("--dummy-types", a->dummy_types, "Override the dummy types");
  c->add_option("--frames-dir", a->frames_dir, "Also write every frame as a PNG here");
  c->add_option("--out", a->out, "Video file (.mp4)")->required();
  c->callback([a] { run_record(*a); });
}

}  // namespace relnav::cli
