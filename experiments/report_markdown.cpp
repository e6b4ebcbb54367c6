#include "experiments/report_writers.h"

namespace relnav::experiments {

namespace {

std::string markdown_row(const std::vector<std::string>& cells) {
  std::string md = "|";
  for (const std::string& c : cells) md += " " + c + " |";
  return md + "\n";
}

std::string markdown_setting(const SettingTable& t) {
  std::string md = "\n## " + t.title + "\n\n";
  md += markdown_row(t.head);
  md += "|";
  for (size_t c = 0; c < t.head.size(); ++c) md += " --- |";
  md += "\n";
  for (const auto& row : t.rows) md += markdown_row(row);
  if (!t.measured.empty()) md += "\n" + t.measured + "\n";
  if (!t.config.empty())
    md += "\n<details><summary>Settings of this table's runs (the first run's keys)</summary>\n\n```json\n" + t.config +
          (t.config.back() == '\n' ? "" : "\n") + "```\n</details>\n";
  for (const SettingPlot& p : t.plots) md += "\n![" + p.alt + "](" + p.png + ")\n";
  if (t.note) md += "\n" + *t.note + "\n";
  return md;
}

}  // namespace

std::string markdown_text(const ReportTables& tables) {
  std::string md = "# " + tables.title + "\n\n";
  for (const auto& [what, value] : tables.made_by)
    md += "- " + what + ": " + (what == "command" ? "`" + value + "`" : value) + "\n";
  if (!tables.made_by.empty()) md += "\n";
  if (tables.note) md += *tables.note + "\n\n";
  md +=
      "SR: success rate on held-out evaluation episodes (greedy or sampled actions, as each section says), "
      "mean ± sample std over seeds (each seed's standard error in `summary.csv`). Written by `relnav report`.\n";
  for (const SettingTable& t : tables.settings) md += markdown_setting(t);
  return md;
}

}  // namespace relnav::experiments
