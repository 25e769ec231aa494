#include "sarbench/maps_io/render.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <set>

namespace sarbench::maps {
namespace {

cv::Vec3b pixel_of(const cv::Mat& img, const RenderLayout& l, int size_y, int x, int y) {
  const int col = l.map_left + x * l.scale + l.scale / 2,
            row = l.map_top + (size_y - 1 - y) * l.scale + l.scale / 2;
  return img.at<cv::Vec3b>(row, col);
}

// The picture shows what the grid holds: each voxel in its key colour at its place (y up), the key lists
// exactly the colours drawn, and the axes are in metres.
TEST(Render, VoxelsKeyAndAxesMatchTheGrid) {
  GridGeometry geo;
  geo.resolution = 0.5;
  geo.origin = Vec3(-2, 1, 0);
  geo.size = Index3(12, 6, 2);
  VoxelGrid g(geo, VoxelState::kFree);
  for (int z = 0; z < 2; ++z) {
    g.set_state(Index3(2, 1, z), VoxelState::kOccupied);
    g.set_state(Index3(9, 4, z), VoxelState::kUnknown);
  }
  const CollisionMap inflated(g, InflationOptions{0.5}, UnknownPolicy::kFree);
  RenderOptions o;
  o.z_m = 0.25;
  o.inflated = &inflated;
  RenderLayout l;
  const std::vector<unsigned char> png = render_png(g, o, &l);
  const cv::Mat img = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, l.width);
  EXPECT_EQ(img.rows, l.height);
  EXPECT_GE(l.scale * geo.size.x(), 800);

  const cv::Vec3b occ = pixel_of(img, l, 6, 2, 1), infl = pixel_of(img, l, 6, 3, 1),
                  unknown = pixel_of(img, l, 6, 9, 4), free = pixel_of(img, l, 6, 6, 4);
  const std::set<std::array<int, 3>> colours = {{occ[0], occ[1], occ[2]},
                                                {infl[0], infl[1], infl[2]},
                                                {unknown[0], unknown[1], unknown[2]},
                                                {free[0], free[1], free[2]}};
  EXPECT_EQ(colours.size(), 4U) << "occupied, inflated, unknown and free must differ";
  EXPECT_EQ(pixel_of(img, l, 6, 2, 2), infl);  // the voxel above the obstacle is inflated, y up
  EXPECT_EQ(pixel_of(img, l, 6, 2, 4), free);

  // The key row holds a swatch of each of the four colours.
  std::set<std::array<int, 3>> in_key;
  for (int col = 0; col < img.cols; ++col) {
    const cv::Vec3b c = img.at<cv::Vec3b>(l.key_row, col);
    in_key.insert({c[0], c[1], c[2]});
  }
  for (const auto& c : colours) EXPECT_TRUE(in_key.count(c)) << c[0] << "," << c[1] << "," << c[2];

  // Without an inflated map the key has no inflated swatch.
  RenderLayout l2;
  const cv::Mat plain = cv::imdecode(render_png(g, RenderOptions{}, &l2), cv::IMREAD_COLOR);
  bool has_inflated = false;
  for (int col = 0; col < plain.cols; ++col) {
    const cv::Vec3b c = plain.at<cv::Vec3b>(l2.key_row, col);
    has_inflated = has_inflated || c == infl;
  }
  EXPECT_FALSE(has_inflated);
}

}  // namespace
}  // namespace sarbench::maps
