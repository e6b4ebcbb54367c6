#include "experiments/report.h"

#include "sim/task/config_values.h"

#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include <nlohmann/json.hpp>

#include "sim/io/file_io.h"

namespace relnav::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

template <typename Json = json>
Json read_json(const fs::path& p) {
  try {
    return Json::parse(read_file(p));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(p.string() + ": not valid JSON (" + e.what() + ")");
  }
}

// Columns of metrics.csv by name, so added columns do not break old runs.
void read_metrics(const fs::path& p, RunRecord* r) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) head.push_back(c);
  }
  auto find = [&](const char* name) { return static_cast<size_t>(std::find(head.begin(), head.end(), name) - head.begin()); };
  auto col = [&](const char* name) {
    const size_t c = find(name);
    if (c == head.size()) throw std::runtime_error(p.string() + ": no column '" + name + "'");
    return c;
  };
  const size_t c_steps = col("env_steps"), c_sr = col("success_rate"), c_wall = col("wall_s");
  const size_t c_spl = find("spl"), c_sps = find("steps_per_s");  // head.size() where absent
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (cells.size() != head.size()) {
      if (in.peek() == EOF) break;  // a row cut short by a run that was stopped
      throw std::runtime_error(p.string() + ": row " + std::to_string(row) + " has " + std::to_string(cells.size()) +
                               " cells, the header " + std::to_string(head.size()));
    }
    try {
      r->env_steps = std::stoll(cells[c_steps]);
      r->wall_s = std::stod(cells[c_wall]);
      r->curve.emplace_back(r->env_steps, std::stod(cells[c_sr]));
      if (c_spl < head.size()) r->spl_curve.emplace_back(r->env_steps, std::stod(cells[c_spl]));
      if (c_sps < head.size()) r->steps_per_s = std::stod(cells[c_sps]);
    } catch (const std::exception&) {
      throw std::runtime_error(p.string() + ": row " + std::to_string(row) + " is not numeric");
    }
  }
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string steps_text(double s) {
  if (s >= 1e6) return fmt("%.2fM", s / 1e6);
  if (s >= 1e3) return fmt("%.1fk", s / 1e3);
  return fmt("%.0f", s);
}

// Draws the curves of one setting with gnuplot into `png` (atomically).
void plot_setting(const std::string& title, const std::string& ylabel,
                  const std::vector<std::pair<std::string, BandCurve>>& curves, const fs::path& png) {
  const fs::path dat = png.parent_path() / (png.stem().string() + ".dat");
  std::string data;
  for (const auto& [model, c] : curves) {
    data += "# " + model + "\n";
    for (size_t i = 0; i < c.steps.size(); ++i)
      data += std::to_string(c.steps[i]) + " " + fmt("%.5f", c.mean[i]) + " " + fmt("%.5f", c.lo[i]) + " " +
              fmt("%.5f", c.hi[i]) + "\n";
    data += "\n\n";  // gnuplot: a new index
  }
  write_file_atomic(dat, data, Sync::kByCaller);
  const fs::path tmp = png.parent_path() / ("." + png.filename().string() + ".tmp");
  std::string script = "set terminal pngcairo size 900,540 font 'DejaVu Sans,11' noenhanced\n";
  script += "set output '" + tmp.string() + "'\n";
  script += "set title \"" + title + "\"\n";
  script +=
      "set xlabel 'environment steps'\nset ylabel '" + ylabel + "'\n"
      "set yrange [0:1.02]\nset grid\nset key bottom right\nset format x '%.0s%c'\n";
  std::string plot = "plot ";
  for (size_t i = 0; i < curves.size(); ++i) {
    const std::string lc = " lc " + std::to_string(i + 1);
    plot += (i ? ", " : "") + std::string("'") + dat.string() + "' index " + std::to_string(i) +
            " using 1:3:4 with filledcurves fs transparent solid 0.2 noborder" + lc + " notitle, '' index " +
            std::to_string(i) + " using 1:2 with lines lw 2" + lc + " title '" + curves[i].first + "'";
  }
  script += plot + "\n";
  FILE* gp = ::popen("gnuplot 2>&1", "w");
  if (!gp) throw std::runtime_error("cannot start gnuplot (install gnuplot-nox)");
  std::fwrite(script.data(), 1, script.size(), gp);
  const int rc = ::pclose(gp);
  // gnuplot exits 0 even when its output could not be written (a full disk):
  // the picture must end in its IEND chunk.
  static const std::string kPngEnd("\0\0\0\0IEND\xae\x42\x60\x82", 12);
  bool whole = false;
  if (rc == 0) {
    std::ifstream in(tmp, std::ios::binary | std::ios::ate);
    const auto end_size = static_cast<std::streamoff>(kPngEnd.size());
    if (in && in.tellg() > end_size) {
      std::string tail(kPngEnd.size(), '\0');
      in.seekg(-end_size, std::ios::end);
      whole = in.read(tail.data(), end_size) && tail == kPngEnd;
    }
  }
  if (!whole) {
    std::error_code ec;
    fs::remove(tmp, ec);
    if (WIFEXITED(rc) && WEXITSTATUS(rc) == 127) throw std::runtime_error("gnuplot not found (install gnuplot-nox)");
    throw std::runtime_error("gnuplot failed drawing " + png.string());
  }
  commit_file(tmp, png);
}

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8) | uint8_t(bytes[i + 2]);
    out += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], k[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    const uint32_t v = uint8_t(bytes[i]) << 16;
    out += {k[v >> 18], k[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const uint32_t v = (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8);
    out += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], '='};
  }
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// Videos the page embeds: every .mp4 under the sweep, up to this many bytes in all.
constexpr uintmax_t kMaxEmbeddedVideoBytes = 64u << 20;

}  // namespace

