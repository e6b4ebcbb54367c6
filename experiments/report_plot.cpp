#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "experiments/report_writers.h"
#include "sim/base/file_io.h"

namespace relnav::experiments {

namespace fs = std::filesystem;

namespace {

// gnuplot's data: an index (a block after two blank lines) per model.
std::string plot_data(const SettingPlot& plot) {
  std::string data;
  for (const auto& [model, c] : plot.curves) {
    data += "# " + model + "\n";
    for (size_t i = 0; i < c.steps.size(); ++i)
      data += std::to_string(c.steps[i]) + " " + number_text("%.5f", c.mean[i]) + " " + number_text("%.5f", c.lo[i]) +
              " " + number_text("%.5f", c.hi[i]) + "\n";
    data += "\n\n";  // gnuplot: a new index
  }
  return data;
}

// gnuplot's x tics: ours (step_axis_ticks) up to the curves' last step, or
// its own written as %g.
std::string x_tics(const SettingPlot& plot) {
  if (!plot.step_ticks) return "set format x '%g'\n";
  double last = 0;
  for (const auto& [model, c] : plot.curves)
    for (double s : c.steps) last = std::max(last, s);
  std::string tics;
  for (const auto& [value, label] : step_axis_ticks(last))
    tics += (tics.empty() ? "" : ", ") + ("'" + label + "' ") + number_text("%.17g", value);
  return "set xrange [0:*]\nset xtics (" + tics + ")\n";
}

}  // namespace

std::vector<std::pair<double, std::string>> step_axis_ticks(double max_value) {
  if (!(max_value > 0) || !std::isfinite(max_value)) return {{0.0, "0"}};
  // The smallest step of 1, 2, 2.5 or 5 x 10^k that gives at most 10 tics.
  const double decade = std::pow(10.0, std::floor(std::log10(max_value / 10)));
  double step = 10 * decade;
  for (double m : {1.0, 2.0, 2.5, 5.0})
    if (max_value / (m * decade) <= 10) {
      step = m * decade;
      break;
    }
  const double last = std::floor(max_value / step + 1e-9) * step;
  const double unit = last >= 1e6 ? 1e6 : last >= 1e3 ? 1e3 : 1;
  const char* suffix = unit == 1e6 ? "M" : unit == 1e3 ? "k" : "";
  // Decimals enough for the step in the unit: 0.25k needs 2, 500 none.
  int decimals = 0;
  while (decimals < 6 && std::fabs(std::round(step / unit * std::pow(10, decimals)) - step / unit * std::pow(10, decimals)) > 1e-6)
    ++decimals;
  std::vector<std::pair<double, std::string>> tics;
  for (int k = 0; k * step <= last * (1 + 1e-12); ++k) {
    const double v = k * step;
    std::string text = number_text(("%." + std::to_string(decimals) + "f").c_str(), v / unit);
    if (text.find('.') != std::string::npos) {
      while (text.back() == '0') text.pop_back();
      if (text.back() == '.') text.pop_back();
    }
    tics.emplace_back(v, v == 0 ? "0" : text + suffix);
  }
  return tics;
}

namespace {

// The script drawing `dat` into `png`: each model's mean line over its band,
// the key below the axes, where no curve can run under it.
std::string plot_script(const SettingPlot& plot, const fs::path& dat, const fs::path& png) {
  std::string script = "set terminal pngcairo size 900,600 font 'DejaVu Sans,11' noenhanced\n";
  script += "set output '" + png.string() + "'\n";
  script += "set title \"" + plot.title + "\"\n";
  script += "set xlabel '" + std::string(plot.xlabel) + "'\nset ylabel '" + std::string(plot.metric->axis) +
            "'\n"
            "set yrange [0:1.02]\nset grid\nset key outside below center horizontal Left reverse height 1\n" + x_tics(plot);
  std::string line = "plot ";
  for (size_t i = 0; i < plot.curves.size(); ++i) {
    const std::string lc = " lc " + std::to_string(i + 1);
    line += (i ? ", " : "") + std::string("'") + dat.string() + "' index " + std::to_string(i) +
            " using 1:3:4 with filledcurves fs transparent solid 0.2 noborder" + lc + " notitle, '' index " +
            std::to_string(i) + " using 1:2 with lines lw 2" + lc + " title '" + plot.curves[i].first + "'";
  }
  return script + line + "\n";
}

// Whether `png` ends in its IEND chunk: gnuplot exits 0 even when its output
// could not be written (a full disk).
bool png_is_whole(const fs::path& png) {
  static const std::string kPngEnd("\0\0\0\0IEND\xae\x42\x60\x82", 12);
  std::ifstream in(png, std::ios::binary | std::ios::ate);
  const auto end_size = static_cast<std::streamoff>(kPngEnd.size());
  if (!in || in.tellg() <= end_size) return false;
  std::string tail(kPngEnd.size(), '\0');
  in.seekg(-end_size, std::ios::end);
  return in.read(tail.data(), end_size) && tail == kPngEnd;
}

}  // namespace

void draw_plot(const SettingPlot& plot, const fs::path& dir) {
  const fs::path png = dir / plot.png, dat = dir / plot.dat;
  write_file_atomic(dat, plot_data(plot), Sync::kByCaller);
  const fs::path tmp = dir / ("." + plot.png + ".tmp");
  const std::string script = plot_script(plot, dat, tmp);
  FILE* gp = ::popen("gnuplot 2>&1", "w");
  if (!gp) throw std::runtime_error("cannot start gnuplot (install gnuplot-nox)");
  std::fwrite(script.data(), 1, script.size(), gp);
  const int rc = ::pclose(gp);
  if (rc != 0 || !png_is_whole(tmp)) {
    std::error_code ec;
    fs::remove(tmp, ec);
    if (WIFEXITED(rc) && WEXITSTATUS(rc) == 127) throw std::runtime_error("gnuplot not found (install gnuplot-nox)");
    throw std::runtime_error("gnuplot failed drawing " + png.string());
  }
  commit_file(tmp, png);
}

}  // namespace relnav::experiments
