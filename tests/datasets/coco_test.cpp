#include "sarbench/datasets/coco.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <map>

#include <tbb/global_control.h>

#include "sarbench/core/error.hpp"
#include "tests/test_support.hpp"

namespace sarbench::datasets {
namespace {

TEST(CocoEval, Val2014SubsetMatchesPycocotoolsTo1e12) {
  SARBENCH_REQUIRE_DATA(data);
  const std::string dir = data + "/detection/coco-val2014-100/";
  const CocoGroundTruth gt = load_coco_ground_truth(dir + "instances_val2014_100.json");
  ResultsReport rep;
  const auto dets = load_coco_results(dir + "fakebbox100_results.json", gt, rep);
  EXPECT_EQ(rep.read, 734);
  EXPECT_EQ(gt.annotations.size(), 839U);
  const CocoEvalResult r = evaluate_coco(gt, dets, CocoEvalOptions{});
  const std::array<double, 12> expected = {0.5045806987249628,  0.6969727247299577, 0.5729816669904824,
                                           0.5856257209410443,  0.5193996948036719, 0.5013978986347466,
                                           0.38681277964578054, 0.5936795762842003, 0.595352982877607,
                                           0.6398109626113442,  0.5664205978994309, 0.5642905982905982};
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(r.stats[i], expected[i], 1e-12) << coco_stat_names()[i];
}

// A tiny ground truth in memory: one image, one category.
CocoGroundTruth tiny(const std::vector<GtAnnotation>& anns) {
  CocoGroundTruth gt;
  gt.image_ids = {1};
  gt.category_ids = {1};
  gt.category_names[1] = "person";
  gt.annotations = anns;
  return gt;
}
Detection det(std::int64_t id, Box b, double score) {
  return Detection{id, 1, 1, b, score, b.w * b.h};
}

TEST(CocoEval, IouExactlyHalfMatchesAtHalf) {
  const CocoGroundTruth gt = tiny({{1, 1, 1, {0, 0, 10, 10}, 100, false}});
  // Overlap 10 x (20/3) over a union of 100 + 100*... : use a box giving IoU exactly 0.5: [0,0,10,5] vs
  // [0,0,10,10].
  const CocoEvalResult r = evaluate_coco(gt, {det(1, {0, 0, 10, 5}, 0.9)}, CocoEvalOptions{});
  EXPECT_DOUBLE_EQ(r.stats[1], 1.0);    // AP50: matched at IoU 0.5
  EXPECT_NEAR(r.stats[2], 0.0, 1e-15);  // AP75: not matched
}

TEST(CocoEval, AreaExactly1024IsBothSmallAndMedium) {
  const CocoGroundTruth gt = tiny({{1, 1, 1, {0, 0, 32, 32}, 1024, false}});
  const CocoEvalResult r = evaluate_coco(gt, {det(1, {0, 0, 32, 32}, 0.9)}, CocoEvalOptions{});
  EXPECT_DOUBLE_EQ(r.stats[3], 1.0);
  EXPECT_DOUBLE_EQ(r.stats[4], 1.0);
  EXPECT_DOUBLE_EQ(r.stats[5], -1.0);  // no large ground truth
}

TEST(CocoEval, CrowdBoxUsesAMaxDetsSlot) {
  // The detection inside the crowd box scores higher and takes the single maxDets=1 slot.
  const CocoGroundTruth gt =
      tiny({{1, 1, 1, {0, 0, 10, 10}, 100, false}, {2, 1, 1, {50, 50, 40, 40}, 1600, true}});
  const CocoEvalResult r =
      evaluate_coco(gt, {det(1, {55, 55, 10, 10}, 0.95), det(2, {0, 0, 10, 10}, 0.9)}, CocoEvalOptions{});
  EXPECT_DOUBLE_EQ(r.stats[6], 0.0);  // AR@1
  EXPECT_DOUBLE_EQ(r.stats[0], 1.0);  // AP: the crowd match is ignored, the real one is a TP
}

TEST(CocoEval, AnnotationIdZeroQuirkAndItsFix) {
  const CocoGroundTruth gt = tiny({{0, 1, 1, {0, 0, 10, 10}, 100, false}});
  const std::vector<Detection> d = {det(1, {0, 0, 10, 10}, 0.9)};
  const CocoEvalResult quirk = evaluate_coco(gt, d, CocoEvalOptions{});
  EXPECT_TRUE(quirk.zero_annotation_id_seen);
  EXPECT_NEAR(quirk.stats[0], 0.0, 1e-15);  // pycocotools counts the match as a false positive
  CocoEvalOptions fixed;
  fixed.fix_zero_annotation_id = true;
  EXPECT_DOUBLE_EQ(evaluate_coco(gt, d, fixed).stats[0], 1.0);
}

TEST(CocoEval, DifficultIsAPlainGroundTruthUnlessIgnoredAsVocDoes) {
  // Two boxes, the second difficult and not detected. pycocotools knows no difficult flag, so its answer is
  // that of the same boxes without it: recall 0.5, AP = 51 / 101 (precision 1 at the recall thresholds
  // 0, 0.01, ..., 0.5).
  std::vector<GtAnnotation> anns = {{1, 1, 1, {0, 0, 10, 10}, 100, false},
                                    {2, 1, 1, {50, 50, 10, 10}, 100, false}};
  const std::vector<Detection> d = {det(1, {0, 0, 10, 10}, 0.9)};
  const double plain = evaluate_coco(tiny(anns), d, CocoEvalOptions{}).stats[0];
  EXPECT_DOUBLE_EQ(plain, 51.0 / 101.0);
  anns[1].difficult = true;
  EXPECT_EQ(evaluate_coco(tiny(anns), d, CocoEvalOptions{}).stats[0], plain);
  CocoEvalOptions voc;
  voc.ignore_difficult = true;
  const CocoEvalResult ignored = evaluate_coco(tiny(anns), d, voc);
  EXPECT_DOUBLE_EQ(ignored.stats[0], 1.0);  // the difficult box is neither a miss nor a match
  EXPECT_DOUBLE_EQ(ignored.stats[8], 1.0);  // AR@100
}

TEST(CocoEval, EmptyResultsGiveZeroAndMissingCategoriesAreExcluded) {
  CocoGroundTruth gt = tiny({{1, 1, 1, {0, 0, 10, 10}, 100, false}});
  gt.category_ids = {1, 2};  // category 2 has no ground truth: excluded (-1), not zero
  const CocoEvalResult r = evaluate_coco(gt, {}, CocoEvalOptions{});
  EXPECT_DOUBLE_EQ(r.stats[0], 0.0);
  EXPECT_DOUBLE_EQ(r.per_category_ap[1], -1.0);
}

TEST(CocoEval, TwoIdenticalDetectionsOfOneGroundTruth) {
  // The first (file order on equal scores, stable sort) is the TP, the second an FP: precision 1 at
  // recall 1 is reached first, so the envelope keeps AP at 1.
  const CocoGroundTruth gt = tiny({{1, 1, 1, {0, 0, 10, 10}, 100, false}});
  const CocoEvalResult r =
      evaluate_coco(gt, {det(1, {0, 0, 10, 10}, 0.9), det(2, {0, 0, 10, 10}, 0.9)}, CocoEvalOptions{});
  EXPECT_DOUBLE_EQ(r.stats[1], 1.0);
  EXPECT_DOUBLE_EQ(r.stats[8], 1.0);
}

TEST(CocoEval, CategoryWithGroundTruthAndNoDetectionCountsAsZero) {
  CocoGroundTruth gt = tiny({{1, 1, 1, {0, 0, 10, 10}, 100, false}, {2, 1, 2, {50, 50, 10, 10}, 100, false}});
  gt.category_ids = {1, 2};
  const CocoEvalResult r = evaluate_coco(gt, {det(1, {0, 0, 10, 10}, 0.9)}, CocoEvalOptions{});
  EXPECT_DOUBLE_EQ(r.per_category_ap[1], 0.0);
  EXPECT_DOUBLE_EQ(r.stats[1], 0.5);  // the mean over both categories
}

TEST(CocoEval, DetectionsOfACategoryWithoutGroundTruthAreExcluded) {
  CocoGroundTruth gt = tiny({{1, 1, 1, {0, 0, 10, 10}, 100, false}});
  gt.category_ids = {1, 2};
  Detection other = det(2, {50, 50, 10, 10}, 0.99);
  other.category_id = 2;
  const CocoEvalResult r = evaluate_coco(gt, {det(1, {0, 0, 10, 10}, 0.9), other}, CocoEvalOptions{});
  EXPECT_DOUBLE_EQ(r.per_category_ap[1], -1.0);
  EXPECT_DOUBLE_EQ(r.stats[1], 1.0);
}

TEST(CocoEval, ResultDoesNotDependOnTheThreadCount) {
  // Categories are evaluated in parallel into their own slots: one thread and many give the same bits.
  CocoGroundTruth gt;
  std::vector<Detection> dets;
  for (std::int64_t c = 1; c <= 8; ++c) {
    gt.category_ids.push_back(c);
    gt.category_names[c] = "c" + std::to_string(c);
  }
  for (std::int64_t i = 1; i <= 20; ++i) {
    gt.image_ids.push_back(i);
    for (std::int64_t c = 1; c <= 8; ++c) {
      const double x = static_cast<double>((i * 7 + c * 13) % 50);
      gt.annotations.push_back({i * 10 + c, i, c, {x, x, 20, 20}, 400, false});
      dets.push_back({static_cast<std::int64_t>(dets.size()) + 1,
                      i,
                      c,
                      {x + static_cast<double>(c % 5), x, 20, 20},
                      0.1 * static_cast<double>((i + c) % 10),
                      400});
    }
  }
  const CocoEvalResult many = evaluate_coco(gt, dets, CocoEvalOptions{});
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const CocoEvalResult single = evaluate_coco(gt, dets, CocoEvalOptions{});
  EXPECT_EQ(many.precision, single.precision);
  EXPECT_EQ(many.stats, single.stats);
}

TEST(CocoBootstrap, SeededIntervalsAroundThePointEstimate) {
  // Four images, one person each; three found well, one missed.
  CocoGroundTruth gt;
  gt.category_ids = {1};
  gt.category_names[1] = "person";
  std::vector<Detection> dets;
  for (std::int64_t i = 1; i <= 4; ++i) {
    gt.image_ids.push_back(i);
    gt.annotations.push_back(GtAnnotation{i, i, 1, Box{10, 10, 40, 40}, 1600, false});
    if (i < 4) dets.push_back(Detection{i, i, 1, Box{11, 10, 40, 40}, 0.9 - 0.1 * i, 1600});
  }
  const CocoEvalResult r = evaluate_coco(gt, dets, CocoEvalOptions{});
  const CocoBootstrap a = bootstrap_coco(gt, dets, CocoEvalOptions{}, 200, 5),
                      b = bootstrap_coco(gt, dets, CocoEvalOptions{}, 200, 5);
  EXPECT_EQ(a.stats_ci95, b.stats_ci95);
  EXPECT_LE(a.stats_ci95[1][0], r.stats[1]);  // AP50
  EXPECT_GE(a.stats_ci95[1][1], r.stats[1]);
  EXPECT_LT(a.stats_ci95[1][0], a.stats_ci95[1][1]);  // the missed image makes resamples differ
  ASSERT_EQ(a.per_category_ap_ci95.size(), 1U);
  EXPECT_EQ(bootstrap_coco(gt, dets, CocoEvalOptions{}, 0, 5).stats_ci95[0][0],
            -1.0);  // no resamples, no interval
}

TEST(CocoLoad, BadInputsAreClearErrors) {
  test::TempDir tmp;
  std::ofstream(tmp.file("bad.json")) << "{ not json";
  EXPECT_THROW(load_coco_ground_truth(tmp.file("bad.json")), InputError);
  std::ofstream(tmp.file("neg.json"))
      << R"({"images":[{"id":1}],"categories":[{"id":1}],"annotations":[{"id":1,"image_id":1,"category_id":1,"bbox":[0,0,-1,2],"area":2}]})";
  EXPECT_THROW(load_coco_ground_truth(tmp.file("neg.json")), InputError);
  std::ofstream(tmp.file("dup.json")) << R"({"images":[{"id":1},{"id":1}],"categories":[],"annotations":[]})";
  EXPECT_THROW(load_coco_ground_truth(tmp.file("dup.json")), InputError);
  const CocoGroundTruth gt = tiny({});
  std::ofstream(tmp.file("res.json"))
      << R"([{"image_id":1,"category_id":1,"bbox":[0,0,1,1],"score":0.5},{"image_id":7,"category_id":1,"bbox":[0,0,1,1],"score":0.5}])";
  ResultsReport rep;
  EXPECT_EQ(load_coco_results(tmp.file("res.json"), gt, rep).size(), 1U);
  EXPECT_EQ(rep.unknown_image, 1);
  std::ofstream(tmp.file("nan.json")) << R"([{"image_id":1,"category_id":1,"bbox":[0,0,1,1],"score":"x"}])";
  EXPECT_THROW(load_coco_results(tmp.file("nan.json"), gt, rep), InputError);
}

// Expects InputError whose text (where and what) contains `what`.
template <class F>
void expect_input_error(F&& f, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no error; expected '" << what << "'";
  } catch (const InputError& e) {
    const std::string text = e.where() + ": " + e.what();
    EXPECT_NE(text.find(what), std::string::npos) << text;
  }
}

std::string gt_json(const std::string& crowd_flag, const std::string& image_id = "1") {
  return R"({"images":[{"id":)" + image_id + R"(,"width":100,"height":100}],"categories":[{"id":1}],
    "annotations":[{"id":1,"image_id":)" +
         image_id + R"(,"category_id":1,"bbox":[10,10,20,40],"area":800,
    "iscrowd":0},{"id":2,"image_id":)" +
         image_id + R"(,"category_id":1,"bbox":[50,10,20,40],"area":800,
    "iscrowd":)" +
         crowd_flag + "}]}";
}