namespace {

void read_eval(const fs::path& p, RunRecord* r) {
  const json ev = read_json(p);
  try {
    r->eval_sr = ev.at("success_rate").get<double>();
    r->eval_se = ev.at("std_error").get<double>();
    r->eval_episodes = ev.at("episodes").get<int64_t>();
    r->evaluated = true;
    if (ev.contains("spl") && ev.contains("episode_length")) {
      r->eval_spl = ev.at("spl").get<double>();
      r->eval_length = ev.at("episode_length").get<double>();
      r->has_spl = true;
    }
  } catch (const json::exception&) {
    throw std::runtime_error(p.string() + ": no success_rate/std_error/episodes");
  }
}

}  // namespace

std::vector<RunRecord> collect_runs(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw std::runtime_error("no such folder: " + dir.string());
  std::vector<RunRecord> runs;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().filename() != "config.json") continue;
    const fs::path run_dir = e.path().parent_path();
    if (!fs::exists(run_dir / "metrics.csv")) continue;
    RunRecord r;
    r.dir = run_dir;
    const json cfg = read_json(e.path());
    try {
      r.model = cfg.at("model").get<std::string>();
      r.seed = cfg.at("seed").get<uint64_t>();
    } catch (const json::exception&) {
      throw std::runtime_error(e.path().string() + ": no model or seed");
    }
    // <setting>/<model>/seed<k> as relnav sweep lays runs out; else the folder above.
    const fs::path rel = fs::relative(run_dir, dir);
    const std::vector<fs::path> parts(rel.begin(), rel.end());
    r.setting = parts.size() >= 3 ? parts[parts.size() - 3].string() : "runs";
    if (parts.size() >= 3) r.model = parts[parts.size() - 2].string();  // a sweep variant's name, not its model's
    read_metrics(run_dir / "metrics.csv", &r);
    if (fs::exists(run_dir / "eval.json")) read_eval(run_dir / "eval.json", &r);
    runs.push_back(std::move(r));
  }
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const fs::path run_dir = e.path().parent_path();
    if (!e.is_regular_file() || e.path().filename() != "eval.json" || fs::exists(run_dir / "config.json")) continue;
    const json ev = read_json(e.path());
    const std::string policy = ev.is_object() ? ev.value("policy", std::string()) : std::string();
    if (policy != "random" && policy != "oracle") continue;
    RunRecord r;
    r.dir = run_dir;
    r.scripted = true;
    r.model = policy;
    const fs::path rel = fs::relative(run_dir, dir);
    const std::vector<fs::path> parts(rel.begin(), rel.end());
    r.setting = parts.size() >= 2 ? parts[parts.size() - 2].string() : "runs";
    read_eval(e.path(), &r);
    runs.push_back(std::move(r));
  }
  std::sort(runs.begin(), runs.end(), [](const RunRecord& a, const RunRecord& b) {
    return std::tie(a.setting, a.model, a.seed) < std::tie(b.setting, b.model, b.seed);
  });
  return runs;
}

