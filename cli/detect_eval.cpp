// sarbench detect-eval: detector metrics on a labelled image set: COCO (pycocotools-exact), VOC 2007 and
// all-point, and Ultralytics-style; counts at a confidence threshold and the per-image error listing.
#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "common.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/datasets/coco.hpp"
#include "sarbench/datasets/draw.hpp"
#include "sarbench/datasets/labels.hpp"
#include "sarbench/datasets/metrics.hpp"
#include "sarbench/datasets/report.hpp"
#include "sarbench/datasets/tools.hpp"
#include "sarbench/datasets/voc.hpp"
#include "sarbench/eval/provenance.hpp"

namespace sarbench::cli {
namespace {

using nlohmann::json;

struct DetectEvalArgs {
  std::string gt, pred, metric = "coco", output;
  double iou = 0.5, conf = 0.5;
  std::vector<int> max_dets = {1, 10, 100};
  std::vector<double> iou_thresholds;
  std::vector<std::string> area_ranges, classes;
  bool fix_zero_id = false, fix_stat0 = false, ignore_difficult = false;
  std::string gt_format = "auto", pred_format = "auto", images, names, pred_names, draw, sizes;
  std::string txt_boxes = "xywh";
  bool relative = false;
  int bootstrap = 0, error_images = 100, errors_per_image = 5;
  std::uint64_t bootstrap_seed = 1;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// `name:min:max` in square pixels, e.g. tiny:0:256 (a 16 x 16 box).
std::pair<std::string, std::array<double, 2>> parse_area_range(const std::string& s) {
  const auto a = s.find(':'), b = s.rfind(':');
  if (a == std::string::npos || a == b)
    throw UsageError("--area-range", "'" + s + "': expected name:min:max in square pixels, e.g. tiny:0:256");
  try {
    std::size_t n1 = 0, n2 = 0;
    const std::string lo = s.substr(a + 1, b - a - 1), hi = s.substr(b + 1);
    const double l = std::stod(lo, &n1), h = std::stod(hi, &n2);
    if (n1 != lo.size() || n2 != hi.size() || !(l >= 0) || !(h >= l)) throw std::invalid_argument("");
    return {s.substr(0, a), {l, h}};
  } catch (const std::exception&) {
    throw UsageError("--area-range", "'" + s + "': min and max must be numbers with 0 <= min <= max");
  }
}

datasets::CocoEvalOptions coco_options(const DetectEvalArgs& a) {
  datasets::CocoEvalOptions o;
  o.max_dets = a.max_dets;
  o.fix_zero_annotation_id = a.fix_zero_id;
  o.fix_stat0_max_dets = a.fix_stat0;
  o.ignore_difficult = a.ignore_difficult;
  o.iou_thresholds = a.iou_thresholds;
  for (const std::string& s : a.area_ranges) {
    const auto [name, range] = parse_area_range(s);
    const auto it = std::find(o.area_labels.begin(), o.area_labels.end(), name);
    if (it != o.area_labels.end()) {
      o.area_ranges[static_cast<std::size_t>(it - o.area_labels.begin())] = range;
    } else {
      o.area_labels.push_back(name);
      o.area_ranges.push_back(range);
    }
  }
  return o;
}

datasets::ReportBlock coco_block(const DetectEvalArgs& a, const datasets::CocoGroundTruth& gt,
                                 const std::vector<datasets::Detection>& dets) {
  datasets::CocoEvalResult r;
  datasets::ReportBlock block =
      datasets::coco_block(gt, dets, coco_options(a), a.bootstrap, a.bootstrap_seed, &r);
  const auto difficult = std::count_if(gt.annotations.begin(), gt.annotations.end(),
                                       [](const datasets::GtAnnotation& g) { return g.difficult; });
  if (difficult > 0 && !a.ignore_difficult)
    spdlog::warn(
        "{}: {} ground truths are marked difficult; like pycocotools, the COCO metric counts them as plain "
        "ground truths (--ignore-difficult ignores them as VOC does)",
        a.gt, difficult);
  if (r.zero_annotation_id_seen && !a.fix_zero_id)
    spdlog::warn(
        "{}: an annotation has id 0; like pycocotools, its matches count as false positives "
        "(--fix-zero-annotation-id changes that)",
        a.gt);
  return block;
}

// The numeric flags, before any work.
void check_detect_eval_args(const DetectEvalArgs& a) {
  if (a.max_dets.empty()) throw UsageError("--max-dets", "give at least one value");
  for (const int m : a.max_dets)
    if (m < 1) throw UsageError("--max-dets", "expected positive counts, got " + std::to_string(m));
  for (const double t : a.iou_thresholds)  // NaN fails too (it made AP 1.0)
    if (!(t > 0 && t <= 1))
      throw UsageError("--iou-thresholds", "expected IoU thresholds in (0, 1], got " + std::to_string(t));
  if (!(a.iou > 0 && a.iou <= 1)) throw UsageError("--iou", "expected an IoU threshold in (0, 1]");
  if (!(a.conf >= 0 && a.conf <= 1)) throw UsageError("--conf", "expected a confidence in [0, 1]");
}

// What loading found that the user should know: images without labels, predictions dropped or rejoined.
void report_loading(const DetectEvalArgs& a, const datasets::LabelSet& labels,
                    const datasets::ResultsReport& rep) {
  if (labels.images_without_labels)
    spdlog::info("{}: {} images have no label file (counted as images without objects)", a.gt,
                 labels.images_without_labels);
  if (labels.labels_without_image)
    spdlog::warn("{}: {} label files have no image in {}", a.gt, labels.labels_without_image, a.images);
  if (rep.joined_by_file_name)
    spdlog::warn(
        "{}: {} predictions name the file of another image than their image_id and were joined by "
        "file name (first: {})",
        a.pred, rep.joined_by_file_name, rep.first_joined_by_file_name);
  if (rep.unknown_image)
    spdlog::warn("{}: {} predictions on images not in the ground truth were dropped", a.pred,
                 rep.unknown_image);
  if (rep.unknown_category)
    spdlog::warn("{}: {} predictions of classes not in the ground truth are not evaluated", a.pred,
                 rep.unknown_category);
}

// The report's ground_truth block.
json ground_truth_json(const DetectEvalArgs& a, const datasets::LabelSet& labels) {
  const datasets::CocoGroundTruth& gt = labels.gt;
  return {{"source", a.gt},
          {"format", labels.format},
          {"images", gt.image_ids.size()},
          {"images_without_objects", datasets::dataset_stats(gt).images_without_objects},
          {"images_without_label_file", labels.images_without_labels},
          {"label_files_without_image", labels.labels_without_image},
          {"annotations", gt.annotations.size()},
          {"categories", gt.category_ids.size()},
          {"classes_evaluated", a.classes.empty() ? json("all") : json(a.classes)}};
}

void run_detect_eval(const DetectEvalArgs& a) {
  check_detect_eval_args(a);
  check_outputs({a.output}, {a.draw});  // before any work, and before --draw writes into its folder
  const bool voc = a.metric == "voc07" || a.metric == "voc";
  const auto t0 = std::chrono::steady_clock::now();
  datasets::LabelSource gs{a.gt, a.gt_format, a.images, a.names, voc, a.sizes, a.txt_boxes, a.relative};
  datasets::LabelSet labels = datasets::load_label_set(gs);
  datasets::CocoGroundTruth& gt = labels.gt;
  datasets::LabelSource ps{
      a.pred, a.pred_format, a.images,  a.pred_names.empty() ? a.names : a.pred_names, voc,
      "",     a.txt_boxes,   a.relative};
  datasets::ResultsReport rep;
  std::vector<datasets::Detection> dets = datasets::load_predictions(ps, gt, rep);
  std::int64_t other_classes = 0;
  if (!a.classes.empty()) other_classes = datasets::restrict_classes(gt, dets, a.classes);
  const double load_s = seconds_since(t0);
  report_loading(a, labels, rep);
  const auto t1 = std::chrono::steady_clock::now();
  const datasets::ReportBlock block = a.metric == "coco" ? coco_block(a, gt, dets)
                                      : voc ? datasets::voc_block(gt, dets, a.iou, a.metric == "voc07")
                                            : datasets::ultralytics_block(gt, dets);
  const double eval_s = seconds_since(t1);
  const auto t2 = std::chrono::steady_clock::now();
  const datasets::ReportBlock at = datasets::threshold_block(
      gt, datasets::evaluate_at_threshold(gt, dets, a.conf, a.iou, a.errors_per_image), a.error_images);
  const double thr_s = seconds_since(t2);
  std::ostringstream os;
  os << block.text << at.text;
  json report = {
      {"schema_version", 2},
      {"kind", "detect_eval"},
      {"provenance", eval::provenance(process_argv())},
      {"metric", a.metric},
      {"ground_truth", ground_truth_json(a, labels)},
      {"predictions",
       {{"source", a.pred},
        {"format", datasets::resolve_prediction_format(ps)},
        {"read", rep.read},
        {"evaluated", dets.size() - static_cast<std::size_t>(rep.unknown_category)},
        {"other_classes_left_out", other_classes},
        {"unknown_image", rep.unknown_image},
        {"unknown_category", rep.unknown_category},
        {"joined_by_file_name", rep.joined_by_file_name},
        {"mapped_by_category_name", rep.mapped_by_category_name}}},
      {a.metric == "coco" ? "coco"
       : voc              ? "voc"
                          : "ultralytics",
       block.json},
      {"at_threshold", at.json},
      {"timing", {{"load_seconds", load_s}, {"evaluate_seconds", eval_s}, {"threshold_seconds", thr_s}}}};
  if (!a.draw.empty()) {
    datasets::DrawOptions d;
    d.images = a.images.empty() ? labels.images_dir : a.images;
    d.confidence = a.conf;
    const std::int64_t n = datasets::draw_images(gt, dets, a.draw, d);
    report["drawn"] = {{"folder", a.draw}, {"images", n}};
    os << " Drew " << n << " images into " << a.draw << "\n";
  }
  emit_report(a.output, report, os.str());
}

}  // namespace

void register_detect_eval_command(CLI::App& app) {
  auto a = std::make_shared<DetectEvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "detect-eval",
      "Evaluate detections against labels: COCO (equal to pycocotools), VOC, Ultralytics-style; counts at a "
      "confidence threshold; the images with the most errors");
  cmd->add_option("--gt", a->gt,
                  "Ground truth: a COCO json, or a folder of Pascal VOC XML, YOLO txt or 'class left top "
                  "width height' txt")
      ->required();
  cmd->add_option(
         "--pred", a->pred,
         "Predictions: a COCO results json (PaddleDetection's bbox.json too), or a folder of txt files (see "
         "--pred-format)")
      ->required();
  cmd->add_option(
         "--gt-format", a->gt_format,
         "auto (a .json is coco; a folder with .xml voc-xml; with a names file, classes.txt or data.yaml "
         "yolo; else txt), coco, voc-xml, yolo, txt")
      ->capture_default_str()
      ->check(CLI::IsMember(datasets::label_formats()));
  cmd->add_option(
         "--pred-format", a->pred_format,
         "auto (a .json is coco, a folder txt), coco, txt (class confidence left top width height, pixels), "
         "yolo (class_id confidence cx cy w h, normalised), ultralytics (class_id cx cy w h confidence)")
      ->capture_default_str()
      ->check(CLI::IsMember(datasets::prediction_formats()));
  cmd->add_option(
      "--images", a->images,
      "Images folder: YOLO sizes (default: the labels path with 'labels' replaced by 'images'), images "
      "without labels, --draw");
  cmd->add_option("--names", a->names,
                  "Class names: one per line, or a YOLO data.yaml (YOLO class ids index it)");
  cmd->add_option("--txt-boxes", a->txt_boxes,
                  "txt formats: the four numbers are xywh (left top width height), xyxy (left top right "
                  "bottom) or cxcywh")
      ->capture_default_str()
      ->check(CLI::IsMember({"xywh", "xyxy", "cxcywh"}));
  cmd->add_flag("--relative", a->relative,
                "txt formats: the numbers are relative to the image size (needs the sizes)");
  cmd->add_option("--sizes", a->sizes,
                  "YOLO: image size list ('stem width height' lines) instead of the images");
  cmd->add_option("--pred-names", a->pred_names, "Class names of YOLO predictions, if not those of --names");
  cmd->add_option(
         "--metric", a->metric,
         "coco (pycocotools-exact), voc07 (11-point AP), voc (all-point AP, VOC2010+; both +1 pixel IoU), "
         "ultralytics (Ultralytics' validator: mAP50, mAP50-95, P/R/F1 at the best-F1 confidence)")
      ->capture_default_str()
      ->check(CLI::IsMember({"coco", "voc07", "voc", "ultralytics"}));
  cmd->add_option("--classes", a->classes,
                  "Evaluate only these classes (names or ids, comma-separated), e.g. --classes person")
      ->delimiter(',');
  cmd->add_option("--iou", a->iou, "IoU threshold of the VOC metrics and of the counts at --conf")
      ->capture_default_str();
  cmd->add_option("--conf", a->conf,
                  "Confidence threshold of the precision/recall/F1 counts and the error listing")
      ->capture_default_str();
  cmd->add_option("--error-images", a->error_images,
                  "How many images the error listing gives, most errors first (-1: all)")
      ->capture_default_str();
  cmd->add_option("--errors-per-image", a->errors_per_image,
                  "Highest-scoring false positives listed per image")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-dets", a->max_dets, "COCO maxDets values (pycocotools: 1 10 100)")
      ->capture_default_str();
  cmd->add_option("--iou-thresholds", a->iou_thresholds, "COCO IoU thresholds (default 0.50:0.05:0.95)")
      ->delimiter(',');
  cmd->add_option(
      "--area-range", a->area_ranges,
      "COCO area range name:min:max in square pixels (repeatable; e.g. tiny:0:256 for boxes up to 16 x 16; "
      "all/small/medium/large redefine COCO's)");
  cmd->add_flag("--fix-zero-annotation-id", a->fix_zero_id,
                "Count a match to a ground truth with annotation id 0 as a true positive (pycocotools: false "
                "positive)");
  cmd->add_flag("--fix-stat0-max-dets", a->fix_stat0,
                "Stat 0 (AP) uses the last --max-dets value (pycocotools hard-codes 100)");
  cmd->add_flag("--ignore-difficult", a->ignore_difficult,
                "COCO: ignore difficult ground truths as VOC does (pycocotools counts them as plain ones)");
  cmd->add_option(
         "--bootstrap", a->bootstrap,
         "COCO: image-level bootstrap resamples for 95 % intervals of the stats and per-class AP (0: none)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--bootstrap-seed", a->bootstrap_seed, "Seed of the bootstrap")->capture_default_str();
  cmd->add_option(
      "--draw", a->draw,
      "Write every image with its ground truth (green) and predictions >= --conf (coloured by class, with "
      "scores) into this folder; needs --images");
  cmd->add_option("-o,--output", a->output,
                  "Write the JSON report here (atomically); the summary then goes to stdout");
  cmd->callback([a] { run_detect_eval(*a); });
}

}  // namespace sarbench::cli