TEST(CocoLoad, FileNameJoinsAreCountedWithTheirFirstExample) {
  test::TempDir tmp;
  const std::string data = SARBENCH_SOURCE_DIR "/tests/data/";
  const CocoGroundTruth gt = load_coco_ground_truth(data + "tiny_coco_gt.json");  // 1: a.jpg, 2: b.jpg
  std::ofstream(tmp.file("res.json")) << R"([
    {"image_id":1,"file_name":"a.jpg","category_id":1,"bbox":[10,10,20,40],"score":0.9},
    {"image_id":0,"file_name":"dir/b.png","category_id":1,"bbox":[50,20,30,30],"score":0.8},
    {"image_id":5,"file_name":"a.jpg","category_id":1,"bbox":[0,0,5,5],"score":0.7}])";
  ResultsReport rep;
  const std::vector<Detection> d = load_coco_results(tmp.file("res.json"), gt, rep);
  ASSERT_EQ(d.size(), 3U);
  EXPECT_EQ(d[0].image_id, 1);  // file_name and image_id agree: not a join
  EXPECT_EQ(d[1].image_id, 2);  // by stem
  EXPECT_EQ(d[2].image_id, 1);
  EXPECT_EQ(rep.joined_by_file_name, 2);
  EXPECT_EQ(rep.first_joined_by_file_name, "[1]: 'dir/b.png' is image 2, not 0");
}