Stats stats_of(const std::vector<double>& xs) {
  Stats s;
  s.n = static_cast<int>(xs.size());
  if (xs.empty()) return s;
  s.min = *std::min_element(xs.begin(), xs.end());
  s.max = *std::max_element(xs.begin(), xs.end());
  for (double x : xs) s.mean += x;
  s.mean /= s.n;
  if (s.n > 1) {
    double ss = 0;
    for (double x : xs) ss += (x - s.mean) * (x - s.mean);
    s.std = std::sqrt(ss / (s.n - 1));
  }
  return s;
}

int64_t steps_to_sr(const RunRecord& run, double mark) {
  for (const auto& [steps, sr] : run.curve)
    if (sr >= mark) return steps;
  return -1;
}

BandCurve band_curve(const std::vector<const RunRecord*>& runs, int points,
                     std::vector<std::pair<int64_t, double>> RunRecord::*curve) {
  BandCurve c;
  int64_t end = -1;
  for (const RunRecord* r : runs) {
    const auto& cv = r->*curve;
    if (!cv.empty()) end = end < 0 ? cv.back().first : std::min(end, cv.back().first);
  }
  if (end <= 0 || points < 1) return c;
  for (int k = 1; k <= points; ++k) {
    const int64_t mark = end * k / points;
    std::vector<double> v;
    for (const RunRecord* r : runs) {
      double last = std::nan("");
      for (const auto& [s, sr] : r->*curve) {
        if (s > mark) break;
        last = sr;
      }
      if (!std::isnan(last)) v.push_back(last);
    }
    if (v.empty()) continue;
    const Stats st = stats_of(v);
    c.steps.push_back(mark);
    c.mean.push_back(st.mean);
    c.lo.push_back(std::max(0.0, st.mean - st.std));
    c.hi.push_back(std::min(1.0, st.mean + st.std));
  }
  return c;
}

