#include "sarbench/datasets/report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <optional>
#include <sstream>

#include "sarbench/datasets/labels.hpp"
#include "sarbench/datasets/voc.hpp"

namespace sarbench::datasets {
namespace {

using nlohmann::json;

std::string name_of(const CocoGroundTruth& gt, std::int64_t c) {
  const auto n = gt.category_names.find(c);
  return n == gt.category_names.end() ? std::to_string(c) : n->second;
}

std::string file_of(const CocoGroundTruth& gt, std::int64_t image_id) {
  const auto f = gt.image_files.find(image_id);
  return f == gt.image_files.end() ? "" : f->second;
}

json box_json(const Box& b) {
  return json::array({b.x, b.y, b.w, b.h});
}

json counts_json(const Counts& c) {
  return {{"tp", c.tp},           {"fp", c.fp},  {"fn", c.fn}, {"precision", c.precision()},
          {"recall", c.recall()}, {"f1", c.f1()}};
}

json stats_json(const std::array<double, 12>& v) {
  json out = json::object();
  for (std::size_t i = 0; i < 12; ++i) out[coco_stat_names()[i]] = v[i];
  return out;
}

json stat_intervals_json(const CocoBootstrap& boot) {
  json out = json::object();
  for (std::size_t i = 0; i < 12; ++i) out[coco_stat_names()[i]] = boot.stats_ci95[i];
  return out;
}

json per_class_json(const CocoGroundTruth& gt, const CocoEvalResult& r,
                    const std::optional<CocoBootstrap>& boot) {
  json out = json::array();
  for (std::size_t k = 0; k < gt.category_ids.size(); ++k) {
    out.push_back({{"category_id", gt.category_ids[k]},
                   {"name", name_of(gt, gt.category_ids[k])},
                   {"AP", r.per_category_ap[k]}});
    if (boot) out.back()["AP_ci95"] = boot->per_category_ap_ci95[k];
  }
  return out;
}

// AP and AR per area range (the custom ones included), maxDets = the last value.
json per_area_json(const CocoEvalResult& r, const CocoEvalOptions& o) {
  json out = json::array();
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
    out.push_back({{"area", o.area_labels[static_cast<std::size_t>(ar)]},
                   {"range_px2", {rng[0], rng[1]}},
                   {"AP", nap ? ap / static_cast<double>(nap) : -1.0},
                   {"AR", nar ? arr / static_cast<double>(nar) : -1.0}});
  }
  return out;
}

// Precision-recall curves (pycocotools' interpolated precision at its 101 recall thresholds, maxDets = the
// last value) per class and area range, at IoU 0.50 and 0.75: what `sarbench plot detection` draws.
json pr_curves_json(const CocoGroundTruth& gt, const CocoEvalResult& r, const CocoEvalOptions& o) {
  json out = json::array();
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
        out.push_back({{"category_id", cat},
                       {"name", name_of(gt, cat)},
                       {"iou", iou},
                       {"area", o.area_labels[static_cast<std::size_t>(ar)]},
                       {"precision", prec}});
      }
  }
  return out;
}

// pycocotools' summarize() lines, with the maxDets and IoU range each stat used, then the custom areas.
std::string coco_summary(const CocoEvalResult& r, const CocoEvalOptions& o,
                         const std::optional<CocoBootstrap>& boot, const json& per_area) {
  char all_ious[32];
  std::snprintf(all_ious, sizeof all_ious, "%0.2f:%0.2f", r.iou_thresholds.front(), r.iou_thresholds.back());
  const char* stat_ious[12] = {"", "0.50", "0.75", "", "", "", "", "", "", "", "", ""};
  const char* stat_areas[12] = {"all", "all", "all", "small", "medium", "large",
                                "all", "all", "all", "small", "medium", "large"};
  std::ostringstream os;
  for (std::size_t i = 0; i < 12; ++i) {
    char label[160];
    std::snprintf(label, sizeof label, "%-18s %s @[ IoU=%-9s | area=%6s | maxDets=%3d ]",
                  i < 6 ? "Average Precision" : "Average Recall", i < 6 ? "(AP)" : "(AR)",
                  *stat_ious[i] ? stat_ious[i] : all_ious, stat_areas[i], r.stat_max_dets[i]);
    os << " " << label << " = " << std::fixed << std::setprecision(3) << r.stats[i];
    if (boot) os << "  [" << boot->stats_ci95[i][0] << ", " << boot->stats_ci95[i][1] << "]";
    os << "\n";
  }
  for (std::size_t ar = 4; ar < o.area_labels.size(); ++ar)
    os << " AP / AR @[ IoU=0.50:0.95 | area=" << o.area_labels[ar]
       << " ] = " << per_area[ar]["AP"].get<double>() << " / " << per_area[ar]["AR"].get<double>() << "\n";
  return os.str();
}

json error_listing_json(const CocoGroundTruth& gt, const std::vector<const ImageErrors*>& worst) {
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
                       {"file_name", file_of(gt, e->image_id)},
                       {"missed", missed},
                       {"false_positives", fps},
                       {"false_positives_total", e->false_positives_total}});
  }
  return listing;
}

}  // namespace

