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

std::string name_of(const datasets::CocoGroundTruth& gt, std::int64_t c) {
  const auto n = gt.category_names.find(c);
  return n == gt.category_names.end() ? std::to_string(c) : n->second;
}

json box_json(const datasets::Box& b) {
  return json::array({b.x, b.y, b.w, b.h});
}

json counts_json(const datasets::Counts& c) {
  return {{"tp", c.tp},           {"fp", c.fp},  {"fn", c.fn}, {"precision", c.precision()},
          {"recall", c.recall()}, {"f1", c.f1()}};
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

json threshold_json(const datasets::CocoGroundTruth& gt, const datasets::ThresholdResult& t, int error_images,
                    std::ostream& os) {
  json per = json::array();
  for (const auto& [c, n] : t.per_class) {
    json j = counts_json(n);
    j["category_id"] = c;
    j["name"] = name_of(gt, c);
    per.push_back(j);
  }
  // The images with the most errors first (ties by image id), as many as asked.
  std::vector<const datasets::ImageErrors*> worst;
  for (const auto& e : t.images) worst.push_back(&e);
  std::stable_sort(worst.begin(), worst.end(), [](const auto* a, const auto* b) {
    return a->missed.size() + static_cast<std::size_t>(a->false_positives_total) >
           b->missed.size() + static_cast<std::size_t>(b->false_positives_total);
  });
  if (error_images >= 0 && worst.size() > static_cast<std::size_t>(error_images))
    worst.resize(static_cast<std::size_t>(error_images));
  json listing = json::array();
  for (const auto* e : worst) {
    json missed = json::array(), fps = json::array();
    for (const auto& g : e->missed)
      missed.push_back({{"annotation_id", g.id},
                        {"category", name_of(gt, g.category_id)},
                        {"bbox", box_json(g.bbox)},
                        {"area", g.area}});
    for (const auto& f : e->false_positives) {
      json j = {{"category", name_of(gt, f.detection.category_id)},
                {"score", f.detection.score},
                {"bbox", box_json(f.detection.bbox)},
                {"kind", f.kind},
                {"best_iou", f.best_iou}};
      if (f.best_category_id >= 0 && f.best_iou > 0) j["best_iou_category"] = name_of(gt, f.best_category_id);
      fps.push_back(j);
    }
    listing.push_back({{"image_id", e->image_id},
                       {"file_name", gt.image_files.count(e->image_id) ? gt.image_files.at(e->image_id) : ""},
                       {"missed", missed},
                       {"false_positives", fps},
                       {"false_positives_total", e->false_positives_total}});
  }
  os << " At confidence >= " << t.confidence << ", IoU >= " << t.iou << ": precision " << std::fixed
     << std::setprecision(4) << t.all.precision() << ", recall " << t.all.recall() << ", F1 " << t.all.f1()
     << " (TP " << t.all.tp << ", FP " << t.all.fp << ", FN " << t.all.fn << "); " << t.images.size()
     << " images with errors\n";
  for (std::size_t i = 0; i < std::min<std::size_t>(3, worst.size()); ++i) {
    const auto* e = worst[i];
    os << "   "
       << (gt.image_files.count(e->image_id) ? gt.image_files.at(e->image_id) : std::to_string(e->image_id))
       << ": " << e->missed.size() << " missed, " << e->false_positives_total << " false positives\n";
  }
  return {
      {"confidence", t.confidence},
      {"iou", t.iou},
      {"all", counts_json(t.all)},
      {"per_class", per},
      {"images_with_errors", t.images.size()},
      {"error_listing",
       {{"order", "most errors (missed + false positives) first"},
        {"images", listing},
        {"false_positive_kinds",
         "duplicate: a same-class ground truth was already matched; wrong_class: IoU >= the threshold with "
         "another class; poor_localisation: best IoU in [0.1, threshold); background: below 0.1"}}}};
}

json coco_block(const DetectEvalArgs& a, const datasets::CocoGroundTruth& gt,
                const std::vector<datasets::Detection>& dets, std::ostream& os) {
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
  const datasets::CocoEvalResult r = datasets::evaluate_coco(gt, dets, o);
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
  json stats = json::object();
  for (int i = 0; i < 12; ++i)
    stats[datasets::coco_stat_names()[static_cast<std::size_t>(i)]] = r.stats[static_cast<std::size_t>(i)];
  std::optional<datasets::CocoBootstrap> boot;
  if (a.bootstrap > 0) boot = datasets::bootstrap_coco(gt, dets, o, a.bootstrap, a.bootstrap_seed);
  json per_class = json::array();
  for (std::size_t k = 0; k < gt.category_ids.size(); ++k) {
    per_class.push_back({{"category_id", gt.category_ids[k]},
                         {"name", name_of(gt, gt.category_ids[k])},
                         {"AP", r.per_category_ap[k]}});
    if (boot) per_class.back()["AP_ci95"] = boot->per_category_ap_ci95[k];
  }
  // AP and AR per area range (the custom ones included), maxDets = the last value.
  json per_area = json::array();
  for (int ar = 0; ar < r.A; ++ar) {
    double ap = 0, arr = 0;
    long nap = 0, nar = 0;
    for (int t = 0; t < r.T; ++t)
      for (int k = 0; k < r.K; ++k) {
        for (int ri = 0; ri < r.R; ++ri)
          if (const double v = r.precision_at(t, ri, k, ar, r.M - 1); v > -1) {
            ap += v;
            ++nap;
          }
        if (const double v = r.recall_at(t, k, ar, r.M - 1); v > -1) {
          arr += v;
          ++nar;
        }
      }
    const auto& rng = o.area_ranges[static_cast<std::size_t>(ar)];
    per_area.push_back({{"area", o.area_labels[static_cast<std::size_t>(ar)]},
                        {"range_px2", {rng[0], rng[1]}},
                        {"AP", nap ? ap / static_cast<double>(nap) : -1.0},
                        {"AR", nar ? arr / static_cast<double>(nar) : -1.0}});
  }
  // Precision-recall curves (pycocotools' interpolated precision at its 101 recall thresholds, maxDets =
  // the last value) per class and area range, at IoU 0.50 and 0.75: what `sarbench plot detection` draws.
  json pr = json::array();
  for (const double iou : {0.5, 0.75}) {
    int t = -1;
    for (int i = 0; i < r.T; ++i)
      if (std::abs(r.iou_thresholds[static_cast<std::size_t>(i)] - iou) < 1e-9) t = i;
    if (t < 0) continue;
    for (int k = 0; k < r.K; ++k)
      for (int ar = 0; ar < r.A; ++ar) {
        json prec = json::array();
        for (int ri = 0; ri < r.R; ++ri) {
          const double p = r.precision_at(t, ri, k, ar, r.M - 1);
          prec.push_back(p < 0 ? json(nullptr) : json(p));
        }
        const std::int64_t cat = gt.category_ids[static_cast<std::size_t>(k)];
        pr.push_back({{"category_id", cat},
                      {"name", name_of(gt, cat)},
                      {"iou", iou},
                      {"area", o.area_labels[static_cast<std::size_t>(ar)]},
                      {"precision", prec}});
      }
  }
  json block = {{"recall_thresholds", r.recall_thresholds},
                {"pr_curves", pr},
                {"options",
                 {{"max_dets", a.max_dets},
                  {"iou_thresholds", r.iou_thresholds},
                  {"fix_zero_annotation_id", a.fix_zero_id},
                  {"fix_stat0_max_dets", a.fix_stat0},
                  {"ignore_difficult", a.ignore_difficult}}},
                {"stats", stats},
                {"per_area", per_area},
                {"per_class", per_class}};
  if (boot) {
    json ci = json::object();
    for (int i = 0; i < 12; ++i)
      ci[datasets::coco_stat_names()[static_cast<std::size_t>(i)]] =
          boot->stats_ci95[static_cast<std::size_t>(i)];
    block["bootstrap"] = {
        {"resamples", boot->resamples}, {"seed", boot->seed}, {"unit", "image"}, {"stats_ci95", ci}};
  }
  // pycocotools' summarize() lines, with the maxDets and IoU range each stat used.
  const std::string all_ious =
      fmt::format("{:0.2f}:{:0.2f}", r.iou_thresholds.front(), r.iou_thresholds.back());
  const char* stat_ious[12] = {"", "0.50", "0.75", "", "", "", "", "", "", "", "", ""};
  const char* stat_areas[12] = {"all", "all", "all", "small", "medium", "large",
                                "all", "all", "all", "small", "medium", "large"};
  std::string labels[12];
  for (int i = 0; i < 12; ++i) {
    const std::string iou = *stat_ious[i] ? stat_ious[i] : all_ious;
    labels[i] = fmt::format("{:<18} {} @[ IoU={:<9} | area={:>6s} | maxDets={:>3d} ]",
                            i < 6 ? "Average Precision" : "Average Recall", i < 6 ? "(AP)" : "(AR)", iou,
                            stat_areas[i], r.stat_max_dets[static_cast<std::size_t>(i)]);
  }
  for (int i = 0; i < 12; ++i) {
    os << " " << labels[i] << " = " << std::fixed << std::setprecision(3)
       << r.stats[static_cast<std::size_t>(i)];
    if (boot) {
      const auto& c = boot->stats_ci95[static_cast<std::size_t>(i)];
      os << "  [" << c[0] << ", " << c[1] << "]";
    }
    os << "\n";
  }
  for (std::size_t ar = 4; ar < o.area_labels.size(); ++ar)
    os << " AP / AR @[ IoU=0.50:0.95 | area=" << o.area_labels[ar]
       << " ] = " << per_area[ar]["AP"].get<double>() << " / " << per_area[ar]["AR"].get<double>() << "\n";
  return block;
}

json voc_block(const DetectEvalArgs& a, const datasets::CocoGroundTruth& gt,
               const std::vector<datasets::Detection>& dets, std::ostream& os) {
  const bool eleven = a.metric == "voc07";
  const datasets::VocResult r = datasets::evaluate_voc(datasets::to_labeled_boxes(gt),
                                                       datasets::to_labeled_boxes(gt, dets), a.iou, eleven);
  json per_class = json::array();
  for (const auto& c : r.classes) {
    per_class.push_back(
        {{"label", c.label}, {"positives", c.positives}, {"detections", c.detections}, {"AP", c.ap}});
    os << " " << c.label << ": AP = " << std::fixed << std::setprecision(4) << c.ap << " (" << c.positives
       << " positives, " << c.detections << " detections)\n";
  }
  os << " mAP (" << (eleven ? "VOC2007 11-point" : "VOC all-point") << ", IoU >= " << a.iou
     << ", +1 pixel) = " << std::fixed << std::setprecision(4) << r.map << "\n";
  return {{"iou_threshold", a.iou}, {"mAP", r.map}, {"per_class", per_class}};
}

json ultralytics_block(const datasets::CocoGroundTruth& gt, const std::vector<datasets::Detection>& dets,
                       std::ostream& os) {
  const datasets::UltralyticsResult r = datasets::evaluate_ultralytics(gt, dets);
  json per_class = json::array();
  os << " Ultralytics-style metrics (its validator's matching and 101-point AP; not COCO's numbers)\n";
  os << std::fixed << std::setprecision(3)
     << "  class            labels   preds       P       R   mAP50  mAP50-95\n";
  std::int64_t labels = 0;
  for (const auto& c : r.classes) labels += c.labels;
  os << "  " << std::left << std::setw(15) << "all" << std::right << std::setw(8) << labels << std::setw(8)
     << dets.size() << std::setw(8) << r.precision << std::setw(8) << r.recall << std::setw(8) << r.map50
     << std::setw(10) << r.map50_95 << "\n";
  for (const auto& c : r.classes) {
    per_class.push_back({{"category_id", c.category_id},
                         {"name", c.name},
                         {"labels", c.labels},
                         {"predictions", c.predictions},
                         {"precision", c.precision},
                         {"recall", c.recall},
                         {"f1", c.f1},
                         {"tp", c.tp},
                         {"fp", c.fp},
                         {"mAP50", c.ap50},
                         {"mAP50-95", c.ap50_95}});
    if (r.classes.size() <= 20)
      os << "  " << std::left << std::setw(15) << c.name.substr(0, 15) << std::right << std::setw(8)
         << c.labels << std::setw(8) << c.predictions << std::setw(8) << c.precision << std::setw(8)
         << c.recall << std::setw(8) << c.ap50 << std::setw(10) << c.ap50_95 << "\n";
  }
  os << "  P, R and F1 (" << r.f1 << ") at confidence " << std::setprecision(3) << r.best_confidence
     << ", the maximum of the smoothed mean F1\n";
  return {{"labelled",
           "Ultralytics-style (ultralytics.utils.metrics ap_per_class with its validator's matching)"},
          {"iou_thresholds", r.iou_thresholds},
          {"mAP50", r.map50},
          {"mAP50-95", r.map50_95},
          {"precision", r.precision},
          {"recall", r.recall},
          {"f1", r.f1},
          {"best_f1_confidence", r.best_confidence},
          {"per_class", per_class}};
}

void run_detect_eval(const DetectEvalArgs& a) {
  if (a.max_dets.empty()) throw UsageError("--max-dets", "give at least one value");
  for (const int m : a.max_dets)
    if (m < 1) throw UsageError("--max-dets", "expected positive counts, got " + std::to_string(m));
  for (const double t : a.iou_thresholds)  // NaN fails too (it made AP 1.0)
    if (!(t > 0 && t <= 1))
      throw UsageError("--iou-thresholds", "expected IoU thresholds in (0, 1], got " + std::to_string(t));
  if (!(a.iou > 0 && a.iou <= 1)) throw UsageError("--iou", "expected an IoU threshold in (0, 1]");
  if (!(a.conf >= 0 && a.conf <= 1)) throw UsageError("--conf", "expected a confidence in [0, 1]");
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
  std::ostringstream os;
  const auto t1 = std::chrono::steady_clock::now();
  json block;
  if (a.metric == "coco")
    block = coco_block(a, gt, dets, os);
  else if (voc)
    block = voc_block(a, gt, dets, os);
  else
    block = ultralytics_block(gt, dets, os);
  const double eval_s = seconds_since(t1);
  const auto t2 = std::chrono::steady_clock::now();
  const datasets::ThresholdResult thr =
      datasets::evaluate_at_threshold(gt, dets, a.conf, a.iou, a.errors_per_image);
  json at = threshold_json(gt, thr, a.error_images, os);
  const double thr_s = seconds_since(t2);
  const std::int64_t without_objects = datasets::dataset_stats(gt).images_without_objects;
  json report = {
      {"schema_version", 2},
      {"kind", "detect_eval"},
      {"provenance", eval::provenance(process_argv())},
      {"metric", a.metric},
      {"ground_truth",
       {{"source", a.gt},
        {"format", labels.format},
        {"images", gt.image_ids.size()},
        {"images_without_objects", without_objects},
        {"images_without_label_file", labels.images_without_labels},
        {"label_files_without_image", labels.labels_without_image},
        {"annotations", gt.annotations.size()},
        {"categories", gt.category_ids.size()},
        {"classes_evaluated", a.classes.empty() ? json("all") : json(a.classes)}}},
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
       block},
      {"at_threshold", at},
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
