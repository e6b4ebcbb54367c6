#include "experiments/video.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "sim/base/file_io.h"
#include "sim/io/graph_picture.h"

namespace relnav::experiments {

namespace fs = std::filesystem;

cv::Mat to_bgr(const ImageU8& img) {
  cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<uint8_t*>(img.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double size, cv::Scalar colour) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, size, colour, 1, cv::LINE_AA);
}

// A caption in the top-left corner of a panel, white on dark so it reads on any picture.
void caption(cv::Mat& panel, const std::string& s) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base);
  cv::rectangle(panel, cv::Rect(0, 0, sz.width + 8, sz.height + base + 6), cv::Scalar(40, 40, 40), cv::FILLED);
  text(panel, s, {4, sz.height + 3}, 0.45, {255, 255, 255});
}

// `img` scaled to fit w x h, centred on `bg`: nearest neighbour when
// enlarging (the pixels the agent saw stay visible), area when shrinking.
cv::Mat fit(const cv::Mat& img, int w, int h, cv::Scalar bg) {
  cv::Mat panel(h, w, CV_8UC3, bg);
  if (img.empty()) return panel;
  const double s = std::min(static_cast<double>(w) / img.cols, static_cast<double>(h) / img.rows);
  cv::Mat scaled;
  cv::resize(img, scaled, {std::max(1, static_cast<int>(img.cols * s)), std::max(1, static_cast<int>(img.rows * s))},
             0, 0, s >= 1 ? cv::INTER_NEAREST : cv::INTER_AREA);
  scaled.copyTo(panel(cv::Rect((w - scaled.cols) / 2, (h - scaled.rows) / 2, scaled.cols, scaled.rows)));
  return panel;
}

// The graph picture, scaled to fit its panel and centred on white.
FocusedGraph focus_graph(const SceneGraph& g, const Goal& goal, const std::vector<float>& weights, int max_nodes) {
  FocusedGraph f;
  const int n = g.num_nodes();
  const bool weighted = static_cast<int>(weights.size()) == n;
  if (n <= max_nodes) {  // it reads whole
    f.graph = g;
    if (weighted) f.weights = weights;
    return f;
  }
  const auto weight = [&](int i) { return weighted ? weights[static_cast<size_t>(i)] : 0.f; };
  // The goal's nodes and the rooms always; then the others with any
  // attention, most first, while there is room.
  std::vector<char> keep(static_cast<size_t>(n), 0);
  std::vector<int> others;
  int kept = 0;
  for (int i = 0; i < n; ++i) {
    const Node& node = g.nodes[static_cast<size_t>(i)];
    if (node.category == goal.target_category || node.category == goal.reference_category ||
        node.type == NodeType::kRoom) {
      keep[static_cast<size_t>(i)] = 1;
      ++kept;
    } else if (weight(i) > 0) {
      others.push_back(i);
    }
  }
  std::stable_sort(others.begin(), others.end(), [&](int a, int b) { return weight(a) > weight(b); });
  for (int i : others)
    if (kept < max_nodes) keep[static_cast<size_t>(i)] = 1, ++kept;
  std::vector<int> index(static_cast<size_t>(n), -1);
  double total = 0, kept_weight = 0;
  for (int i = 0; i < n; ++i) {
    total += weight(i);
    if (!keep[static_cast<size_t>(i)]) continue;
    index[static_cast<size_t>(i)] = f.graph.add_node(g.nodes[static_cast<size_t>(i)]);
    if (weighted) f.weights.push_back(weight(i));
    kept_weight += weight(i);
  }
  for (const Edge& e : g.edges)
    if (index[static_cast<size_t>(e.src)] >= 0 && index[static_cast<size_t>(e.dst)] >= 0)
      f.graph.add_edge(index[static_cast<size_t>(e.src)], index[static_cast<size_t>(e.dst)], e.type);
  f.left_out = n - kept;
  f.left_out_weight = total > 0 ? static_cast<float>((total - kept_weight) / total) : 0.f;
  return f;
}

cv::Mat graph_panel(const SceneGraph& g, const Vocabulary& vocab, const std::vector<float>& weights, int w, int h,
                    double dpi) {
  GraphPictureOptions opt;
  opt.dpi = dpi;
  opt.show_contains = g.num_nodes() <= 12;  // containment edges swamp big graphs
  if (!weights.empty()) {
    const auto [lo, hi] = std::minmax_element(weights.begin(), weights.end());
    for (float x : weights) opt.node_fill.push_back(attention_colour(*hi > *lo ? (x - *lo) / (*hi - *lo) : 0.5f));
  }
  const std::vector<uint8_t> png = render_graph_png(g, vocab, opt);
  const cv::Mat pic = cv::imdecode(png, cv::IMREAD_COLOR);
  cv::Mat panel(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  if (pic.empty()) return panel;
  const double s = std::min({1.0, static_cast<double>(w) / pic.cols, static_cast<double>(h) / pic.rows});
  cv::Mat scaled;
  cv::resize(pic, scaled, {}, s, s, cv::INTER_AREA);
  scaled.copyTo(panel(cv::Rect((w - scaled.cols) / 2, (h - scaled.rows) / 2, scaled.cols, scaled.rows)));
  return panel;
}

// Depth (metres) as TURBO colours over [0, max_m], blue near, red far; black
// where nothing was drawn (+inf or 0), so "no return" never reads as "far".
cv::Mat depth_colour(const ImageF32& depth, float max_m) {
  cv::Mat level(depth.height, depth.width, CV_8UC1), hit(depth.height, depth.width, CV_8UC1);
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const float v = depth.data[static_cast<size_t>(y) * depth.width + x];
      const bool ok = std::isfinite(v) && v > 0;
      hit.at<uint8_t>(y, x) = ok ? 255 : 0;
      level.at<uint8_t>(y, x) = ok ? static_cast<uint8_t>(std::lround(std::min(v / max_m, 1.f) * 255)) : 0;
    }
  cv::Mat bgr;
  cv::applyColorMap(level, bgr, cv::COLORMAP_TURBO);
  bgr.setTo(cv::Scalar(0, 0, 0), hit == 0);
  return bgr;
}

