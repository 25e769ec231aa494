#include "sarbench/datasets/detector.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <opencv2/imgcodecs.hpp>

#include "sarbench/core/error.hpp"
#include "tests/test_support.hpp"

namespace sarbench::datasets {
namespace {

const std::string kOnnx = std::string(SARBENCH_SOURCE_DIR) + "/tests/data/onnx/";

// tests/data/onnx/*.onnx are made by scripts/make_test_onnx.py: constant heads, so the decoded boxes are
// known exactly. The image is 128 x 96: YOLO letterboxes it into 64 x 64 at scale 0.5 with 8 pixels of
// padding at the top; DETR resizes it.
TEST(OnnxDetector, YoloV5HeadLetterboxAndNms) {
  DetectorOptions o;
  o.input_width = o.input_height = 64;
  o.class_names = {"person", "dog"};
  const auto d = make_detector("onnx:" + kOnnx + "yolov5_tiny.onnx", o);
  const auto boxes = d->detect(cv::Mat(96, 128, CV_8UC3, cv::Scalar(10, 20, 30)));
  ASSERT_EQ(boxes.size(), 2U);  // the duplicate is removed by NMS, the weak rows by the threshold
  EXPECT_EQ(boxes[0].label, "person");
  EXPECT_NEAR(boxes[0].confidence, 0.9 * 0.95, 1e-6);
  EXPECT_NEAR(boxes[0].box.x, 48, 1e-4);
  EXPECT_NEAR(boxes[0].box.y, 12, 1e-4);
  EXPECT_NEAR(boxes[0].box.w, 32, 1e-4);
  EXPECT_NEAR(boxes[0].box.h, 40, 1e-4);
  EXPECT_EQ(boxes[1].label, "dog");
  EXPECT_NEAR(boxes[1].box.x, 12, 1e-4);
  EXPECT_NEAR(boxes[1].box.y, 56, 1e-4);
}

TEST(OnnxDetector, DetrHeadSoftmaxWithNoObjectColumn) {
  DetectorOptions o;
  o.input_width = o.input_height = 64;
  const auto d = make_detector("onnx:" + kOnnx + "detr_tiny.onnx", o);
  const auto boxes = d->detect(cv::Mat(96, 128, CV_8UC3, cv::Scalar(10, 20, 30)));
  ASSERT_EQ(boxes.size(), 1U);  // the second query is "no object"
  EXPECT_EQ(boxes[0].label, "0");
  EXPECT_NEAR(boxes[0].confidence, std::exp(4.0) / (std::exp(4.0) + 2), 1e-6);
  EXPECT_NEAR(boxes[0].box.x, 48, 1e-4);
  EXPECT_NEAR(boxes[0].box.y, 24, 1e-4);
  EXPECT_NEAR(boxes[0].box.w, 32, 1e-4);
  EXPECT_NEAR(boxes[0].box.h, 48, 1e-4);
}

TEST(OnnxDetector, UnsupportedOperatorIsNamedWithTheWayOut) {
  try {
    make_detector("onnx:" + kOnnx + "gridsample.onnx", {});
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("operator 'GridSample'"), std::string::npos) << m;
    EXPECT_NE(m.find("PaddleDetection"), std::string::npos) << m;
    EXPECT_NE(m.find("detect-eval"), std::string::npos) << m;
  }
  EXPECT_THROW(make_detector("onnx:/no/such.onnx", {}), InputError);
  EXPECT_THROW(make_detector("yolo9000", {}), UsageError);
}

TEST(BuiltinDetectors, AUniformImageHasNobodyInIt) {
  const cv::Mat img(240, 160, CV_8UC3, cv::Scalar(128, 128, 128));
  for (const char* name : {"hog", "haar-fullbody"}) {
    const auto d = make_detector(name, {});
    EXPECT_TRUE(d->detect(img).empty()) << name;
    EXPECT_FALSE(d->score_meaning().empty());
  }
}

// An image smaller than HOG's 64 x 128 window (a 128 x 96 thumbnail) has no window to test; OpenCV 4.6's
// detectMultiScale crashed on it (segmentation fault in sarbench detect).
TEST(BuiltinDetectors, ImagesSmallerThanTheWindowHaveNobodyInThem) {
  cv::Mat img(96, 128, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::rectangle(img, cv::Rect(40, 10, 30, 80), cv::Scalar(255, 255, 255), cv::FILLED);
  for (const cv::Size size : {cv::Size(128, 96), cv::Size(63, 200), cv::Size(1, 1)}) {
    cv::Mat small;
    cv::resize(img, small, size);
    for (const char* name : {"hog", "haar-fullbody"})
      EXPECT_TRUE(make_detector(name, {})->detect(small).empty()) << name << " " << size;
  }
  // Upscaled to 256 x 192 the window fits and the detector runs.
  DetectorOptions o;
  o.hog_upscale = 2;
  EXPECT_NO_THROW(make_detector("hog", o)->detect(img));
}

// The strongest box each baseline finds on coco128 (OpenCV 4.6, default options), as `sarbench detect`
// wrote them into results/detection/.
TEST(BuiltinDetectors, FindThePeopleTheyFoundOnCoco128) {
  SARBENCH_REQUIRE_DATA(data);
  const std::string dir = data + "/detection/coco128/images/train2017/";
  const struct {
    const char* detector;
    const char* image;
    Box box;
  } cases[] = {{"hog", "000000000532.jpg", {106, 232, 81, 161}},
               {"haar-fullbody", "000000000486.jpg", {148, 20, 36, 71}}};
  for (const auto& c : cases) {
    const cv::Mat img = cv::imread(dir + c.image, cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << c.image;
    const auto boxes = make_detector(c.detector, {})->detect(img);
    ASSERT_FALSE(boxes.empty()) << c.detector;
    EXPECT_EQ(boxes[0].label, "person");
    EXPECT_NEAR(boxes[0].box.x, c.box.x, 1.0) << c.detector;
    EXPECT_NEAR(boxes[0].box.y, c.box.y, 1.0) << c.detector;
    EXPECT_NEAR(boxes[0].box.w, c.box.w, 1.0) << c.detector;
    EXPECT_NEAR(boxes[0].box.h, c.box.h, 1.0) << c.detector;
  }
}

}  // namespace
}  // namespace sarbench::datasets
