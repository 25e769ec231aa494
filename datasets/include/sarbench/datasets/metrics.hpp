#pragma once
// Detector metrics beyond COCO's: Ultralytics-style mAP and best-F1 P/R (detection-eval-reference.md
// section 3), counts at a chosen confidence threshold, and the per-image error listing.

#include <cstdint>
#include <string>
#include <vector>

#include "sarbench/datasets/coco.hpp"

namespace sarbench::datasets {

struct UltralyticsClass {
  std::int64_t category_id = 0;
  std::string name;
  std::int64_t labels = 0, predictions = 0;
  double precision = 0, recall = 0, f1 = 0;  ///< at the best-F1 confidence (shared by all classes)
  double tp = 0, fp = 0;                     ///< Ultralytics' round(r * labels), round(tp / p - tp)
  double ap50 = 0, ap50_95 = 0;
};

struct UltralyticsResult {
  std::vector<double> iou_thresholds;  ///< 0.50, 0.55, ..., 0.95
  /// Classes with at least one label (Ultralytics' unique target classes), in category id order.
  std::vector<UltralyticsClass> classes;
  double map50 = 0, map50_95 = 0;            ///< means over `classes`
  double precision = 0, recall = 0, f1 = 0;  ///< class means at the best-F1 confidence
  double best_confidence = 0;                ///< the confidence on the 1000-point grid that maximises the
                                             ///< smoothed mean F1
};

/// As Ultralytics' validator: per image, the class-masked IoU matrix (no +1, eps 1e-7); for each
/// threshold the pairs with IoU >= t sorted by IoU descending, unique per detection, then (in detection
/// order, i.e. confidence order) unique per ground truth; ap_per_class with 101-point trapezoidal AP and
/// P/R/F1 interpolated on a 1000-point confidence grid, F1 smoothed by a box filter of 10 %. Crowd and
/// difficult ground truths are left out (as Ultralytics' COCO and VOC converters do). Ties in confidence
/// keep image then file order (Ultralytics' numpy quicksort leaves them unspecified).
UltralyticsResult evaluate_ultralytics(const CocoGroundTruth& gt, const std::vector<Detection>& dets);

struct Counts {
  std::int64_t tp = 0, fp = 0, fn = 0;
  double precision() const { return tp + fp ? static_cast<double>(tp) / static_cast<double>(tp + fp) : 0.0; }
  double recall() const { return tp + fn ? static_cast<double>(tp) / static_cast<double>(tp + fn) : 0.0; }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
};

struct FalsePositive {
  Detection detection;
  /// The ground truth of any class that overlaps it most: a class confusion when its category differs
  /// and the IoU reaches the threshold, a duplicate when it is of the same class.
  double best_iou = 0;
  std::int64_t best_category_id = -1;
  std::string kind;  ///< "duplicate", "wrong_class", "poor_localisation" (0.1 <= IoU < t), "background"
};

struct ImageErrors {
  std::int64_t image_id = 0;
  std::vector<GtAnnotation> missed;
  std::vector<FalsePositive> false_positives;  ///< highest scores first, at most `max_false_positives`
  std::int64_t false_positives_total = 0;
};

struct ThresholdResult {
  double confidence = 0, iou = 0;
  Counts all;
  std::vector<std::pair<std::int64_t, Counts>> per_class;  ///< every ground-truth category, in id order
  std::vector<ImageErrors> images;                         ///< images with an error, in id order
};

/// Detections with score >= `confidence`, greedily matched per image and class in score order (stable) to
/// the unmatched ground truth of highest IoU >= `iou` (continuous IoU, as COCO). A detection that only
/// matches a crowd or difficult ground truth is neither TP nor FP; such ground truths are never FN.
/// Detections of categories not in the ground truth are left out (they are counted when loaded).
ThresholdResult evaluate_at_threshold(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                                      double confidence, double iou, int max_false_positives = 5);

/// Continuous IoU (no +1), as COCO and Ultralytics compute it.
double box_iou(const Box& a, const Box& b);

}  // namespace sarbench::datasets
