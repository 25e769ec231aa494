#include "sarbench/datasets/voc.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "sarbench/core/error.hpp"
#include "tests/test_support.hpp"

namespace sarbench::datasets {
namespace {

TEST(VocEval, PadillaCase1MatchesItsExpectedValues) {
  SARBENCH_REQUIRE_DATA(data);
  const std::string dir = data + "/detection/padilla-case1/";
  const auto gt = load_txt_boxes(dir + "gts", false), dets = load_txt_boxes(dir + "dets", true);
  EXPECT_EQ(gt.size(), 15U);
  EXPECT_EQ(dets.size(), 24U);
  const double thr[4] = {0.1, 0.3, 0.5, 0.75};
  const double eleven[4] = {0.3333333333, 0.2683982683, 0.0303030303, 0.0};
  const double all[4] = {0.3371980676, 0.2456866804, 0.0222222222, 0.0};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(evaluate_voc(gt, dets, thr[i], true).map, eleven[i], 1e-10) << "11-point at " << thr[i];
    EXPECT_NEAR(evaluate_voc(gt, dets, thr[i], false).map, all[i], 1e-10) << "all-point at " << thr[i];
  }
}

TEST(VocEval, VocToyXmlMatchesItsExpectedValues) {
  SARBENCH_REQUIRE_DATA(data);
  const std::string dir = data + "/detection/voc-toy/";
  ASSERT_TRUE(has_voc_xml(dir + "gts_vocpascal_format"));
  const auto gt = load_voc_xml(dir + "gts_vocpascal_format");
  EXPECT_EQ(gt.size(), 12U);
  const auto dets = load_txt_boxes(dir + "dets_classname_abs_xywh", true);
  EXPECT_NEAR(evaluate_voc(gt, dets, 0.5, true).map, 0.886364, 5e-7);
  EXPECT_NEAR(evaluate_voc(gt, dets, 0.5, false).map, 0.895833, 5e-7);
  EXPECT_NEAR(evaluate_voc(gt, dets, 0.75, true).map, 0.492424, 5e-7);
  EXPECT_NEAR(evaluate_voc(gt, dets, 0.75, false).map, 0.509722, 5e-7);
}

TEST(VocLoad, XmlObjectsDifficultFlagsAndErrors) {
  const std::string data = std::string(SARBENCH_SOURCE_DIR) + "/tests/data/";
  const auto boxes = load_voc_xml(data + "voc_xml");
  ASSERT_EQ(boxes.size(), 2U);
  EXPECT_EQ(boxes[0].image, "img1");
  EXPECT_EQ(boxes[0].label, "person");
  EXPECT_FALSE(boxes[0].difficult);
  EXPECT_TRUE(boxes[1].difficult);
  EXPECT_DOUBLE_EQ(boxes[0].box.x, 10);
  EXPECT_DOUBLE_EQ(boxes[0].box.w, 40);
  EXPECT_DOUBLE_EQ(boxes[0].box.h, 60);
  // A difficult ground truth is neither a positive nor a miss: one detection on the easy box gives AP 1.
  const std::vector<LabeledBox> dets = {LabeledBox{"img1", "person", Box{10, 20, 40, 60}, 0.9, false}};
  const VocResult r = evaluate_voc(boxes, dets, 0.5, false);
  ASSERT_EQ(r.classes.size(), 1U);
  EXPECT_EQ(r.classes[0].positives, 1);
  EXPECT_DOUBLE_EQ(r.map, 1.0);
  try {
    load_voc_xml(data + "voc_xml_bad");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("img2.xml: object 1"), std::string::npos) << e.where();
    EXPECT_NE(std::string(e.what()).find("<ymin>"), std::string::npos) << e.what();
  }
}

TEST(VocEval, PlusOnePixelIou) {
  // Two 10 x 10 boxes (11 x 11 pixels inclusive) offset by 5: inter 6 x 11 = 66, union 242 - 66 = 176.
  EXPECT_DOUBLE_EQ(voc_iou({0, 0, 10, 10}, {5, 0, 10, 10}), 66.0 / 176.0);
}

TEST(VocLoad, MalformedLinesNameTheFileAndLine) {
  test::TempDir tmp;
  std::ofstream(tmp.file("a.txt")) << "person 1 2 3 4\nperson 1 2 x\n";
  try {
    load_txt_boxes(tmp.path(), false);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("a.txt:2"), std::string::npos);
  }
  std::ofstream(tmp.file("a.txt")) << "person 1 2 -3 4\n";
  EXPECT_THROW(load_txt_boxes(tmp.path(), false), InputError);
}

}  // namespace
}  // namespace sarbench::datasets