ReportBlock coco_block(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                       const CocoEvalOptions& o, int bootstrap, std::uint64_t bootstrap_seed,
                       CocoEvalResult* result) {
  const CocoEvalResult r = evaluate_coco(gt, dets, o);
  std::optional<CocoBootstrap> boot;
  if (bootstrap > 0) boot = bootstrap_coco(gt, dets, o, bootstrap, bootstrap_seed);
  ReportBlock out;
  const json per_area = per_area_json(r, o);
  out.json = {{"recall_thresholds", r.recall_thresholds},
              {"pr_curves", pr_curves_json(gt, r, o)},
              {"options",
               {{"max_dets", o.max_dets},
                {"iou_thresholds", r.iou_thresholds},
                {"fix_zero_annotation_id", o.fix_zero_annotation_id},
                {"fix_stat0_max_dets", o.fix_stat0_max_dets},
                {"ignore_difficult", o.ignore_difficult}}},
              {"stats", stats_json(r.stats)},
              {"per_area", per_area},
              {"per_class", per_class_json(gt, r, boot)}};
  if (boot)
    out.json["bootstrap"] = {{"resamples", boot->resamples},
                             {"seed", boot->seed},
                             {"unit", "image"},
                             {"stats_ci95", stat_intervals_json(*boot)}};
  out.text = coco_summary(r, o, boot, per_area);
  if (result) *result = r;
  return out;
}

ReportBlock voc_block(const CocoGroundTruth& gt, const std::vector<Detection>& dets, double iou,
                      bool eleven_point) {
  const VocResult r = evaluate_voc(to_labeled_boxes(gt), to_labeled_boxes(gt, dets), iou, eleven_point);
  json per_class = json::array();
  std::ostringstream os;
  for (const auto& c : r.classes) {
    per_class.push_back(
        {{"label", c.label}, {"positives", c.positives}, {"detections", c.detections}, {"AP", c.ap}});
    os << " " << c.label << ": AP = " << std::fixed << std::setprecision(4) << c.ap << " (" << c.positives
       << " positives, " << c.detections << " detections)\n";
  }
  os << " mAP (" << (eleven_point ? "VOC2007 11-point" : "VOC all-point") << ", IoU >= " << iou
     << ", +1 pixel) = " << std::fixed << std::setprecision(4) << r.map << "\n";
  return {{{"iou_threshold", iou}, {"mAP", r.map}, {"per_class", per_class}}, os.str()};
}

ReportBlock ultralytics_block(const CocoGroundTruth& gt, const std::vector<Detection>& dets) {
  const UltralyticsResult r = evaluate_ultralytics(gt, dets);
  std::ostringstream os;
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
  json block = {{"labelled",
                 "Ultralytics-style (ultralytics.utils.metrics ap_per_class with its validator's matching)"},
                {"iou_thresholds", r.iou_thresholds},
                {"mAP50", r.map50},
                {"mAP50-95", r.map50_95},
                {"precision", r.precision},
                {"recall", r.recall},
                {"f1", r.f1},
                {"best_f1_confidence", r.best_confidence},
                {"per_class", per_class}};
  return {block, os.str()};
}

ReportBlock threshold_block(const CocoGroundTruth& gt, const ThresholdResult& t, int error_images) {
  json per = json::array();
  for (const auto& [c, n] : t.per_class) {
    json j = counts_json(n);
    j["category_id"] = c;
    j["name"] = name_of(gt, c);
    per.push_back(j);
  }
  // The images with the most errors first (ties by image id), as many as asked.
  std::vector<const ImageErrors*> worst;
  for (const auto& e : t.images) worst.push_back(&e);
  std::stable_sort(worst.begin(), worst.end(), [](const auto* a, const auto* b) {
    return a->missed.size() + static_cast<std::size_t>(a->false_positives_total) >
           b->missed.size() + static_cast<std::size_t>(b->false_positives_total);
  });
  if (error_images >= 0 && worst.size() > static_cast<std::size_t>(error_images))
    worst.resize(static_cast<std::size_t>(error_images));
  std::ostringstream os;
  os << std::fixed << std::setprecision(3) << " At confidence >= " << t.confidence << ", IoU >= " << t.iou
     << ": precision " << std::setprecision(4) << t.all.precision() << ", recall " << t.all.recall()
     << ", F1 " << t.all.f1() << " (TP " << t.all.tp << ", FP " << t.all.fp << ", FN " << t.all.fn << "); "
     << t.images.size() << " images with errors\n";
  for (std::size_t i = 0; i < std::min<std::size_t>(3, worst.size()); ++i) {
    const auto* e = worst[i];
    const std::string file = file_of(gt, e->image_id);
    os << "   " << (file.empty() ? std::to_string(e->image_id) : file) << ": " << e->missed.size()
       << " missed, " << e->false_positives_total << " false positives\n";
  }
  json block = {
      {"confidence", t.confidence},
      {"iou", t.iou},
      {"all", counts_json(t.all)},
      {"per_class", per},
      {"images_with_errors", t.images.size()},
      {"error_listing",
       {{"order", "most errors (missed + false positives) first"},
        {"images", error_listing_json(gt, worst)},
        {"false_positive_kinds",
         "duplicate: a same-class ground truth was already matched; wrong_class: IoU >= the threshold with "
         "another class; poor_localisation: best IoU in [0.1, threshold); background: below 0.1"}}}};
  return {block, os.str()};
}

}  // namespace sarbench::datasets
