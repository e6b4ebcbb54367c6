#include "experiments/report_writers.h"

namespace relnav::experiments {

namespace {

// The outcome counts, each followed by a comma; empty cells where not counted.
std::string outcome_cells(const RunRecord& r) {
  std::string cells;
  for (int64_t n : r.outcomes) cells += (r.has_outcomes ? std::to_string(n) : "") + ",";
  return cells;
}

std::string csv_row(const RunRecord& r, double sr_mark) {
  const int64_t reach = steps_to_sr(r, sr_mark);
  return r.setting + "," + r.model + "," + (r.scripted ? "" : std::to_string(r.seed)) + "," +
         (r.scripted ? "" : std::to_string(r.env_steps)) + "," + (r.scripted ? "" : number_text("%.1f", r.wall_s)) +
         "," + (r.curve.empty() ? "" : number_text("%.4f", r.curve.back().second)) + "," +
         (r.evaluated ? number_text("%.4f", r.eval_sr) + "," + number_text("%.4f", r.eval_se) + "," +
                            std::to_string(r.eval_episodes)
                      : ",,") +
         "," + (r.has_spl ? number_text("%.4f", r.eval_spl) + "," + number_text("%.2f", r.eval_length) : ",") + "," +
         (r.steps_per_s > 0 ? number_text("%.1f", r.steps_per_s) : "") + "," +
         (reach >= 0 ? std::to_string(reach) : "") + "," + outcome_cells(r) +
         (r.has_goal_room ? number_text("%.4f", r.goal_room_rate) : "") + "," + r.dir.string() + "\n";
}

}  // namespace

std::string csv_text(const std::vector<RunRecord>& runs, double sr_mark) {
  std::string csv =
      "setting,model,seed,env_steps,wall_s,final_window_sr,eval_sr,eval_std_error,eval_episodes,eval_spl,"
      "eval_episode_length,steps_per_s,steps_to_sr_mark,outcome_target,outcome_twin,outcome_nothing_in_reach,"
      "outcome_step_limit,eval_goal_room_rate,dir\n";
  for (const RunRecord& r : runs) csv += csv_row(r, sr_mark);
  return csv;
}

}  // namespace relnav::experiments
