// A report's files, one writer per format: summary.csv (report_csv.cpp), the
// Markdown tables (report_markdown.cpp), the self-contained HTML page
// (report_html.cpp) and the gnuplot pictures (report_plot.cpp).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/report_tables.h"

namespace relnav::experiments {

// summary.csv: a row per run, scripted policies' training cells empty.
std::string csv_text(const std::vector<RunRecord>& runs, double sr_mark);

// <name>.md: the title, then each setting's table, plots and note.
std::string markdown_text(const ReportTables& tables);

// <name>.html: what the Markdown shows, with the plots (PNGs in `plot_dir`)
// embedded, then the attention figures, scene folders and episode videos
// found under `out` and `videos_from`, embedded too.
std::string html_text(const ReportTables& tables, const std::filesystem::path& plot_dir,
                      const std::filesystem::path& out, const std::filesystem::path& videos_from);

// Tics for an axis from 0 to `max_value`: a step of 1, 2, 2.5 or 5 times a
// power of ten giving 4 to 10 tics, each labelled with a k or M suffix and as
// many decimals as the step needs (0, 500, 1k, 1.5k; 0, 0.25M, 0.5M), so no
// two share a label. An empty or non-positive range gives the tic 0 alone.
std::vector<std::pair<double, std::string>> step_axis_ticks(double max_value);

// Draws `plot` with gnuplot into dir/<plot.png> (atomically) from its data,
// written to dir/<plot.dat>. Throws std::runtime_error (gnuplot missing or
// failing, an incomplete picture).
void draw_plot(const SettingPlot& plot, const std::filesystem::path& dir);

}  // namespace relnav::experiments
