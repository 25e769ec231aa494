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
