#include "sarbench/maps_io/render.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <sstream>

namespace sarbench::maps {

std::vector<unsigned char> render_png(const VoxelGrid& grid, const RenderOptions& options) {
  const GridGeometry& g = grid.geometry();
  const int w = g.size.x(), h = g.size.y();
  const int scale = std::max(1, (options.min_width_px + w - 1) / std::max(1, w));
  const int bar_h = 40;
  cv::Mat img(h * scale + bar_h, w * scale, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Vec3b kFree(255, 255, 255), kOcc(40, 40, 40), kUnknown(170, 170, 170), kInflated(150, 190, 235);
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
      const cv::Vec3b c = occ ? kOcc : infl ? kInflated : known ? kFree : kUnknown;
      const int row = (h - 1 - y) * scale;  // y up
      for (int dy = 0; dy < scale; ++dy)
        for (int dx = 0; dx < scale; ++dx) img.at<cv::Vec3b>(row + dy, x * scale + dx) = c;
    }
  // Scale bar: the largest 1/2/5 x 10^k metres that fits in a quarter of the width.
  const double px_per_m = scale / g.resolution;
  const double target = 0.25 * w * scale / px_per_m;
  const double p10 = std::pow(10.0, std::floor(std::log10(target)));
  double len = p10;
  for (const double m : {5.0, 2.0, 1.0})
    if (m * p10 <= target) {
      len = m * p10;
      break;
    }
  const int x0 = 10, y0 = h * scale + 25, bar_px = static_cast<int>(std::lround(len * px_per_m));
  cv::rectangle(img, cv::Point(x0, y0 - 6), cv::Point(x0 + bar_px, y0), cv::Scalar(0, 0, 0), cv::FILLED);
  std::ostringstream label;
  label << len << " m";
  std::ostringstream what;
  what.precision(3);
  if (options.z_m)
    what << "slice z = " << *options.z_m << " m";
  else
    what << "top-down max projection";
  cv::putText(img, label.str(), cv::Point(x0 + bar_px + 8, y0), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, what.str(), cv::Point(std::max(x0, w * scale - 260), y0), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::vector<unsigned char> png;
  cv::imencode(".png", img, png);
  return png;
}

}  // namespace sarbench::maps
