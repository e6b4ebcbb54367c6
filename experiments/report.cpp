#include "experiments/report.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "experiments/report_writers.h"
#include "sim/base/file_io.h"
#include "sim/base/provenance.h"
#include "sim/task/config_values.h"

namespace relnav::experiments {

namespace fs = std::filesystem;

namespace {

// The 3D learning-speed goal's budget: eval SR after 5 minutes of training.
constexpr double kTimeToSrWithinS = 300;

// "12 trained (3.4 h of training wall time), 2 scripted evaluations".
std::string runs_text(const std::vector<RunRecord>& runs) {
  int trained = 0, scripted = 0;
  double wall = 0;
  for (const RunRecord& r : runs) {
    if (r.scripted) {
      ++scripted;
      continue;
    }
    ++trained;
    wall += r.wall_s;
  }
  char text[160];
  std::snprintf(text, sizeof text, "%d trained (%.2f h of training wall time in all), %d scripted evaluation%s", trained,
                wall / 3600, scripted, scripted == 1 ? "" : "s");
  return text;
}

std::vector<std::pair<std::string, std::string>> made_by(const std::vector<RunRecord>& runs, const ReportOptions& o) {
  std::vector<std::pair<std::string, std::string>> lines;
  if (!o.command.empty()) lines.emplace_back("command", o.command);
  lines.emplace_back("relnav", std::string("commit ") + relnav_commit());
  lines.emplace_back("machine", machine_summary());
  lines.emplace_back("written", utc_now_text());
  lines.emplace_back("runs", runs_text(runs));
  return lines;
}

// write_report's body: every file into `stage`, named in `staged`, in the
// order summary.csv, each setting's plots, <name>.html, <name>.md.
ReportFiles write_staged_report(const std::vector<RunRecord>& runs, const ReportOptions& opts,
                                const nlohmann::ordered_json& ref, const fs::path& stage,
                                std::vector<std::string>* staged) {
  auto in_stage = [&](const std::string& file) {
    staged->push_back(file);
    return stage / file;
  };
  ReportFiles files;
  files.csv = opts.out / "summary.csv";
  write_file_atomic(in_stage("summary.csv"), csv_text(runs, opts.sr_mark), Sync::kByCaller);

  const std::vector<std::string> settings = report_settings(runs, ref), models = report_models(runs, ref);
  ReportTables tables = report_head(ref, fs::absolute(opts.runs_dir).lexically_normal().filename().string(), settings);
  tables.made_by = made_by(runs, opts);
  auto add_table = [&](SettingTable t) {
    if (!opts.plots) t.plots.clear();  // the pages show the plots drawn
    for (const SettingPlot& p : t.plots) {
      in_stage(p.png);
      in_stage(p.dat);
      draw_plot(p, stage);
      files.plots.push_back(opts.out / p.png);
    }
    tables.settings.push_back(std::move(t));
  };
  for (const std::string& s : settings) add_table(setting_table(runs, ref, models, s, opts.sr_mark));
  if (auto t = time_to_sr_table(runs, ref, models, settings, kTimeToSrWithinS)) add_table(std::move(*t));
  files.html = opts.out / (opts.name + ".html");
  write_file_atomic(in_stage(opts.name + ".html"), html_text(tables, stage, opts.out, opts.videos_from),
                    Sync::kByCaller);
  files.markdown = opts.out / (opts.name + ".md");
  write_file_atomic(in_stage(opts.name + ".md"), markdown_text(tables), Sync::kByCaller);
  return files;
}

// The name becomes file names in opts.out: nothing that could leave it.
void check_report_name(const std::string& name) {
  const bool plain = !name.empty() && name != "." && name != ".." &&
                     std::all_of(name.begin(), name.end(), [](char c) {
                       return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
                     });
  if (!plain)
    throw std::invalid_argument("report name '" + printable(name) +
                                "' may hold only letters, digits, '_', '-' and '.' (it names files in the output folder)");
}

// `e`'s message with the staging folder replaced by the files' destination.
std::runtime_error naming_destination(const std::runtime_error& e, const fs::path& stage, const fs::path& out) {
  std::string msg = e.what();
  const std::string from = stage.string();
  for (size_t at; (at = msg.find(from)) != std::string::npos;) msg.replace(at, from.size(), out.string());
  return std::runtime_error(msg);
}

}  // namespace

ReportFiles write_report(const std::vector<RunRecord>& runs, const ReportOptions& opts) {
  if (runs.empty()) throw std::runtime_error("no runs to report (no folder with config.json and metrics.csv)");
  check_report_name(opts.name);
  nlohmann::ordered_json ref = nlohmann::ordered_json::object();
  if (!opts.reference.empty()) ref = read_ordered_json_file(opts.reference);
  ensure_writable_dir(opts.out);
  // All or nothing: every file is written into a hidden folder in `out` first
  // and moved beside the runs only once the last one is written.
  StagedDir stage(opts.out / ("." + opts.name + "-report"));
  std::vector<std::string> staged;
  ReportFiles files;
  try {
    files = write_staged_report(runs, opts, ref, stage.path(), &staged);
  } catch (const std::runtime_error& e) {  // name the files' destination, not the staging folder
    throw naming_destination(e, stage.path(), opts.out);
  }
  sync_filesystem(stage.path());
  for (const std::string& f : staged) {
    std::error_code ec;
    fs::rename(stage.path() / f, opts.out / f, ec);
    if (ec) throw std::runtime_error("cannot write " + (opts.out / f).string() + ": " + ec.message());
  }
  sync_filesystem(opts.out);
  return files;
}

}  // namespace relnav::experiments