TEST(CocoLoad, BooleanFlagsAreReadAsPycocotoolsTestsThem) {
  // pycocotools tests iscrowd for truth: true is crowd like 1, false is not like 0.
  test::TempDir tmp;
  std::ofstream(tmp.file("res.json")) << R"([{"image_id":1,"category_id":1,"bbox":[10,10,20,40],"score":0.9},
    {"image_id":1,"category_id":1,"bbox":[50,10,20,40],"score":0.8}])";
  std::map<std::string, double> ap;
  for (const std::string f : {"0", "1", "true", "false"}) {
    std::ofstream(tmp.file(f + ".json")) << gt_json(f);
    const CocoGroundTruth gt = load_coco_ground_truth(tmp.file(f + ".json"));
    EXPECT_EQ(gt.annotations[1].iscrowd, f == "1" || f == "true") << f;
    ResultsReport rep;
    ap[f] = evaluate_coco(gt, load_coco_results(tmp.file("res.json"), gt, rep), CocoEvalOptions{}).stats[0];
  }
  EXPECT_EQ(ap["true"], ap["1"]);
  EXPECT_EQ(ap["false"], ap["0"]);
  EXPECT_NE(ap["1"], ap["0"]);  // the crowd box's match is ignored, not a true positive
}

TEST(CocoLoad, IdsAreExactIntegers) {
  test::TempDir tmp;
  const auto gt_file = [&](const std::string& name, const std::string& text) {
    std::ofstream(tmp.file(name)) << text;
    return tmp.file(name);
  };
  // 2^53 and 2^53 + 1 are two images, not one duplicate (they were read as the same double).
  const CocoGroundTruth big = load_coco_ground_truth(gt_file(
      "big.json",
      R"({"images":[{"id":9007199254740992},{"id":9007199254740993}],"categories":[],"annotations":[]})"));
  EXPECT_EQ(big.image_ids, (std::vector<std::int64_t>{9007199254740992LL, 9007199254740993LL}));
  EXPECT_EQ(load_coco_ground_truth(gt_file("one.json", gt_json("0", "1.0"))).image_ids,
            std::vector<std::int64_t>{1});  // an integral double is the same key in Python
  expect_input_error([&] { load_coco_ground_truth(gt_file("half.json", gt_json("0", "1.5"))); },
                     "'id' must be an integer id");
  expect_input_error([&] { load_coco_ground_truth(gt_file("huge.json", gt_json("0", "1e30"))); },
                     "'id' must be an integer id");
  expect_input_error(
      [&] { load_coco_ground_truth(gt_file("u64.json", gt_json("0", "18446744073709551615"))); },
      "beyond the 64-bit integer range");
  expect_input_error([&] { load_coco_ground_truth(gt_file("bool.json", gt_json("0", "true"))); },
                     "'id' must be an integer id");
  expect_input_error(
      [&] {
        load_coco_ground_truth(gt_file(
            "w.json", R"({"images":[{"id":1,"width":3e9,"height":10}],"categories":[],"annotations":[]})"));
      },
      "'width' must be 0 to 2147483647 pixels");
  const CocoGroundTruth gt = tiny({});
  ResultsReport rep;
  expect_input_error(
      [&] {
        load_coco_results(
            gt_file("r.json", R"([{"image_id":1.5,"category_id":1,"bbox":[0,0,1,1],"score":0.5}])"), gt, rep);
      },
      "[0]: 'image_id' must be an integer id");
  expect_input_error(
      [&] {
        load_coco_results(
            gt_file("c.json", R"([{"image_id":1,"category_id":1.5,"bbox":[0,0,1,1],"score":0.5}])"), gt, rep);
      },
      "'category_id' must be an integer id");
  // A number beyond double range: nlohmann's out_of_range (once an "internal" error) is an input error.
  expect_input_error(
      [&] {
        load_coco_results(
            gt_file("s.json", R"([{"image_id":1,"category_id":1,"bbox":[0,0,1,1],"score":1e999}])"), gt, rep);
      },
      "number overflow parsing '1e999'");
}