namespace {
// write_report's body: every file into `stage`, named in `staged`.
ReportFiles write_staged_report(const std::vector<RunRecord>& runs, const ReportOptions& opts,
                                const nlohmann::ordered_json& ref, const fs::path& stage,
                                std::vector<std::string>* staged) {
  // Ordered: the reference's order of settings and models is the tables' order.
  using ordered = nlohmann::ordered_json;
  auto in_stage = [&](const std::string& file) {
    staged->push_back(file);
    return stage / file;
  };
  ReportFiles files;

  std::string csv =
      "setting,model,seed,env_steps,wall_s,final_window_sr,eval_sr,eval_std_error,eval_episodes,eval_spl,"
      "eval_episode_length,steps_per_s,steps_to_sr_mark,dir\n";
  for (const RunRecord& r : runs) {
    const int64_t reach = steps_to_sr(r, opts.sr_mark);
    csv += r.setting + "," + r.model + "," + (r.scripted ? "" : std::to_string(r.seed)) + "," +
           (r.scripted ? "" : std::to_string(r.env_steps)) + "," + (r.scripted ? "" : fmt("%.1f", r.wall_s)) + "," +
           (r.curve.empty() ? "" : fmt("%.4f", r.curve.back().second)) + "," +
           (r.evaluated ? fmt("%.4f", r.eval_sr) + "," + fmt("%.4f", r.eval_se) + "," + std::to_string(r.eval_episodes)
                        : ",,") +
           "," + (r.has_spl ? fmt("%.4f", r.eval_spl) + "," + fmt("%.2f", r.eval_length) : ",") + "," +
           (r.steps_per_s > 0 ? fmt("%.1f", r.steps_per_s) : "") + "," + (reach >= 0 ? std::to_string(reach) : "") +
           "," + r.dir.string() + "\n";
  }
  files.csv = opts.out / "summary.csv";
  write_file_atomic(in_stage("summary.csv"), csv, Sync::kByCaller);

  // Settings and models in first-seen order of the reference, then the rest.
  std::vector<std::string> settings, models;
  auto add_unique = [](std::vector<std::string>* v, const std::string& s) {
    if (std::find(v->begin(), v->end(), s) == v->end()) v->push_back(s);
  };
  const ordered ref_settings = ref.value("settings", ordered::object());
  for (auto it = ref_settings.begin(); it != ref_settings.end(); ++it)
    for (const RunRecord& r : runs)
      if (r.setting == it.key()) add_unique(&settings, it.key());
  for (const RunRecord& r : runs) add_unique(&settings, r.setting);
  const ordered model_titles = ref.value("model_titles", ordered::object());
  for (auto it = model_titles.begin(); it != model_titles.end(); ++it)
    for (const RunRecord& r : runs)
      if (r.model == it.key()) add_unique(&models, it.key());
  for (const RunRecord& r : runs) add_unique(&models, r.model);
  auto model_title = [&](const std::string& m) { return model_titles.value(m, m); };

  const std::string title = ref.value("title", std::string("Sweep report"));
  std::string md = "# " + title + "\n\n";
  std::string html = "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>" + html_escape(title) +
                     "</title>\n<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto}"
                     "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:4px 10px}"
                     "img,video{max-width:100%}</style></head><body>\n<h1>" + html_escape(title) + "</h1>\n";
  if (ref.contains("note")) html += "<p>" + html_escape(ref.at("note").get<std::string>()) + "</p>\n";
  if (ref.contains("note")) md += ref.at("note").get<std::string>() + "\n\n";
  md +=
      "SR: greedy success rate on held-out evaluation episodes, mean ± sample std over seeds (each seed's "
      "standard error in `summary.csv`). Written by `relnav report`.\n";
  const std::string mark_text = fmt("%g", opts.sr_mark);
  for (const std::string& s : settings) {
    const ordered rs = ref_settings.value(s, ordered::object());
    const ordered ref_models = rs.value("models", ordered::object());
    md += "\n## " + rs.value("title", s) + "\n\n";
    html += "<h2>" + html_escape(rs.value("title", s)) + "</h2>\n<table>\n";
    // Columns that only some settings have: published numbers, SPL and
    // episode length (3D), training speed (metrics.csv's steps_per_s).
    const bool has_ref = !ref_models.empty();
    bool has_spl = false, has_speed = false, has_spl_curve = false;
    for (const RunRecord& r : runs) {
      if (r.setting != s) continue;
      has_spl |= r.has_spl;
      has_speed |= r.steps_per_s > 0;
      has_spl_curve |= !r.spl_curve.empty();
    }
    has_spl_curve &= has_spl;  // 2D logs an SPL that is its SR
    std::vector<std::string> head = {"model", "SR (ours)", "seeds"};
    if (has_ref) head.push_back("SR (report)");
    if (has_spl) head.insert(head.end(), {"SPL", "episode length"});
    head.insert(head.end(), {"env steps to training SR " + mark_text, "env steps per run", "train time per run"});
    if (has_speed) head.push_back("env steps/s");
    auto add_row = [&](const std::vector<std::string>& cells, const std::string& tag = "td") {
      md += "|";
      html += "<tr>";
      for (const std::string& c : cells) {
        md += " " + c + " |";
        html += "<" + tag + ">" + html_escape(c) + "</" + tag + ">";
      }
      md += "\n";
      html += "</tr>\n";
    };
    add_row(head, "th");
    md += "|";
    for (size_t c = 0; c < head.size(); ++c) md += " --- |";
    md += "\n";
    auto mean_std = [](const Stats& st, const char* f) { return fmt(f, st.mean) + " ± " + fmt(f, st.std); };
    std::vector<std::pair<std::string, BandCurve>> curves, spl_curves;
    for (const std::string& m : models) {
      std::vector<const RunRecord*> group;
      std::vector<double> srs, spls, lengths, steps, walls, speeds, reach;
      for (const RunRecord& r : runs) {
        if (r.setting != s || r.model != m || r.scripted) continue;
        group.push_back(&r);
        if (r.evaluated) srs.push_back(r.eval_sr);
        if (r.evaluated && r.has_spl) {
          spls.push_back(r.eval_spl);
          lengths.push_back(r.eval_length);
        }
        steps.push_back(static_cast<double>(r.env_steps));
        walls.push_back(r.wall_s);
        if (r.steps_per_s > 0) speeds.push_back(r.steps_per_s);
        if (const int64_t k = steps_to_sr(r, opts.sr_mark); k >= 0) reach.push_back(static_cast<double>(k));
      }
      if (group.empty()) continue;
      const Stats sr = stats_of(srs);
      std::vector<std::string> cells = {model_title(m), sr.n ? mean_std(sr, "%.3f") : "not evaluated",
                                        std::to_string(sr.n) + "/" + std::to_string(group.size())};
      if (has_ref) cells.push_back(ref_models.value(m, std::string("—")));
      if (has_spl) {
        cells.push_back(spls.empty() ? "—" : mean_std(stats_of(spls), "%.3f"));
        cells.push_back(lengths.empty() ? "—" : mean_std(stats_of(lengths), "%.1f"));
      }
      cells.push_back(reach.empty() ? "not reached"
                                    : steps_text(stats_of(reach).mean) +
                                          (reach.size() < group.size() ? " (" + std::to_string(reach.size()) + "/" +
                                                                             std::to_string(group.size()) + " seeds)"
                                                                       : ""));
      cells.push_back(steps_text(stats_of(steps).mean));
      cells.push_back(fmt("%.0f s", stats_of(walls).mean));
      if (has_speed) cells.push_back(speeds.empty() ? "—" : fmt("%.0f", stats_of(speeds).mean));
      add_row(cells);
      curves.emplace_back(model_title(m), band_curve(group, 100));
      if (has_spl_curve) spl_curves.emplace_back(model_title(m), band_curve(group, 100, &RunRecord::spl_curve));
    }
    // Scripted policies last: one evaluation each, its standard error in place of a spread over seeds.
    for (const RunRecord& r : runs) {
      if (r.setting != s || !r.scripted) continue;
      std::vector<std::string> cells = {model_title(r.model + " policy"),
                                        fmt("%.3f", r.eval_sr) + " (s.e. " + fmt("%.3f", r.eval_se) + ")", "—"};
      if (has_ref) cells.push_back("—");
      if (has_spl) {
        cells.push_back(r.has_spl ? fmt("%.3f", r.eval_spl) : "—");
        cells.push_back(r.has_spl ? fmt("%.1f", r.eval_length) : "—");
      }
      cells.insert(cells.end(), {"no training", "—", "—"});
      if (has_speed) cells.push_back("—");
      add_row(cells);
    }
    html += "</table>\n";
    if (opts.plots) {
      const fs::path png = in_stage("sr_" + s + ".png");
      in_stage("sr_" + s + ".dat");
      plot_setting(rs.value("title", s) + "\\nSR vs environment steps (mean, band ±1 std over seeds)",
                   "success rate (last 500 training episodes)", curves, png);
      files.plots.push_back(opts.out / png.filename());
      md += "\n![SR vs environment steps, " + s + "](" + png.filename().string() + ")\n";
      html += "<p><img alt=\"SR vs environment steps, " + html_escape(s) + "\" src=\"data:image/png;base64," +
              base64(read_file(png)) + "\"></p>\n";
      if (has_spl_curve) {
        const fs::path spl_png = in_stage("spl_" + s + ".png");
        in_stage("spl_" + s + ".dat");
        plot_setting(rs.value("title", s) + "\\nSPL vs environment steps (mean, band ±1 std over seeds)",
                     "SPL (last 500 training episodes)", spl_curves, spl_png);
        files.plots.push_back(opts.out / spl_png.filename());
        md += "\n![SPL vs environment steps, " + s + "](" + spl_png.filename().string() + ")\n";
        html += "<p><img alt=\"SPL vs environment steps, " + html_escape(s) + "\" src=\"data:image/png;base64," +
                base64(read_file(spl_png)) + "\"></p>\n";
      }
    }
    if (rs.contains("note")) {
      md += "\n" + rs.at("note").get<std::string>() + "\n";
      html += "<p>" + html_escape(rs.at("note").get<std::string>()) + "</p>\n";
    }
  }
  // Pictures and episode videos found in the sweep folder, embedded so the page stands alone.
  std::set<fs::path> video_set, picture_set, scene_set;
  for (const fs::path& root : {opts.out, opts.videos_from}) {
    if (root.empty()) continue;
    for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
      const fs::directory_entry& e = *it;
      if (e.path().filename().string()[0] == '.') {  // temporaries, this report's staging folder
        if (e.is_directory()) it.disable_recursion_pending();
        continue;
      }
      if (!e.is_regular_file()) continue;
      const fs::path p = fs::weakly_canonical(e.path());
      if (p.extension() == ".mp4") video_set.insert(p);
      if (p.filename() == "attention_evolution.png") picture_set.insert(p);
      // A scene folder as `env2d` and `scene3d` write them.
      if (p.filename() == "graph.png" && fs::exists(p.parent_path() / "rgb.png")) scene_set.insert(p.parent_path());
    }
  }
  const std::vector<fs::path> videos(video_set.begin(), video_set.end()), pictures(picture_set.begin(), picture_set.end());
  for (const fs::path& p : pictures)
    html += "<h2>Learned attention over training</h2>\n<p><img src=\"data:image/png;base64," + base64(read_file(p)) +
            "\"></p>\n";
  if (!scene_set.empty()) html += "<h2>Scenes and their scene graphs</h2>\n";
  for (const fs::path& d : scene_set) {
    html += "<h3>" + html_escape(fs::relative(d, fs::weakly_canonical(opts.videos_from.empty() ? opts.out : opts.videos_from)).string()) +
            "</h3>\n<p>";
    for (const char* f : {"rgb.png", "depth.png", "topdown.png", "graph.png"})
      if (fs::exists(d / f))
        html += "<img style=\"max-height:320px;margin-right:8px\" alt=\"" + std::string(f) +
                "\" src=\"data:image/png;base64," + base64(read_file(d / f)) + "\">";
    html += "</p>\n";
  }
  uintmax_t embedded = 0;
  if (!videos.empty()) html += "<h2>Episode videos</h2>\n";
  for (const fs::path& v : videos) {
    const uintmax_t size = fs::file_size(v);
    html += "<h3>" + html_escape(v.filename().string()) + "</h3>\n";
    if (embedded + size > kMaxEmbeddedVideoBytes) {
      html += "<p>(not embedded: over the page's size limit) " + html_escape(v.string()) + "</p>\n";
      continue;
    }
    embedded += size;
    html += "<video controls muted loop src=\"data:video/mp4;base64," + base64(read_file(v)) + "\"></video>\n";
  }
  html += "</body></html>\n";
  files.html = opts.out / (opts.name + ".html");
  write_file_atomic(in_stage(opts.name + ".html"), html, Sync::kByCaller);
  files.markdown = opts.out / (opts.name + ".md");
  write_file_atomic(in_stage(opts.name + ".md"), md, Sync::kByCaller);
  return files;
}
}  // namespace

