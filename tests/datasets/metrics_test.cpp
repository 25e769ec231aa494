#include "sarbench/datasets/metrics.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

#include "tests/test_support.hpp"

namespace sarbench::datasets {
namespace {

// tests/data/ultralytics/case.json: 6 images, 3 classes, boxes [class, x, y, w, h(, score)], and what an
// independent numpy transcription of Ultralytics' validator (reference.py beside it) gives.
TEST(Ultralytics, MatchesTheNumpyTranscriptionOfItsValidator) {
  std::ifstream in(std::string(SARBENCH_SOURCE_DIR) + "/tests/data/ultralytics/case.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  CocoGroundTruth gt;
  for (int c = 0; c < 3; ++c) {
    gt.category_ids.push_back(c);
    gt.category_names[c] = "c" + std::to_string(c);
  }
  std::vector<Detection> dets;
  std::int64_t image = 0, ann = 0;
  for (const auto& im : j["images"]) {
    gt.image_ids.push_back(++image);
    for (const auto& g : im["gt"]) {
      const Box b{g[1].get<double>(), g[2].get<double>(), g[3].get<double>(), g[4].get<double>()};
      gt.annotations.push_back({++ann, image, g[0].get<std::int64_t>(), b, b.w * b.h, false});
    }
    for (const auto& d : im["det"]) {
      const Box b{d[1].get<double>(), d[2].get<double>(), d[3].get<double>(), d[4].get<double>()};
      dets.push_back({static_cast<std::int64_t>(dets.size()) + 1, image, d[0].get<std::int64_t>(), b,
                      d[5].get<double>(), b.w * b.h});
    }
  }
  const UltralyticsResult r = evaluate_ultralytics(gt, dets);
  const auto& e = j["expected"];
  EXPECT_NEAR(r.map50, e["map50"].get<double>(), 1e-12);
  EXPECT_NEAR(r.map50_95, e["map"].get<double>(), 1e-12);
  EXPECT_NEAR(r.precision, e["p"].get<double>(), 1e-12);
  EXPECT_NEAR(r.recall, e["r"].get<double>(), 1e-12);
  EXPECT_NEAR(r.f1, e["f1"].get<double>(), 1e-12);
  EXPECT_NEAR(r.best_confidence, e["conf"].get<double>(), 1e-12);
  ASSERT_EQ(r.classes.size(), 3U);
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_NEAR(r.classes[c].ap50, e["ap50"][c].get<double>(), 1e-12);
    EXPECT_NEAR(r.classes[c].ap50_95, e["ap"][c].get<double>(), 1e-12);
  }
}

CocoGroundTruth one_class(const std::vector<Box>& boxes) {
  CocoGroundTruth gt;
  gt.image_ids = {1};
  gt.category_ids = {1};
  gt.category_names[1] = "person";
  std::int64_t id = 0;
  for (const Box& b : boxes) gt.annotations.push_back({++id, 1, 1, b, b.w * b.h, false});
  return gt;
}

Detection det(std::int64_t id, Box b, double score, std::int64_t category = 1) {
  return {id, 1, category, b, score, b.w * b.h};
}

TEST(Ultralytics, OneHitOneMissGivesTheTrapezoidalArea) {
  // Recall 0.5 at precision 1, then a false positive: the 101-point trapezoid of the envelope
  // 1 on [0, 0.5), 0.5 at 0.5 falling linearly to 0 at 1 is 0.49 + 0.0075 + 0.125 = 0.6225.
  const CocoGroundTruth gt = one_class({{0, 0, 10, 10}, {50, 50, 10, 10}});
  const UltralyticsResult r =
      evaluate_ultralytics(gt, {det(1, {0, 0, 10, 10}, 0.9), det(2, {80, 80, 5, 5}, 0.8)});
  ASSERT_EQ(r.classes.size(), 1U);
  EXPECT_NEAR(r.map50, 0.6225, 1e-12);
  EXPECT_NEAR(r.map50_95, 0.6225, 1e-12);
}

TEST(Ultralytics, CrowdAndDifficultGroundTruthsAreLeftOut) {
  CocoGroundTruth gt = one_class({{0, 0, 10, 10}, {50, 50, 10, 10}});
  gt.annotations[1].difficult = true;
  const UltralyticsResult r = evaluate_ultralytics(gt, {det(1, {0, 0, 10, 10}, 0.9)});
  EXPECT_EQ(r.classes[0].labels, 1);
  // A perfect detector scores 0.995 in Ultralytics: the envelope ends at (1, 0), so the last trapezoid
  // of the 101-point grid is half a step short.
  EXPECT_NEAR(r.map50, 0.995, 1e-12);
}

TEST(Threshold, CountsAndErrorKinds) {
  CocoGroundTruth gt = one_class({{0, 0, 10, 10}, {50, 50, 10, 10}, {100, 100, 10, 10}});
  gt.category_ids.push_back(2);
  gt.category_names[2] = "car";
  gt.annotations.push_back({4, 1, 2, {200, 200, 10, 10}, 100, false});
  const std::vector<Detection> dets = {det(1, {0, 0, 10, 10}, 0.9),       // TP
                                       det(2, {0, 0, 10, 10}, 0.8),       // duplicate of the first
                                       det(3, {200, 200, 10, 10}, 0.7),   // a person on the car: wrong class
                                       det(4, {53, 50, 10, 10}, 0.6),     // IoU 0.54: a TP at 0.5
                                       det(5, {104, 100, 10, 10}, 0.65),  // IoU 0.43: poor localisation
                                       det(6, {400, 400, 10, 10}, 0.55),  // background
                                       det(7, {100, 100, 10, 10}, 0.1)};  // below the confidence threshold
  const ThresholdResult t = evaluate_at_threshold(gt, dets, 0.5, 0.5);
  EXPECT_EQ(t.all.tp, 2);
  EXPECT_EQ(t.all.fp, 4);
  EXPECT_EQ(t.all.fn, 2);  // the person at (100, 100) and the car
  ASSERT_EQ(t.per_class.size(), 2U);
  EXPECT_EQ(t.per_class[1].second.fn, 1);
  EXPECT_NEAR(t.all.precision(), 2.0 / 6.0, 1e-15);
  EXPECT_NEAR(t.all.recall(), 0.5, 1e-15);
  ASSERT_EQ(t.images.size(), 1U);
  const auto& fps = t.images[0].false_positives;
  ASSERT_EQ(fps.size(), 4U);
  EXPECT_EQ(fps[0].kind, "duplicate");
  EXPECT_EQ(fps[1].kind, "wrong_class");
  EXPECT_EQ(fps[1].best_category_id, 2);
  EXPECT_EQ(fps[2].kind, "poor_localisation");
  EXPECT_EQ(fps[3].kind, "background");
  EXPECT_EQ(t.images[0].missed.size(), 2U);
}

TEST(Threshold, CrowdMatchesAreNeitherTruePositiveNorFalsePositive) {
  CocoGroundTruth gt = one_class({{0, 0, 100, 100}});
  gt.annotations[0].iscrowd = true;
  const ThresholdResult t = evaluate_at_threshold(gt, {det(1, {0, 0, 100, 100}, 0.9)}, 0.5, 0.5);
  EXPECT_EQ(t.all.tp + t.all.fp + t.all.fn, 0);
}

}  // namespace
}  // namespace sarbench::datasets
