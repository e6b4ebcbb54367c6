// The runs a report reads: each run folder's config.json, metrics.csv and
// eval.json, and the scripted policies' evaluations.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/env/env.h"

namespace relnav::experiments {

// (env steps, value) points of a training curve.
using Curve = std::vector<std::pair<int64_t, double>>;

// An evaluation of a snapshot or of the final checkpoint: eval SR against
// training time.
struct EvalPoint {
  int64_t env_steps = 0;
  double wall_s = 0;  // training wall time at env_steps (metrics.csv), evaluation not included
  double sr = 0;
};

struct RunRecord {
  std::string setting, model;  // from the folder layout <setting>/<model>/seed<k>
  uint64_t seed = 0;
  std::filesystem::path dir;
  // A scripted policy's evaluation (<setting>/<policy>/eval.json from
  // `relnav eval --policy`): no training, no seed.
  bool scripted = false;
  bool evaluated = false;
  double eval_sr = 0, eval_se = 0;
  int64_t eval_episodes = 0;
  std::optional<uint64_t> eval_seed;  // eval.json's "seed", where it has one
  bool eval_sampled = false;          // eval.json's "policy" is "sample" (`relnav eval --sample`)
  bool has_spl = false;  // the evaluation gave SPL and episode length (3D)
  double eval_spl = 0, eval_length = 0;
  // How the evaluation's episodes ended (index: Outcome: target, twin,
  // nothing in reach, step limit), where eval.json counts them.
  bool has_outcomes = false;
  std::array<int64_t, kNumOutcomes> outcomes{};
  // The share of evaluation episodes whose agent reached the goal's room
  // (the exploratory task), where eval.json counts them.
  bool has_goal_room = false;
  double goal_room_rate = 0;
  int64_t env_steps = 0;  // trained, from the last metrics row
  double wall_s = 0;
  double steps_per_s = 0;  // the last metrics row's; 0 where metrics.csv has no such column
  Curve curve;      // env steps, training-window SR
  Curve spl_curve;  // env steps, training-window SPL, where logged
  Curve wall_curve; // env steps, training wall time
  // The snapshots' evaluations (evals/step_N.json, from a sweep's
  // eval.snapshots) by env steps, then the final checkpoint's (eval.json);
  // empty when the run has no snapshot evaluation.
  std::vector<EvalPoint> eval_points;
};

// Every run folder (one holding config.json and metrics.csv) under `dir`, and
// every scripted policy's folder (an eval.json whose "policy" is random or
// oracle, without config.json), sorted by setting, model and seed. Throws
// std::runtime_error for an unreadable or malformed file, naming it.
std::vector<RunRecord> collect_runs(const std::filesystem::path& dir);

// metrics.csv's columns by name (env_steps, success_rate and wall_s; spl and
// steps_per_s where present) into `run`: its curves, its last row's steps,
// time and speed. A last row cut short (a run stopped while writing it) is
// left out. Throws std::runtime_error naming the file.
void read_metrics(const std::filesystem::path& csv, RunRecord* run);

// A run folder's evals/step_N.json (success_rate, trained_env_steps) into
// run->eval_points, with the final evaluation last; read_metrics and
// read_eval first. Throws std::runtime_error naming a malformed file.
void read_snapshot_evals(const std::filesystem::path& run_dir, RunRecord* run);

// An eval.json's success_rate, std_error and episodes (and spl,
// episode_length, outcomes and goal_room_entered, where given) into `run`. Throws
// std::runtime_error naming the file.
void read_eval(const std::filesystem::path& eval_json, RunRecord* run);

// The JSON in a file; std::runtime_error naming it when it is not JSON.
nlohmann::json read_json_file(const std::filesystem::path& p);
nlohmann::ordered_json read_ordered_json_file(const std::filesystem::path& p);

}  // namespace relnav::experiments