ReportFiles write_report(const std::vector<RunRecord>& runs, const ReportOptions& opts) {
  if (runs.empty()) throw std::runtime_error("no runs to report (no folder with config.json and metrics.csv)");
  // The name becomes file names in opts.out: nothing that could leave it.
  const std::string& name = opts.name;
  const bool plain = !name.empty() && name != "." && name != ".." &&
                     std::all_of(name.begin(), name.end(), [](char c) {
                       return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
                     });
  if (!plain)
    throw std::invalid_argument("report name '" + printable(name) +
                                "' may hold only letters, digits, '_', '-' and '.' (it names files in the output folder)");
  nlohmann::ordered_json ref = nlohmann::ordered_json::object();
  if (!opts.reference.empty()) ref = read_json<nlohmann::ordered_json>(opts.reference);
  ensure_writable_dir(opts.out);
  // All or nothing: every file is written into a hidden folder in `out` first
  // and moved beside the runs only once the last one is written.
  StagedDir stage(opts.out / ("." + name + "-report"));
  std::vector<std::string> staged;
  ReportFiles files;
  try {
    files = write_staged_report(runs, opts, ref, stage.path(), &staged);
  } catch (const std::runtime_error& e) {  // name the files' destination, not the staging folder
    std::string msg = e.what();
    const std::string from = stage.path().string();
    for (size_t at; (at = msg.find(from)) != std::string::npos;) msg.replace(at, from.size(), opts.out.string());
    throw std::runtime_error(msg);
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
