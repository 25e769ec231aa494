#pragma once
// COCO ground truth and results files, and the COCO bbox evaluation exactly as pycocotools' COCOeval
// computes it, quirks included (detection-eval-reference.md section 1).

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace sarbench::datasets {

struct Box {
  double x = 0, y = 0, w = 0, h = 0;  ///< pixels, top-left corner and size
};

struct GtAnnotation {
  std::int64_t id = 0, image_id = 0, category_id = 0;
  Box bbox;
  double area = 0;  ///< the file's `area` field (used for area ranges, not the box area)
  bool iscrowd = false;
  /// VOC's `difficult`. COCO has no such field: pycocotools counts such a box as a plain ground truth, and
  /// so does evaluate_coco unless CocoEvalOptions::ignore_difficult is set. sarbench reads and writes a
  /// `difficult` key in COCO files so that VOC -> COCO -> VOC keeps the flag.
  bool difficult = false;
};

struct Detection {
  std::int64_t id = 0;  ///< 1-based, in file order (as pycocotools' loadRes)
  std::int64_t image_id = 0, category_id = 0;
  Box bbox;
  double score = 0;
  double area = 0;  ///< w * h
};

struct CocoGroundTruth {
  std::vector<std::int64_t> image_ids;     ///< sorted
  std::vector<std::int64_t> category_ids;  ///< sorted
  std::map<std::int64_t, std::string> category_names;
  std::map<std::int64_t, std::string> image_files;
  /// Width and height in pixels, where the source gives them (COCO `width`/`height`, VOC <size>, image
  /// files).
  std::map<std::int64_t, std::pair<int, int>> image_sizes;
  std::vector<GtAnnotation> annotations;
};

/// Counted, never silently dropped (every mismatch between results and ground truth).
struct ResultsReport {
  std::int64_t read = 0;
  std::int64_t unknown_image =
      0;  ///< dropped: image id not in the ground truth (pycocotools refuses the file)
  std::int64_t unknown_category = 0;         ///< kept but not evaluated (pycocotools ignores them too)
  std::int64_t joined_by_file_name = 0;      ///< entries whose file_name named another image than image_id
  std::string first_joined_by_file_name;     ///< the first of them, e.g. "[3]: 'b.jpg' is image 7, not 2"
  std::int64_t mapped_by_category_name = 0;  ///< `category_name` given and found among the categories
  /// Read by the on-demand reader (canonical entries only) rather than the DOM one; speed only, the
  /// detections are the same.
  bool read_on_demand = false;
};

/// Throws InputError naming the file and the entry for malformed JSON, missing fields, negative box sizes,
/// non-finite values or duplicate ids.
CocoGroundTruth load_coco_ground_truth(const std::string& path);
/// Results list [{image_id, category_id, bbox, score}] (parsed with simdjson: On-Demand for canonical files,
/// else the DOM, which names what is wrong). An entry with a `file_name`
/// that names a ground-truth image (by file name, else by file stem) is joined to it whatever its image_id
/// (PaddleDetection's infer.py numbers images by list position); an entry with a `category_name` found among
/// the categories takes that category's id (class mapping by name).
std::vector<Detection> load_coco_results(const std::string& path, const CocoGroundTruth& gt,
                                         ResultsReport& report);

struct CocoEvalOptions {
  std::vector<double> iou_thresholds;  ///< empty: np.linspace(0.5, 0.95, 10) as pycocotools computes it
  std::vector<std::string> area_labels = {"all", "small", "medium", "large"};
  std::vector<std::array<double, 2>> area_ranges = {
      {0, 1e10}, {0, 32 * 32}, {32 * 32, 96 * 96}, {96 * 96, 1e10}};
  std::vector<int> max_dets = {1, 10, 100};
  /// Quirk fixes, off by default (pycocotools' behaviour): a match to a ground truth with annotation id 0
  /// counts as a false positive; stat 0 uses maxDets = 100 whatever max_dets holds.
  bool fix_zero_annotation_id = false;
  bool fix_stat0_max_dets = false;
  /// VOC's rule in the COCO metric: a difficult ground truth is ignored like a crowd (a detection matching
  /// it is neither TP nor FP, and it is never a miss). Off by default, as pycocotools knows no such flag.
  bool ignore_difficult = false;
};

struct CocoEvalResult {
  std::array<double, 12> stats{};
  std::array<int, 12> stat_max_dets{};  ///< the maxDets each stat was summarised at (pycocotools' summarize)
  std::vector<double> iou_thresholds, recall_thresholds;
  /// precision[t][r][k][a][m] and recall[t][k][a][m], -1 where undefined (pycocotools' layout, flattened).
  std::vector<double> precision, recall;
  int T = 0, R = 0, K = 0, A = 0, M = 0;
  double precision_at(int t, int r, int k, int a, int m) const {
    return precision[(((static_cast<std::size_t>(t) * R + r) * K + k) * A + a) * M + m];
  }
  double recall_at(int t, int k, int a, int m) const {
    return recall[((static_cast<std::size_t>(t) * K + k) * A + a) * M + m];
  }
  /// AP@[.50:.95] per category (area all, last maxDets), -1 where the category has no ground truth.
  std::vector<double> per_category_ap;
  bool zero_annotation_id_seen = false;
};

CocoEvalResult evaluate_coco(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                             const CocoEvalOptions& o);

/// Image-level bootstrap of the COCO evaluation: `resamples` resamples of the images with replacement
/// (xoshiro256** seeded with `seed`, Rng::below per draw; a drawn image keeps its ground truth and its
/// detections, copies count as distinct images), each evaluated exactly as evaluate_coco does. Percentile
/// 95 % intervals of the 12 stats and of each category's AP (-1 entries of a resample are left out).
struct CocoBootstrap {
  int resamples = 0;
  std::uint64_t seed = 0;
  std::array<std::array<double, 2>, 12> stats_ci95{};
  std::vector<std::array<double, 2>> per_category_ap_ci95;  ///< in gt.category_ids order
};
CocoBootstrap bootstrap_coco(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                             const CocoEvalOptions& o, int resamples, std::uint64_t seed);

/// The names of the 12 stats, in order.
const std::array<const char*, 12>& coco_stat_names();

}  // namespace sarbench::datasets
