// Pictures of a policy's node attention. 2D: one fixed episode drawn with
// each shape coloured by the attention, once per checkpoint kept over a
// training run (the seed report's Figure 8). 3D and explore: the last
// checkpoint plays one held-out episode, and each panel shows the view at a
// step over the partial scene graph as it has grown, coloured by attention.
#pragma once

#include <cstdint>
#include <string>

namespace relnav::experiments {

struct AttentionOptions {
  std::string run, out;  // training run folder (checkpoint.pt, snapshots/); PNG to write
  int64_t episode = 0, seed = 0;  // evaluation seed < 2^31 and episode index within it
  int panels = 6;        // checkpoints (2D) or steps (3D) shown, evenly spaced, first and last always (>= 2)
  int scale = 2;         // pixel scale of each picture (1..8)
};

// Writes the figure atomically and prints one summary line. Throws
// std::invalid_argument for a run without checkpoints or a model without node
// attention, std::runtime_error for I/O.
void write_attention_figure(const AttentionOptions& options);

}  // namespace relnav::experiments