// The canonical form is read by the on-demand reader, anything else by the DOM reader: an extra key sends
// the same entries through the DOM reader, which must read them alike (joins, names, unknown ids, counts).
TEST(CocoLoad, BothReadersGiveTheSameDetections) {
  test::TempDir tmp;
  const CocoGroundTruth gt =
      load_coco_ground_truth(SARBENCH_SOURCE_DIR "/tests/data/tiny_coco_gt.json");  // 1: a.jpg, 2: b.jpg
  const std::vector<std::string> entries = {
      R"({"image_id":1,"category_id":1,"bbox":[10,10,20,40],"score":0.9})",
      R"({"score":0.25,"bbox":[1.5,2,3e1,4],"category_id":1,"image_id":2})",  // any key order
      R"({"image_id":0,"file_name":"dir/b.png","category_id":1,"bbox":[50,20,30,30],"score":0.8})",
      R"({"image_id":2,"category_name":"person","bbox":[0,0,5,5],"score":0.7})",
      R"({"image_id":2,"category_name":"cat","category_id":9,"bbox":[0,0,5,5],"score":0.6})",
      R"({"image_id":2,"category_name":"dog","bbox":[0,0,5,5],"score":0.5})",
      R"({"image_id":77,"category_id":1,"bbox":[0,0,5,5],"score":0.4})",
      R"({"image_id":1,"category_id":1,"bbox":[0,0,0,0],"score":-3,"file_name":"a\u002ejpg"})"};
  const auto write = [&](const std::string& name, const std::string& extra) {
    std::ofstream out(tmp.file(name));
    out << "[\n";
    for (std::size_t i = 0; i < entries.size(); ++i)
      out << (i ? ",\n" : "") << entries[i].substr(0, entries[i].size() - 1) << (i == 3 ? extra : "") << "}";
    out << "]\n";
  };
  write("canonical.json", "");
  write("extra_key.json", R"(,"id":4)");
  ResultsReport a, b;
  const std::vector<Detection> fast = load_coco_results(tmp.file("canonical.json"), gt, a);
  const std::vector<Detection> dom = load_coco_results(tmp.file("extra_key.json"), gt, b);
  EXPECT_TRUE(a.read_on_demand);
  EXPECT_FALSE(b.read_on_demand);
  ASSERT_EQ(fast.size(), 7U);  // image 77 dropped
  ASSERT_EQ(fast.size(), dom.size());
  for (std::size_t i = 0; i < fast.size(); ++i) {
    EXPECT_EQ(fast[i].id, dom[i].id);
    EXPECT_EQ(fast[i].image_id, dom[i].image_id);
    EXPECT_EQ(fast[i].category_id, dom[i].category_id);
    EXPECT_EQ(fast[i].score, dom[i].score);
    EXPECT_EQ(fast[i].area, dom[i].area);
    EXPECT_EQ(fast[i].bbox.x, dom[i].bbox.x);
    EXPECT_EQ(fast[i].bbox.w, dom[i].bbox.w);
  }
  EXPECT_EQ(fast[1].bbox.w, 30.0);
  EXPECT_EQ(fast[2].image_id, 2);      // joined by stem
  EXPECT_EQ(fast[3].category_id, 1);   // by name
  EXPECT_EQ(fast[4].category_id, 9);   // unknown name: the id
  EXPECT_EQ(fast[5].category_id, -1);  // unknown name, no id
  EXPECT_EQ(fast[6].id, 8);            // ids count the dropped entry too
  for (const ResultsReport* r : {&a, &b}) {
    EXPECT_EQ(r->read, 8);
    EXPECT_EQ(r->unknown_image, 1);
    EXPECT_EQ(r->unknown_category, 2);
    EXPECT_EQ(r->mapped_by_category_name, 1);
    EXPECT_EQ(r->joined_by_file_name, 1);
    EXPECT_EQ(r->first_joined_by_file_name, "[2]: 'dir/b.png' is image 2, not 0");
  }
  // A file whose size is a multiple of the page size: the parser's padding lies past the mapped file.
  {
    std::string page = "[";
    for (int i = 0; i < 60; ++i) page += std::string(i ? "," : "") + entries[0];
    page += "]";
    page.resize(8192, ' ');
    std::ofstream(tmp.file("page.json")) << page;
    ResultsReport p;
    EXPECT_EQ(load_coco_results(tmp.file("page.json"), gt, p).size(), 60U);
    EXPECT_TRUE(p.read_on_demand);
  }
  // A key spelled with an escape is the same key, read by the DOM reader.
  std::ofstream(tmp.file("escaped_key.json"))
      << R"([{"image\u005fid":1,"category_id":1,"bbox":[1,1,1,1],"score":1}])";
  ResultsReport e;
  ASSERT_EQ(load_coco_results(tmp.file("escaped_key.json"), gt, e).size(), 1U);
  EXPECT_FALSE(e.read_on_demand);
  // What the DOM reader refuses, the fast one does not let through: a missing id, a duplicate key that
  // disagrees, trailing content.
  std::ofstream(tmp.file("no_id.json")) << R"([{"category_id":1,"bbox":[1,1,1,1],"score":1}])";
  std::ofstream(tmp.file("trailing.json"))
      << R"([{"image_id":1,"category_id":1,"bbox":[1,1,1,1],"score":1}] [])";
  ResultsReport c;
  EXPECT_THROW(load_coco_results(tmp.file("no_id.json"), gt, c), InputError);
  EXPECT_THROW(load_coco_results(tmp.file("trailing.json"), gt, c), InputError);
}