namespace {
bool is_frame_png(const fs::path& p) {
  const std::string n = p.filename().string();
  return n.size() == 15 && n.compare(0, 6, "frame_") == 0 && p.extension() == ".png" &&
         std::all_of(n.begin() + 6, n.begin() + 11, [](char c) { return c >= '0' && c <= '9'; });
}
}  // namespace

VideoSink::VideoSink(const fs::path& out, const std::string& frames_dir, double fps, cv::Size size)
    : out_(out), size_(size) {
  ensure_writable_dir(out.parent_path().empty() ? fs::path(".") : out.parent_path());
  claim_ = std::make_unique<FileClaim>(out);
  if (!frames_dir.empty()) {
    fs::path d = fs::path(frames_dir).lexically_normal();
    if (!d.has_filename() && d.has_relative_path()) d = d.parent_path();  // "frames/"
    if (d.filename().empty() || d.filename() == "." || d.filename() == "..")
      throw std::runtime_error("--frames-dir '" + frames_dir + "' must name a folder of its own");
    std::error_code ec;
    if (fs::exists(d, ec)) {
      if (!fs::is_directory(d, ec)) throw std::runtime_error("--frames-dir " + d.string() + " is not a directory");
      for (const auto& e : fs::directory_iterator(d, ec))
        if (!is_frame_png(e.path()) && e.path().filename() != kWrittenByRelnav)
          throw std::runtime_error("--frames-dir " + d.string() + " holds " + e.path().filename().string() +
                                   ", not a frame PNG (give a new or empty folder)");
    }
    ensure_writable_dir(d.parent_path().empty() ? fs::path(".") : d.parent_path());
    frames_dir_ = std::make_unique<StagedDir>(d);
  }
  // The container follows the file name, so the temporary keeps ".mp4" (one
  // name: the claim keeps a second writer away).
  tmp_ = out.parent_path() / ("." + out.stem().string() + ".tmp.mp4");
  video_.open(tmp_.string(), cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps, size);
  if (!video_.isOpened()) {
    std::error_code ec;
    fs::remove(tmp_, ec);
    throw std::runtime_error("cannot write H.264 MP4 " + out.string() +
                             ": OpenCV's video backend has no avc1 encoder (install FFmpeg with libx264 or openh264)");
  }
}

VideoSink::~VideoSink() {
  if (committed_) return;
  video_.release();
  std::error_code ec;
  fs::remove(tmp_, ec);
}

void VideoSink::emit(const cv::Mat& f, int times) {
  if (f.size() != size_ || f.type() != CV_8UC3) throw std::logic_error("record: frame of the wrong size");
  std::vector<uint8_t> png;
  if (frames_dir_ && !cv::imencode(".png", f, png)) throw std::runtime_error("cannot encode a frame as PNG");
  for (int i = 0; i < times; ++i) {
    video_.write(f);
    if (frames_dir_) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", frames_);
      write_file_atomic(frames_dir_->path() / name, png, Sync::kByCaller);
    }
    ++frames_;
  }
}

void VideoSink::commit() {
  video_.release();
  {
    // A damaged file is reported below in one line, not by FFmpeg's log (which
    // OpenCV sets up again from this variable at every open).
    const char* level = std::getenv("OPENCV_FFMPEG_LOGLEVEL");
    const std::string saved = level ? level : "";
    ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 1);  // AV_LOG_QUIET
    cv::VideoCapture back(tmp_.string(), cv::CAP_FFMPEG);
    if (level) ::setenv("OPENCV_FFMPEG_LOGLEVEL", saved.c_str(), 1);
    else ::unsetenv("OPENCV_FFMPEG_LOGLEVEL");
    int n = 0;
    if (back.isOpened() && static_cast<int>(back.get(cv::CAP_PROP_FRAME_WIDTH)) == size_.width &&
        static_cast<int>(back.get(cv::CAP_PROP_FRAME_HEIGHT)) == size_.height)
      while (back.grab()) ++n;
    if (n != frames_)
      throw std::runtime_error("cannot write " + out_.string() + ": the encoded video reads back " + std::to_string(n) +
                               " of " + std::to_string(frames_) + " frames (disk full or a file-size limit?)");
  }
  if (frames_dir_) frames_dir_->commit();
  commit_file(tmp_, out_);
  committed_ = true;
}

}  // namespace relnav::experiments
