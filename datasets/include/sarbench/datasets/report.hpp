#pragma once
// The metric blocks of a `sarbench detect-eval` report: each metric's result as JSON and as the summary the
// command prints (for COCO, pycocotools' summarize() lines). docs/detection.md describes the fields.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sarbench/datasets/coco.hpp"
#include "sarbench/datasets/metrics.hpp"

namespace sarbench::datasets {

struct ReportBlock {
  nlohmann::json json;
  std::string text;  ///< the summary, one line per result, each line starting with a space
};

/// COCO (evaluate_coco with `options`): the 12 stats, AP and AR per area range (custom ones included), AP
/// per class, precision-recall curves at IoU 0.50 and 0.75 per class and area range, and the options. With
/// `bootstrap` > 0 resamples (of images, seeded by `bootstrap_seed`) the 95 % intervals of the stats and of
/// each class's AP. `result`, when given, receives the evaluation.
ReportBlock coco_block(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                       const CocoEvalOptions& options, int bootstrap, std::uint64_t bootstrap_seed,
                       CocoEvalResult* result = nullptr);

/// VOC AP per class and mAP at IoU `iou` (11-point VOC2007 when `eleven_point`, else all-point).
ReportBlock voc_block(const CocoGroundTruth& gt, const std::vector<Detection>& dets, double iou,
                      bool eleven_point);

/// Ultralytics-style mAP50, mAP50-95 and P/R/F1 at the best-F1 confidence, overall and per class.
ReportBlock ultralytics_block(const CocoGroundTruth& gt, const std::vector<Detection>& dets);

/// Counts at a confidence threshold, overall and per class, and the `error_images` images with the most
/// errors (missed + false positives) with their errors (all images for a negative count).
ReportBlock threshold_block(const CocoGroundTruth& gt, const ThresholdResult& t, int error_images);

}  // namespace sarbench::datasets
