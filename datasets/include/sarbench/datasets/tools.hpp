#pragma once
// Dataset tools: a deterministic stratified split and the statistics a detector's user checks first
// (class balance, the share of small boxes, images without objects).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sarbench/datasets/coco.hpp"

namespace sarbench::datasets {

struct Split {
  std::string name;
  std::vector<std::int64_t> images;  ///< image ids, in file-name order
  std::int64_t with_objects = 0, without_objects = 0;
};

/// Splits the images by `ratios` (positive, summing to 1), stratified by whether an image has objects:
/// each stratum is shuffled with the seeded xoshiro256** (Fisher-Yates, Rng::below) and cut by the
/// largest-remainder rule, so every split gets its share of empty images and the sizes add up. Names:
/// train/val/test for up to three ratios, else split0, split1, ... unless given.
std::vector<Split> split_images(const CocoGroundTruth& gt, const std::vector<double>& ratios,
                                std::uint64_t seed, std::vector<std::string> names = {});

struct ClassStats {
  std::int64_t category_id = 0;
  std::string name;
  std::int64_t boxes = 0, images = 0, small = 0;
};

struct DatasetStats {
  std::int64_t images = 0, images_without_objects = 0, annotations = 0, crowd = 0, difficult = 0;
  std::vector<ClassStats> classes;  ///< every category, in id order
  /// Box size histogram by sqrt(area) in pixels: edges 0, 8, 16, 32, 64, 96, 128, 256, infinity.
  std::vector<double> size_edges;
  std::vector<std::int64_t> size_counts;
  std::int64_t small = 0, medium = 0,
               large = 0;           ///< COCO's ranges on the box area (w * h): < 32^2, < 96^2, >=
  double median_box_side = 0;       ///< median sqrt(w * h)
  double median_relative_side = 0;  ///< median sqrt(w * h / (W * H)), where sizes are known
  std::vector<std::pair<std::array<int, 2>, std::int64_t>>
      image_sizes;  ///< (W, H) -> count, most common first
};

DatasetStats dataset_stats(const CocoGroundTruth& gt);

}  // namespace sarbench::datasets
