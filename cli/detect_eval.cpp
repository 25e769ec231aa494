// sarbench detect-eval: detector metrics on a labelled image set (COCO-exact so far).
#include <spdlog/spdlog.h>

#include <cmath>
#include <optional>

#include <iomanip>
#include <iostream>
#include <sstream>

#include "common.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/datasets/coco.hpp"
#include "sarbench/datasets/voc.hpp"
#include "sarbench/datasets/yolo.hpp"
#include "sarbench/eval/provenance.hpp"

namespace sarbench::cli {
namespace {

struct DetectEvalArgs {
  std::string gt, pred, metric = "coco", output;
  double iou = 0.5;
  std::vector<int> max_dets = {1, 10, 100};
  bool fix_zero_id = false, fix_stat0 = false;
  std::string gt_format = "auto", pred_format = "txt", images, names;
  int bootstrap = 0;
  std::uint64_t bootstrap_seed = 1;
};

// The JSON report goes to -o (the readable summary then to stdout), or to stdout (the summary to stderr).
void emit(const std::string& output, const nlohmann::json& report, const std::string& summary) {
  if (output.empty() || output == "-") {
    std::cerr << summary;
    write_json("-", report);
  } else {
    write_json(output, report);
    std::cout << summary;
  }
}

// VOC AP over folders of `class left top width height` ground truth and `class confidence ...` predictions.
void run_voc(const DetectEvalArgs& a) {
  const bool yolo = a.gt_format == "yolo" || a.pred_format == "yolo";
  if (yolo && (a.images.empty() || a.names.empty()))
    throw UsageError("--gt-format/--pred-format yolo",
                     "YOLO labels need --images DIR (for the image sizes) and --names FILE");
  const std::vector<std::string> names = yolo ? datasets::load_names(a.names) : std::vector<std::string>{};
  const std::string gt_format =
      a.gt_format == "auto" ? (datasets::has_voc_xml(a.gt) ? "voc-xml" : "txt") : a.gt_format;
  const auto gt = gt_format == "voc-xml" ? datasets::load_voc_xml(a.gt)
                  : gt_format == "yolo"  ? datasets::load_yolo_boxes(a.gt, a.images, names, false)
                                         : datasets::load_txt_boxes(a.gt, false);
  const auto dets = a.pred_format == "yolo" ? datasets::load_yolo_boxes(a.pred, a.images, names, true)
                                            : datasets::load_txt_boxes(a.pred, true);
  const bool eleven = a.metric == "voc07";
  const datasets::VocResult r = datasets::evaluate_voc(gt, dets, a.iou, eleven);
  nlohmann::json per_class = nlohmann::json::array();
  std::ostringstream os;
  for (const auto& c : r.classes) {
    per_class.push_back(
        {{"label", c.label}, {"positives", c.positives}, {"detections", c.detections}, {"AP", c.ap}});
    os << " " << c.label << ": AP = " << std::fixed << std::setprecision(4) << c.ap << " (" << c.positives
       << " positives, " << c.detections << " detections)\n";
  }
  os << " mAP (" << (eleven ? "VOC2007 11-point" : "VOC all-point") << ", IoU >= " << a.iou
     << ", +1 pixel) = " << std::fixed << std::setprecision(4) << r.map << "\n";
  const nlohmann::json report = {
      {"schema_version", 1},
      {"kind", "detect_eval"},
      {"provenance", eval::provenance(process_argv())},
      {"metric", a.metric},
      {"iou_threshold", a.iou},
      {"ground_truth", {{"folder", a.gt}, {"format", gt_format}, {"boxes", gt.size()}}},
      {"predictions", {{"folder", a.pred}, {"format", a.pred_format}, {"boxes", dets.size()}}},
      {"mAP", r.map},
      {"per_class", per_class}};
  emit(a.output, report, os.str());
}

void run_detect_eval(const DetectEvalArgs& a) {
  if (a.metric == "voc07" || a.metric == "voc") return run_voc(a);
  if (a.metric != "coco")
    throw UsageError("--metric", "'" + a.metric + "' is not implemented yet; available: coco, voc07, voc");
  if (a.max_dets.empty()) throw UsageError("--max-dets", "give at least one value");
  const datasets::CocoGroundTruth gt = datasets::load_coco_ground_truth(a.gt);
  datasets::ResultsReport rep;
  const auto dets = datasets::load_coco_results(a.pred, gt, rep);
  if (rep.unknown_image)
    spdlog::warn("{}: {} detections on images not in the ground truth were dropped", a.pred,
                 rep.unknown_image);
  if (rep.unknown_category)
    spdlog::warn("{}: {} detections of categories not in the ground truth are not evaluated", a.pred,
                 rep.unknown_category);
  datasets::CocoEvalOptions o;
  o.max_dets = a.max_dets;
  o.fix_zero_annotation_id = a.fix_zero_id;
  o.fix_stat0_max_dets = a.fix_stat0;
  const datasets::CocoEvalResult r = datasets::evaluate_coco(gt, dets, o);
  if (r.zero_annotation_id_seen && !a.fix_zero_id)
    spdlog::warn(
        "{}: an annotation has id 0; like pycocotools, its matches count as false positives "
        "(--fix-zero-annotation-id changes that)",
        a.gt);
  nlohmann::json stats = nlohmann::json::object();
  for (int i = 0; i < 12; ++i) stats[datasets::coco_stat_names()[i]] = r.stats[i];
  std::optional<datasets::CocoBootstrap> boot;
  if (a.bootstrap > 0) boot = datasets::bootstrap_coco(gt, dets, o, a.bootstrap, a.bootstrap_seed);
  nlohmann::json per_class = nlohmann::json::array();
  for (std::size_t k = 0; k < gt.category_ids.size(); ++k) {
    per_class.push_back({{"category_id", gt.category_ids[k]},
                         {"name", gt.category_names.at(gt.category_ids[k])},
                         {"AP", r.per_category_ap[k]}});
    if (boot) per_class.back()["AP_ci95"] = boot->per_category_ap_ci95[k];
  }
  // Precision-recall curves (pycocotools' interpolated precision at its 101 recall thresholds, maxDets =
  // the last value) per class and area range, at IoU 0.50 and 0.75: what `sarbench plot detection` draws.
  nlohmann::json pr = nlohmann::json::array();
  for (const double iou : {0.5, 0.75}) {
    int t = -1;
    for (int i = 0; i < r.T; ++i)
      if (std::abs(r.iou_thresholds[static_cast<std::size_t>(i)] - iou) < 1e-9) t = i;
    if (t < 0) continue;
    for (int k = 0; k < r.K; ++k)
      for (int ar = 0; ar < r.A; ++ar) {
        nlohmann::json prec = nlohmann::json::array();
        for (int ri = 0; ri < r.R; ++ri) {
          const double p = r.precision_at(t, ri, k, ar, r.M - 1);
          prec.push_back(p < 0 ? nlohmann::json(nullptr) : nlohmann::json(p));
        }
        const int cat = gt.category_ids[static_cast<std::size_t>(k)];
        pr.push_back({{"category_id", cat},
                      {"name", gt.category_names.at(cat)},
                      {"iou", iou},
                      {"area", o.area_labels[static_cast<std::size_t>(ar)]},
                      {"precision", prec}});
      }
  }
  nlohmann::json report = {{"schema_version", 1},
                           {"kind", "detect_eval"},
                           {"provenance", eval::provenance(process_argv())},
                           {"metric", "coco"},
                           {"recall_thresholds", r.recall_thresholds},
                           {"pr_curves", pr},
                           {"ground_truth",
                            {{"file", a.gt},
                             {"images", gt.image_ids.size()},
                             {"annotations", gt.annotations.size()},
                             {"categories", gt.category_ids.size()}}},
                           {"predictions",
                            {{"file", a.pred},
                             {"read", rep.read},
                             {"evaluated", dets.size()},
                             {"unknown_image", rep.unknown_image},
                             {"unknown_category", rep.unknown_category},
                             {"joined_by_file_name", rep.joined_by_file_name}}},
                           {"options",
                            {{"max_dets", a.max_dets},
                             {"iou_thresholds", r.iou_thresholds},
                             {"fix_zero_annotation_id", a.fix_zero_id},
                             {"fix_stat0_max_dets", a.fix_stat0}}},
                           {"stats", stats},
                           {"per_class", per_class}};
  if (boot) {
    nlohmann::json ci = nlohmann::json::object();
    for (int i = 0; i < 12; ++i)
      ci[datasets::coco_stat_names()[i]] = boot->stats_ci95[static_cast<std::size_t>(i)];
    report["bootstrap"] = {
        {"resamples", boot->resamples}, {"seed", boot->seed}, {"unit", "image"}, {"stats_ci95", ci}};
  }
  // The readable summary goes to stdout; the JSON to -o (or stdout after the summary when -o is absent).
  std::ostringstream os;
  const char* labels[12] = {"Average Precision  (AP) @[ IoU=0.50:0.95 | area=   all | maxDets=100 ]",
                            "Average Precision  (AP) @[ IoU=0.50      | area=   all ]",
                            "Average Precision  (AP) @[ IoU=0.75      | area=   all ]",
                            "Average Precision  (AP) @[ IoU=0.50:0.95 | area= small ]",
                            "Average Precision  (AP) @[ IoU=0.50:0.95 | area=medium ]",
                            "Average Precision  (AP) @[ IoU=0.50:0.95 | area= large ]",
                            "Average Recall     (AR) @[ IoU=0.50:0.95 | area=   all | maxDets[0] ]",
                            "Average Recall     (AR) @[ IoU=0.50:0.95 | area=   all | maxDets[1] ]",
                            "Average Recall     (AR) @[ IoU=0.50:0.95 | area=   all | maxDets[2] ]",
                            "Average Recall     (AR) @[ IoU=0.50:0.95 | area= small ]",
                            "Average Recall     (AR) @[ IoU=0.50:0.95 | area=medium ]",
                            "Average Recall     (AR) @[ IoU=0.50:0.95 | area= large ]"};
  for (int i = 0; i < 12; ++i)
    os << " " << labels[i] << " = " << std::fixed << std::setprecision(3) << r.stats[i] << "\n";
  emit(a.output, report, os.str());
}

}  // namespace

void register_detect_eval_command(CLI::App& app) {
  auto a = std::make_shared<DetectEvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "detect-eval", "Evaluate detections against labels (COCO bbox metrics, equal to pycocotools)");
  cmd->add_option(
         "--gt", a->gt,
         "Ground truth: COCO json (coco), or a folder of 'class left top width height' txt (voc07, voc)")
      ->required();
  cmd->add_option(
         "--pred", a->pred,
         "Predictions: COCO results json (coco), or a folder of 'class confidence left top width height' txt")
      ->required();
  cmd->add_option("--metric", a->metric,
                  "coco (pycocotools-exact), voc07 (11-point AP) or voc (all-point AP, VOC2010+); VOC uses "
                  "the +1 pixel IoU")
      ->capture_default_str();
  cmd->add_option("--iou", a->iou, "VOC IoU threshold")->capture_default_str();
  cmd->add_option("--max-dets", a->max_dets, "maxDets values (pycocotools: 1 10 100)")->capture_default_str();
  cmd->add_flag("--fix-zero-annotation-id", a->fix_zero_id,
                "Count a match to a ground truth with annotation id 0 as a true positive (pycocotools: false "
                "positive)");
  cmd->add_option(
         "--gt-format", a->gt_format,
         "VOC metrics: ground truth folder format: auto (voc-xml if it holds .xml files, else txt), txt, "
         "voc-xml, yolo")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "txt", "voc-xml", "yolo"}));
  cmd->add_option(
         "--pred-format", a->pred_format,
         "VOC metrics: predictions folder format: txt (class confidence left top width height) or yolo "
         "(class_id confidence cx cy w h, normalised)")
      ->capture_default_str()
      ->check(CLI::IsMember({"txt", "yolo"}));
  cmd->add_option("--images", a->images,
                  "Images folder (YOLO labels: the image sizes come from the JPEG/PNG headers)");
  cmd->add_option("--names", a->names, "Class names file, one per line (YOLO class ids index it)");
  cmd->add_option(
         "--bootstrap", a->bootstrap,
         "COCO: image-level bootstrap resamples for 95 % intervals of the stats and per-class AP (0: none)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--bootstrap-seed", a->bootstrap_seed, "Seed of the bootstrap")->capture_default_str();
  cmd->add_flag("--fix-stat0-max-dets", a->fix_stat0,
                "Stat 0 (AP) uses the last --max-dets value (pycocotools hard-codes 100)");
  cmd->add_option("-o,--output", a->output,
                  "Write the JSON report here (atomically); the summary then goes to stdout");
  cmd->callback([a] { run_detect_eval(*a); });
}

}  // namespace sarbench::cli
