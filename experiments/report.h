// relnav report: aggregates the runs of a sweep folder into summary.csv, a
// Markdown table (mean +- std over seeds) and SR-vs-env-steps plots. The runs
// are read by report_runs.h, their statistics are report_stats.h, the tables
// report_tables.h and each file's writer report_writers.h.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/report_runs.h"
#include "experiments/report_stats.h"

namespace relnav::experiments {

struct ReportOptions {
  std::filesystem::path out;          // folder for the files
  std::string name = "summary";       // <name>.md
  std::filesystem::path reference;    // optional JSON of published numbers (docs/file-formats.md)
  bool plots = true;
  std::filesystem::path videos_from;  // where to look for .mp4 and attention pictures; empty = out
  double sr_mark = 0.9;               // the "env steps to training SR" column's level
  // For the page's "made by" lines: the runs' folder and the command that
  // made the report (empty: left out).
  std::filesystem::path runs_dir;
  std::string command;
};

struct ReportFiles {
  std::filesystem::path csv, markdown, html;
  std::vector<std::filesystem::path> plots;
};

// Writes summary.csv, <name>.md, sr_<setting>.png (gnuplot) and <name>.html
// (one self-contained page: the tables, the plots, and the episode videos and
// attention figure found under videos_from, embedded), all or nothing: staged
// in a hidden folder in `out`, moved in once all are written and synced.
// Throws std::runtime_error (no runs, unreadable reference, gnuplot missing).
ReportFiles write_report(const std::vector<RunRecord>& runs, const ReportOptions& opts);

}  // namespace relnav::experiments