// A results file of several pieces (the On-Demand reader cuts the list every 8 MiB after an entry): the
// same detections as the DOM reader; a cut that would fall inside a string sends the file to the DOM reader.
TEST(CocoLoad, LargeFilesReadInPiecesAlikeAndCutsInsideStringsFallBack) {
  test::TempDir tmp;
  const CocoGroundTruth gt =
      load_coco_ground_truth(SARBENCH_SOURCE_DIR "/tests/data/tiny_coco_gt.json");  // 1: a.jpg, 2: b.jpg
  const int n = 250000;                                                             // about 20 MB
  const auto write = [&](const std::string& name, const std::string& at_middle) {
    std::ofstream out(tmp.file(name));
    out << "[";
    for (int i = 0; i < n; ++i) {
      out << (i ? ",\n" : "") << R"({"image_id":)" << 1 + i % 2 << R"(,"category_id":1,"bbox":[)" << i % 97
          << ",2," << 1 + i % 13 << R"(,4],"score":)" << (i % 1000) / 1000.0;
      if (i == n / 2) out << at_middle;
      out << "}";
    }
    out << "]\n";
  };
  write("pieces.json", "");
  write("pieces_dom.json", R"(,"id":7)");
  // A file name of braces and commas 2 MB long around the 8 MiB mark: the first cut lands inside it.
  std::string braces;
  while (braces.size() < (2U << 20)) braces += "},{";
  const auto with_file_name = [&](const std::string& name, const std::string& file_name) {
    std::ifstream in(tmp.file("pieces.json"));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t at = text.rfind('}', (8U << 20) - (1U << 20));  // an entry's end 1 MB before the mark
    text.insert(at, R"(,"file_name":")" + file_name + R"(")");
    std::ofstream(tmp.file(name)) << text;
  };
  with_file_name("braces.json", braces);
  with_file_name("control.json", "x},{y");  // the same entry with a short name: read on demand
  ResultsReport a, b, c;
  const std::vector<Detection> fast = load_coco_results(tmp.file("pieces.json"), gt, a);
  const std::vector<Detection> dom = load_coco_results(tmp.file("pieces_dom.json"), gt, b);
  EXPECT_TRUE(a.read_on_demand);
  EXPECT_FALSE(b.read_on_demand);
  ASSERT_EQ(fast.size(), static_cast<std::size_t>(n));
  ASSERT_EQ(dom.size(), fast.size());
  for (std::size_t i = 0; i < fast.size(); ++i) {
    ASSERT_EQ(fast[i].id, dom[i].id) << i;
    ASSERT_EQ(fast[i].image_id, dom[i].image_id) << i;
    ASSERT_EQ(fast[i].bbox.x, dom[i].bbox.x) << i;
    ASSERT_EQ(fast[i].bbox.w, dom[i].bbox.w) << i;
    ASSERT_EQ(fast[i].score, dom[i].score) << i;
  }
  EXPECT_EQ(fast.back().id, n);
  const std::vector<Detection> braced = load_coco_results(tmp.file("braces.json"), gt, c);
  EXPECT_FALSE(c.read_on_demand);
  EXPECT_EQ(braced.size(), fast.size());
  ResultsReport d;
  EXPECT_EQ(load_coco_results(tmp.file("control.json"), gt, d).size(), fast.size());
  EXPECT_TRUE(d.read_on_demand);
  // A trailing comma right after the first cut leaves an empty last piece: still malformed.
  {
    std::ifstream in(tmp.file("pieces.json"));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t cut = text.find("},", 8U << 20);
    text = text.substr(0, cut + 2) + "]\n";
    std::ofstream(tmp.file("trailing_comma.json")) << text;
  }
  ResultsReport t;
  EXPECT_THROW(load_coco_results(tmp.file("trailing_comma.json"), gt, t), InputError);
}

}  // namespace
}  // namespace sarbench::datasets
