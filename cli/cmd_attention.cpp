// relnav attention: pictures of a run's node attention (experiments/attention.h):
// over training on one 2D episode (the seed report's Figure 8), or over one
// 3D episode as its scene graph grows.
#include <memory>
#include <stdexcept>
#include <string>

#include "cli/commands.h"
#include "cli/number_flags.h"
#include "experiments/attention.h"

namespace relnav::cli {

namespace {

struct AttentionArgs {
  std::string run, out;
  long long episode = 0, seed = 0;
  int panels = 6, scale = 2;
};

void run_attention(const AttentionArgs& a) {
  if (a.panels < 2) throw std::invalid_argument("--panels must be at least 2");
  if (a.scale < 1 || a.scale > 8) throw std::invalid_argument("--scale must be in 1..8");
  if (a.seed < 0 || a.seed >= (1ll << 31)) throw std::invalid_argument("--seed must be in 0..2^31-1");
  experiments::AttentionOptions o;
  o.run = a.run;
  o.out = a.out;
  o.episode = a.episode;
  o.seed = a.seed;
  o.panels = a.panels;
  o.scale = a.scale;
  experiments::write_attention_figure(o);
}

}  // namespace

void add_attention_command(CLI::App& app) {
  auto a = std::make_shared<AttentionArgs>();
  CLI::App* c = app.add_subcommand("attention", "Draw a run's node attention: over training on one 2D episode, or over one 3D episode as its graph grows");
  c->add_option("--run", a->run, "Training run folder (checkpoint.pt, snapshots/)")->required();
  c->add_option("--out", a->out, "PNG file to write")->required();
  add_number_option(c, "--seed", &a->seed, "Evaluation seed of the episode");
  add_number_option(c, "--episode", &a->episode, 0LL, (1LL << 32) - 1, "Episode index within that seed");
  add_number_option(c, "--panels", &a->panels, "Checkpoints (2D) or episode steps (3D) to show, evenly spaced (first and last always)");
  add_number_option(c, "--scale", &a->scale, "Pixel scale of each picture");
  c->callback([a] { run_attention(*a); });
}

}  // namespace relnav::cli
