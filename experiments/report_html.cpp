#include <cstdint>
#include <set>

#include "experiments/report_writers.h"
#include "sim/base/file_io.h"

namespace relnav::experiments {

namespace fs = std::filesystem;

namespace {

// Videos the page embeds: every .mp4 under the sweep, up to this many bytes in all.
constexpr uintmax_t kMaxEmbeddedVideoBytes = 64u << 20;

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

std::string html_head(const ReportTables& tables) {
  std::string html = "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>" + html_escape(tables.title) +
                     "</title>\n<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto}"
                     "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:4px 10px}"
                     "img,video{max-width:100%}.made-by{color:#444;font-size:90%}"
                     ".made-by td{border:none;padding:1px 10px 1px 0}</style></head><body>\n<h1>" +
                     html_escape(tables.title) + "</h1>\n";
  if (!tables.made_by.empty()) {
    html += "<table class=\"made-by\">\n";
    for (const auto& [what, value] : tables.made_by)
      html += "<tr><td>" + html_escape(what) + "</td><td>" +
              (what == "command" ? "<code>" + html_escape(value) + "</code>" : html_escape(value)) + "</td></tr>\n";
    html += "</table>\n";
  }
  if (tables.note) html += "<p>" + html_escape(*tables.note) + "</p>\n";
  return html;
}

std::string html_row(const std::vector<std::string>& cells, const std::string& tag) {
  std::string html = "<tr>";
  for (const std::string& c : cells) html += "<" + tag + ">" + html_escape(c) + "</" + tag + ">";
  return html + "</tr>\n";
}

std::string html_setting(const SettingTable& t, const fs::path& plot_dir) {
  std::string html = "<h2>" + html_escape(t.title) + "</h2>\n<table>\n";
  html += html_row(t.head, "th");
  for (const auto& row : t.rows) html += html_row(row, "td");
  html += "</table>\n";
  if (!t.measured.empty()) html += "<p>" + html_escape(t.measured) + "</p>\n";
  if (!t.config.empty())
    html += "<details><summary>Settings of this table's runs (the first run's keys)</summary><pre>" +
            html_escape(t.config) + "</pre></details>\n";
  for (const SettingPlot& p : t.plots)
    html += "<p><img alt=\"" + html_escape(p.alt) + "\" src=\"data:image/png;base64," +
            base64(read_file(plot_dir / p.png)) + "\"></p>\n";
  if (t.note) html += "<p>" + html_escape(*t.note) + "</p>\n";
  return html;
}

// What the page embeds from the folders beside the tables.
struct Media {
  std::set<fs::path> videos, pictures, scenes;
};

void add_media(const fs::path& p, Media* m) {
  if (p.extension() == ".mp4") m->videos.insert(p);
  // `relnav attention` figures: attention_evolution.png over training (2D),
  // attention_episode_*.png over one 3D episode.
  const std::string name = p.filename().string();
  if (p.extension() == ".png" && (name == "attention_evolution.png" || name.rfind("attention_episode_", 0) == 0))
    m->pictures.insert(p);
  // A scene folder as `env2d` and `scene3d` write them.
  if (p.filename() == "graph.png" && fs::exists(p.parent_path() / "rgb.png")) m->scenes.insert(p.parent_path());
}

// Pictures and episode videos of the sweep folder (all of it) and beside the
// page (its own folder, not the folders below it, which may hold other
// pages' media, as bench/results does), so the page stands alone.
Media find_media(const fs::path& out, const fs::path& videos_from) {
  Media m;
  auto scan = [&m](const fs::path& root, bool recursive) {
    if (!fs::is_directory(root)) return;
    for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
      const bool hidden = it->path().filename().string()[0] == '.';  // temporaries, this report's staging folder
      if (it->is_directory() && (hidden || !recursive)) it.disable_recursion_pending();
      if (!hidden && it->is_regular_file()) add_media(fs::weakly_canonical(it->path()), &m);
    }
  };
  scan(videos_from.empty() ? out : videos_from, true);
  if (!videos_from.empty()) scan(out, false);
  return m;
}

std::string html_scenes(const std::set<fs::path>& scenes, const fs::path& root) {
  std::string html;
  if (!scenes.empty()) html += "<h2>Scenes and their scene graphs</h2>\n";
  for (const fs::path& d : scenes) {
    html += "<h3>" + html_escape(fs::relative(d, fs::weakly_canonical(root)).string()) + "</h3>\n<p>";
    for (const char* f : {"rgb.png", "depth.png", "topdown.png", "graph.png"})
      if (fs::exists(d / f))
        html += "<img style=\"max-height:320px;margin-right:8px\" alt=\"" + std::string(f) +
                "\" src=\"data:image/png;base64," + base64(read_file(d / f)) + "\">";
    html += "</p>\n";
  }
  return html;
}

std::string html_videos(const std::set<fs::path>& videos) {
  std::string html;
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
  return html;
}

}  // namespace

std::string html_text(const ReportTables& tables, const fs::path& plot_dir, const fs::path& out,
                      const fs::path& videos_from) {
  std::string html = html_head(tables);
  for (const SettingTable& t : tables.settings) html += html_setting(t, plot_dir);
  // The episodes first: what a reader most wants to see after the numbers.
  const Media media = find_media(out, videos_from);
  html += html_videos(media.videos);
  html += html_scenes(media.scenes, videos_from.empty() ? out : videos_from);
  for (const fs::path& p : media.pictures) {
    const bool over_training = p.filename() == "attention_evolution.png";
    html += over_training ? "<h2>Node attention over training</h2>\n"
                          : "<h2>Node attention over one episode: " + html_escape(p.stem().string()) + "</h2>\n";
    html += "<p><img style=\"max-width:100%\" alt=\"" + html_escape(p.filename().string()) +
            "\" src=\"data:image/png;base64," + base64(read_file(p)) + "\"></p>\n";
  }
  html += "</body></html>\n";
  return html;
}

}  // namespace relnav::experiments
