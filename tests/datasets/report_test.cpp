#include "sarbench/datasets/report.hpp"

#include <gtest/gtest.h>

namespace sarbench::datasets {
namespace {

// One image, one person, two detections: a hit (IoU 1) and a false positive elsewhere.
struct TinySet {
  CocoGroundTruth gt;
  std::vector<Detection> dets;
  TinySet() {
    gt.image_ids = {1};
    gt.image_files[1] = "a.jpg";
    gt.category_ids = {1};
    gt.category_names[1] = "person";
    gt.annotations = {{1, 1, 1, {10, 10, 20, 40}, 800, false, false}};
    dets = {{1, 1, 1, {10, 10, 20, 40}, 0.9, 800}, {2, 1, 1, {100, 100, 20, 40}, 0.8, 800}};
  }
};

TEST(DetectionReport, CocoBlockHoldsTheEvaluationAndItsOptions) {
  const TinySet s;
  CocoEvalOptions o;
  o.max_dets = {1, 10, 100};
  CocoEvalResult r;
  const ReportBlock b = coco_block(s.gt, s.dets, o, 0, 1, &r);
  EXPECT_EQ(b.json["stats"]["AP50"].get<double>(), r.stats[1]);
  EXPECT_EQ(b.json["options"]["max_dets"], nlohmann::json({1, 10, 100}));
  EXPECT_FALSE(b.json.contains("bootstrap"));
  ASSERT_EQ(b.json["per_class"].size(), 1U);
  EXPECT_EQ(b.json["per_class"][0]["name"], "person");
  // pycocotools' summarize() line, with the maxDets it used.
  EXPECT_NE(b.text.find(" Average Precision  (AP) @[ IoU=0.50      | area=   all | maxDets=100 ] = "),
            std::string::npos)
      << b.text;

  // Other maxDets reach the evaluation (the summary names them); resamples add intervals.
  o.max_dets = {1, 2, 5};
  const ReportBlock c = coco_block(s.gt, s.dets, o, 20, 7);
  EXPECT_NE(c.text.find("maxDets=  5 ]"), std::string::npos) << c.text;
  EXPECT_EQ(c.json["bootstrap"]["resamples"], 20);
  EXPECT_EQ(c.json["bootstrap"]["seed"], 7);
  EXPECT_TRUE(c.json["per_class"][0].contains("AP_ci95"));
}

TEST(DetectionReport, ThresholdBlockListsTheWorstImages) {
  const TinySet s;
  const ThresholdResult t = evaluate_at_threshold(s.gt, s.dets, 0.5, 0.5, 5);
  const ReportBlock b = threshold_block(s.gt, t, 10);
  EXPECT_EQ(b.json["all"]["tp"], 1);
  EXPECT_EQ(b.json["all"]["fp"], 1);
  ASSERT_EQ(b.json["error_listing"]["images"].size(), 1U);
  EXPECT_EQ(b.json["error_listing"]["images"][0]["file_name"], "a.jpg");
  EXPECT_NE(b.text.find("At confidence >= 0.500, IoU >= 0.500"), std::string::npos) << b.text;
  EXPECT_NE(b.text.find("a.jpg: 0 missed, 1 false positives"), std::string::npos) << b.text;
  // A threshold above both scores leaves the person missed.
  const ReportBlock high = threshold_block(s.gt, evaluate_at_threshold(s.gt, s.dets, 0.95, 0.5, 5), 10);
  EXPECT_EQ(high.json["all"]["fn"], 1);
  EXPECT_EQ(threshold_block(s.gt, t, 0).json["error_listing"]["images"].size(), 0U);
}

TEST(DetectionReport, VocAndUltralyticsBlocksNameTheirMetric) {
  const TinySet s;
  const ReportBlock voc = voc_block(s.gt, s.dets, 0.5, false);
  EXPECT_DOUBLE_EQ(voc.json["mAP"].get<double>(), 1.0);  // the hit ranks first
  EXPECT_NE(voc.text.find("VOC all-point"), std::string::npos);
  EXPECT_NE(voc_block(s.gt, s.dets, 0.5, true).text.find("VOC2007 11-point"), std::string::npos);
  const ReportBlock ul = ultralytics_block(s.gt, s.dets);
  EXPECT_EQ(ul.json["per_class"][0]["labels"], 1);
  EXPECT_NE(ul.text.find("Ultralytics-style metrics"), std::string::npos);
}

}  // namespace
}  // namespace sarbench::datasets
