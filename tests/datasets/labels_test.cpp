#include "sarbench/datasets/labels.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "sarbench/core/error.hpp"
#include "tests/test_support.hpp"

namespace sarbench::datasets {
namespace {

namespace fs = std::filesystem;

void write(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << text;
}

// Two images (one without objects), two classes, VOC XML with a difficult box.
struct VocSet {
  test::TempDir dir;
  std::string labels = dir.file("voc"), images = dir.file("images");
  VocSet() {
    fs::create_directories(images);
    cv::imwrite(images + "/a.jpg", cv::Mat(100, 200, CV_8UC3, cv::Scalar(0, 0, 0)));
    cv::imwrite(images + "/b.png", cv::Mat(50, 80, CV_8UC3, cv::Scalar(0, 0, 0)));
    write(labels + "/a.xml",
          "<annotation><filename>a.jpg</filename><size><width>200</width><height>100</height></size>"
          "<object><name>person</name><difficult>0</difficult><bndbox><xmin>10</xmin><ymin>20</ymin>"
          "<xmax>50</xmax><ymax>90</ymax></bndbox></object>"
          "<object><name>dog</name><difficult>1</difficult><bndbox><xmin>100</xmin><ymin>5</ymin>"
          "<xmax>199</xmax><ymax>60</ymax></bndbox></object></annotation>");
  }
};

TEST(LabelSet, VocXmlWithImagesWithoutLabels) {
  VocSet s;
  const LabelSet l = load_label_set({s.labels, "auto", s.images, "", false, ""});
  EXPECT_EQ(l.format, "voc-xml");
  ASSERT_EQ(l.gt.image_ids.size(), 2U);  // b.png has no XML: an image without objects
  EXPECT_EQ(l.images_without_labels, 1);
  EXPECT_EQ(l.gt.image_files.at(2), "b.png");
  EXPECT_EQ(l.gt.image_sizes.at(2), std::make_pair(80, 50));
  ASSERT_EQ(l.gt.annotations.size(), 2U);
  EXPECT_EQ(l.gt.category_names.at(l.gt.annotations[0].category_id), "person");
  EXPECT_DOUBLE_EQ(l.gt.annotations[0].bbox.w, 40);  // xmax - xmin, as Ultralytics converts VOC
  EXPECT_TRUE(l.gt.annotations[1].difficult);
}

void expect_same_boxes(const LabelSet& x, const LabelSet& y, bool difficult) {
  ASSERT_EQ(x.gt.annotations.size(), y.gt.annotations.size());
  for (std::size_t i = 0; i < x.gt.annotations.size(); ++i) {
    const auto &a = x.gt.annotations[i], &b = y.gt.annotations[i];
    EXPECT_EQ(a.bbox.x, b.bbox.x);
    EXPECT_EQ(a.bbox.y, b.bbox.y);
    EXPECT_EQ(a.bbox.w, b.bbox.w);
    EXPECT_EQ(a.bbox.h, b.bbox.h);
    if (difficult) {
      EXPECT_EQ(a.difficult, b.difficult);
    }
    EXPECT_EQ(x.gt.category_names.at(a.category_id), y.gt.category_names.at(b.category_id));
  }
  EXPECT_EQ(x.gt.image_ids.size(), y.gt.image_ids.size());
  EXPECT_EQ(x.gt.image_sizes, y.gt.image_sizes);
}

TEST(LabelSet, VocCocoVocKeepsEverythingIncludingDifficultFlags) {
  VocSet s;
  const LabelSet voc = load_label_set({s.labels, "auto", s.images, "", false, ""});
  test::TempDir out;
  write_label_set(voc.gt, "coco", out.file("set.json"));
  write_label_set(load_label_set({out.file("set.json"), "auto", "", "", false, ""}).gt, "voc-xml",
                  out.file("voc"));
  expect_same_boxes(voc, load_label_set({out.file("voc"), "auto", "", "", false, ""}), true);
}

TEST(LabelSet, RoundTripsVocYoloCocoVoc) {
  VocSet s;
  const LabelSet voc = load_label_set({s.labels, "auto", s.images, "", false, ""});
  test::TempDir out;
  const WriteReport w = write_label_set(voc.gt, "yolo", out.file("yolo"));
  EXPECT_EQ(w.lost_difficult_flags, 1);  // YOLO has no difficult flag: the box stays, the flag is counted
  EXPECT_TRUE(fs::exists(out.file("yolo/classes.txt")));
  EXPECT_TRUE(fs::exists(out.file("yolo/b.txt")));  // the empty image keeps a (blank) label file
  // Back without the images: the sizes come from image_sizes.txt.
  const LabelSet yolo = load_label_set({out.file("yolo"), "auto", "", "", false, ""});
  EXPECT_EQ(yolo.format, "yolo");
  write_label_set(yolo.gt, "coco", out.file("set.json"));
  const LabelSet coco = load_label_set({out.file("set.json"), "auto", "", "", false, ""});
  EXPECT_EQ(coco.format, "coco");
  write_label_set(coco.gt, "voc-xml", out.file("voc"));
  expect_same_boxes(voc, load_label_set({out.file("voc"), "auto", "", "", false, ""}), false);
}

TEST(LabelSet, WritingRefusesAFolderThatIsNotEmptyAndLeavesNothingPartial) {
  VocSet s;
  const LabelSet voc = load_label_set({s.labels, "auto", s.images, "", false, ""});
  test::TempDir out;
  write(out.file("taken/x.txt"), "x");
  EXPECT_THROW(write_label_set(voc.gt, "yolo", out.file("taken")), InputError);
  CocoGroundTruth no_sizes = voc.gt;
  no_sizes.image_sizes.clear();
  EXPECT_THROW(write_label_set(no_sizes, "yolo", out.file("y")), InputError);
  EXPECT_FALSE(fs::exists(out.file("y")));
  for (const auto& e : fs::directory_iterator(out.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(Predictions, JoinedByStemAndNameWithEveryMismatchCounted) {
  VocSet s;
  const LabelSet l = load_label_set({s.labels, "auto", s.images, "", false, ""});
  test::TempDir p;
  write(p.file("a.txt"), "person 0.9 10 20 40 70\ncat 0.5 0 0 5 5\n");
  write(p.file("zzz.txt"), "person 0.9 10 20 40 70\n");
  ResultsReport rep;
  const auto dets = load_predictions({p.path(), "txt", "", "", false, ""}, l.gt, rep);
  EXPECT_EQ(rep.read, 3);
  EXPECT_EQ(rep.unknown_image, 1);
  EXPECT_EQ(rep.unknown_category, 1);
  ASSERT_EQ(dets.size(), 2U);
  EXPECT_EQ(dets[0].image_id, 1);
  EXPECT_EQ(l.gt.category_names.at(dets[0].category_id), "person");
}

TEST(Predictions, CocoResultsJoinByFileNameAndCategoryName) {
  VocSet s;
  const LabelSet l = load_label_set({s.labels, "auto", s.images, "", false, ""});
  test::TempDir p;
  write(p.file("r.json"),
        R"([{"image_id": 77, "file_name": "b.png", "category_name": "dog", "category_id": 99,)"
        R"( "bbox": [1, 2, 3, 4], "score": 0.5}])");
  ResultsReport rep;
  const auto dets = load_predictions({p.file("r.json"), "auto", "", "", false, ""}, l.gt, rep);
  ASSERT_EQ(dets.size(), 1U);
  EXPECT_EQ(dets[0].image_id, 2);
  EXPECT_EQ(l.gt.category_names.at(dets[0].category_id), "dog");
  EXPECT_EQ(rep.joined_by_file_name, 1);
  EXPECT_EQ(rep.mapped_by_category_name, 1);
}

TEST(Predictions, BadInputsNameTheFileAndLine) {
  VocSet s;
  const LabelSet l = load_label_set({s.labels, "auto", s.images, "", false, ""});
  test::TempDir p;
  write(p.file("a.txt"), "person 0.9 10 20 -4 70\n");
  ResultsReport rep;
  try {
    load_predictions({p.path(), "txt", "", "", false, ""}, l.gt, rep);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("a.txt:1"), std::string::npos) << e.where();
  }
  write(p.file("nan.json"), R"([{"image_id": 1, "category_id": 1, "bbox": [0, 0, 1, 1], "score": NaN}])");
  EXPECT_THROW(load_predictions({p.file("nan.json"), "coco", "", "", false, ""}, l.gt, rep), InputError);
}

TEST(Predictions, TxtXyxyAndRelativeVariants) {
  VocSet s;
  const LabelSet l = load_label_set({s.labels, "auto", s.images, "", false, ""});
  test::TempDir p;
  write(p.file("a.txt"), "person 0.9 0.05 0.2 0.25 0.9\n");  // image a is 200 x 100
  LabelSource src{p.path(), "txt", "", "", false, ""};
  src.txt_boxes = "xyxy";
  src.relative = true;
  ResultsReport rep;
  const auto dets = load_predictions(src, l.gt, rep);
  ASSERT_EQ(dets.size(), 1U);
  EXPECT_NEAR(dets[0].bbox.x, 10, 1e-12);
  EXPECT_NEAR(dets[0].bbox.y, 20, 1e-12);
  EXPECT_NEAR(dets[0].bbox.w, 40, 1e-12);
  EXPECT_NEAR(dets[0].bbox.h, 70, 1e-12);
}

TEST(RestrictClasses, KeepsOnlyTheNamedOnes) {
  VocSet s;
  LabelSet l = load_label_set({s.labels, "auto", s.images, "", false, ""});
  std::vector<Detection> dets = {{1, 1, l.gt.category_ids[0], {0, 0, 1, 1}, 0.5, 1},
                                 {2, 1, l.gt.category_ids[1], {0, 0, 1, 1}, 0.5, 1}};
  EXPECT_EQ(restrict_classes(l.gt, dets, {"person"}), 1);
  EXPECT_EQ(l.gt.category_ids.size(), 1U);
  EXPECT_EQ(l.gt.annotations.size(), 1U);
  EXPECT_THROW(restrict_classes(l.gt, dets, {"unicorn"}), UsageError);
}

TEST(LabelSet, YoloWithDataYamlAndTheUltralyticsLayout) {
  test::TempDir d;
  fs::create_directories(d.file("images/train"));
  cv::imwrite(d.file("images/train/x.jpg"), cv::Mat(40, 100, CV_8UC3, cv::Scalar(0, 0, 0)));
  write(d.file("labels/train/x.txt"), "1 0.5 0.5 0.2 0.5\n");
  write(d.file("data.yaml"), "path: .\nnames:\n  0: person\n  1: bicycle\n");
  const LabelSet l = load_label_set({d.file("labels/train"), "auto", "", "", false, ""});
  EXPECT_EQ(l.format, "yolo");
  ASSERT_EQ(l.gt.annotations.size(), 1U);
  EXPECT_EQ(l.gt.category_names.at(l.gt.annotations[0].category_id), "bicycle");
  EXPECT_DOUBLE_EQ(l.gt.annotations[0].bbox.x, 40);
  EXPECT_DOUBLE_EQ(l.gt.annotations[0].bbox.w, 20);
  EXPECT_DOUBLE_EQ(l.gt.annotations[0].bbox.h, 20);
}

}  // namespace
}  // namespace sarbench::datasets
