// The files `relnav env2d` writes for one episode (formats in docs/file-formats.md, "Episode folders of relnav env2d").
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/base/file_io.h"
#include "sim/task2d/env_2d.h"

namespace relnav {

// episode.json: seed, image size, goal, correct action and every shape.
nlohmann::json episode_2d_json(const Env2D& env, uint64_t seed);

// PNG bytes of an RGB image. Throws std::runtime_error.
std::vector<uint8_t> encode_png_rgb(const ImageU8& img);

// Writes DIR/<seed>/{rgb.png,graph.json,graph.png,episode.json} for the
// episode `env` was last reset to, all or nothing.
void write_episode_2d(const Env2D& env, uint64_t seed, const std::filesystem::path& dir, Sync sync = Sync::kNow);

}  // namespace relnav
