#pragma once
// Images with their ground truth and predictions drawn, for a person to inspect (OpenCV).

#include <cstdint>
#include <string>
#include <vector>

#include "sarbench/datasets/coco.hpp"

namespace sarbench::datasets {

struct DrawOptions {
  std::string images;        ///< folder of the image files (found by file name, else by stem)
  double confidence = 0.25;  ///< predictions below it are not drawn
  int line_width = 2;
};

/// Writes one JPEG per ground-truth image into `out_dir` (created if needed; each file written to a
/// temporary name and renamed): ground truth in green with its class name, predictions in a colour per
/// class with "name score", a legend in the corner. Returns the number of images written; throws
/// InputError naming the image that cannot be read.
std::int64_t draw_images(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                         const std::string& out_dir, const DrawOptions& o);

}  // namespace sarbench::datasets
