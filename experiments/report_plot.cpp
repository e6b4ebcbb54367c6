#include <sys/wait.h>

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

// The script drawing `dat` into `png`: each model's mean line over its band.
std::string plot_script(const SettingPlot& plot, const fs::path& dat, const fs::path& png) {
  std::string script = "set terminal pngcairo size 900,540 font 'DejaVu Sans,11' noenhanced\n";
  script += "set output '" + png.string() + "'\n";
  script += "set title \"" + plot.title + "\"\n";
  script += "set xlabel '" + std::string(plot.xlabel) + "'\nset ylabel '" + std::string(plot.metric->axis) +
            "'\n"
            "set yrange [0:1.02]\nset grid\nset key bottom right\nset format x '" + plot.xformat + "'\n";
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
