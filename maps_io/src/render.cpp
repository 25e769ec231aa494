#include "sarbench/maps_io/render.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <sstream>

namespace sarbench::maps {
namespace {

// Colours (BGR) of the key, in the order drawn.
const cv::Vec3b kFree(255, 255, 255), kOccupied(40, 40, 40), kUnknown(170, 170, 170),
    kInflated(150, 190, 235);
const cv::Scalar kInk(0, 0, 0);
constexpr int kLeft = 64, kTop = 26, kRight = 16, kBelow = 64;  // margins around the map, pixels
constexpr double kFont = 0.45;

// The largest 1/2/5 x 10^k not above `target`.
double nice_step(double target) {
  const double p10 = std::pow(10.0, std::floor(std::log10(target)));
  for (const double m : {5.0, 2.0, 1.0})
    if (m * p10 <= target) return m * p10;
  return p10;
}

std::string metres(double v, double step) {
  std::ostringstream os;
  os.precision(step < 1 ? 2 : 6);
  os << (std::abs(v) < 1e-9 ? 0.0 : v);
  return os.str();
}

void text(cv::Mat& img, const std::string& s, cv::Point at, int align /* -1 left, 0 centre, 1 right */) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, kFont, 1, &base);
  at.x -= align < 0 ? 0 : align == 0 ? sz.width / 2 : sz.width;
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, kFont, kInk, 1, cv::LINE_AA);
}

// Ticks every nice step along one axis: world range [lo, lo + n * res], `px_per_m` pixels per metre.
template <typename Draw>
void ticks(double lo, int n, double res, double px_per_m, int span_px, Draw draw) {
  const double step = nice_step(std::max(res, 90.0 / px_per_m));  // labels at least ~90 px apart
  const double hi = lo + n * res;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9; v += step) {
    const int px = static_cast<int>(std::lround((v - lo) * px_per_m));
    if (px >= 0 && px <= span_px) draw(px, metres(v, step));
  }
}

}  // namespace

std::vector<unsigned char> render_png(const VoxelGrid& grid, const RenderOptions& options,
                                      RenderLayout* layout) {
  const GridGeometry& g = grid.geometry();
  const int w = g.size.x(), h = g.size.y();
  const int scale = std::max(1, (options.min_width_px + w - 1) / std::max(1, w));
  const int map_w = w * scale, map_h = h * scale;
  cv::Mat img(kTop + map_h + kBelow, kLeft + map_w + kRight, CV_8UC3, cv::Scalar(255, 255, 255));
  int z0 = 0, z1 = g.size.z();
  if (options.z_m) {
    z0 = static_cast<int>(std::floor((*options.z_m - g.origin.z()) / g.resolution));
    z0 = std::clamp(z0, 0, g.size.z() - 1);
    z1 = z0 + 1;
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool occ = false, known = false, infl = false;
      for (int z = z0; z < z1 && !occ; ++z) {
        const VoxelState s = grid.state(Index3(x, y, z));
        occ = s == VoxelState::kOccupied;
        known = known || s != VoxelState::kUnknown;
        if (options.inflated && options.inflated->blocked(Index3(x, y, z))) infl = true;
      }
      const cv::Vec3b c = occ ? kOccupied : infl ? kInflated : known ? kFree : kUnknown;
      const int row = kTop + (h - 1 - y) * scale;  // y up
      for (int dy = 0; dy < scale; ++dy)
        for (int dx = 0; dx < scale; ++dx) img.at<cv::Vec3b>(row + dy, kLeft + x * scale + dx) = c;
    }

  // Axes in metres (world coordinates), ticks outside the frame.
  const double px_per_m = scale / g.resolution;
  cv::rectangle(img, cv::Point(kLeft - 1, kTop - 1), cv::Point(kLeft + map_w, kTop + map_h), kInk, 1);
  ticks(g.origin.x(), w, g.resolution, px_per_m, map_w, [&](int px, const std::string& label) {
    const int x = kLeft + px, y = kTop + map_h;
    cv::line(img, cv::Point(x, y), cv::Point(x, y + 5), kInk, 1);
    text(img, label, cv::Point(x, y + 19), 0);
  });
  ticks(g.origin.y(), h, g.resolution, px_per_m, map_h, [&](int px, const std::string& label) {
    const int x = kLeft - 1, y = kTop + map_h - px;
    cv::line(img, cv::Point(x - 5, y), cv::Point(x, y), kInk, 1);
    text(img, label, cv::Point(x - 8, y + 5), 1);
  });
  text(img, "y (m)", cv::Point(kLeft - 8, kTop - 10), 1);

  // Key and what is drawn, on the line below the x labels.
  const int key_y = kTop + map_h + 48;
  int x = kLeft;
  std::vector<std::pair<cv::Vec3b, std::string>> key = {{kOccupied, "occupied"}};
  if (options.inflated) key.emplace_back(kInflated, "inflated");
  key.emplace_back(kUnknown, "unknown");
  key.emplace_back(kFree, "free");
  for (const auto& [colour, name] : key) {
    cv::rectangle(img, cv::Point(x, key_y - 11), cv::Point(x + 14, key_y + 1), cv::Scalar(colour),
                  cv::FILLED);
    cv::rectangle(img, cv::Point(x, key_y - 11), cv::Point(x + 14, key_y + 1), kInk, 1);
    text(img, name, cv::Point(x + 20, key_y), -1);
    int base = 0;
    x += 20 + cv::getTextSize(name, cv::FONT_HERSHEY_SIMPLEX, kFont, 1, &base).width + 18;
  }
  std::ostringstream what;
  what.precision(3);
  if (options.z_m)
    what << "x (m); slice z = " << *options.z_m << " m";
  else
    what << "x (m); top-down max projection";
  text(img, what.str(), cv::Point(std::max(x, kLeft + map_w), key_y), 1);

  if (layout) *layout = RenderLayout{kLeft, kTop, scale, img.cols, img.rows, key_y - 5};
  std::vector<unsigned char> png;
  cv::imencode(".png", img, png);
  return png;
}

}  // namespace sarbench::maps
