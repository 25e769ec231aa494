#include "sarbench/datasets/yolo.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sarbench/core/error.hpp"
#include "tests/test_support.hpp"

namespace sarbench::datasets {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sarbench_yolo_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_bytes(const fs::path& p, const std::vector<unsigned char>& b) {
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

TEST(ImageSize, PngAndJpegHeaders) {
  const fs::path d = temp_dir("size");
  // PNG: signature, then the IHDR chunk (length, "IHDR", width 640, height 480).
  write_bytes(d / "a.png", {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0,    0, 0, 13, 'I', 'H', 'D',
                            'R',  0,   0,   2,   0x80, 0,    0,    1,    0xE0, 8, 2, 0,  0,   0});
  EXPECT_EQ(image_size((d / "a.png").string()), std::make_pair(640, 480));
  // JPEG: SOI, an APP0 segment to skip, then SOF0 (precision 8, height 375, width 500).
  write_bytes(d / "b.jpg", {0xFF, 0xD8, 0xFF, 0xE0, 0,    4,    'J', 'F', 0xFF, 0xC0, 0,
                            11,   8,    0x01, 0x77, 0x01, 0xF4, 3,   1,   0x22, 0});
  EXPECT_EQ(image_size((d / "b.jpg").string()), std::make_pair(500, 375));
  write_bytes(d / "c.gif", {'G', 'I', 'F', '8', '9', 'a'});
  EXPECT_THROW(image_size((d / "c.gif").string()), InputError);
  fs::remove_all(d);
}

TEST(DataYaml, NamesAsListOrMapAndBadRootsAreInputErrors) {
  const fs::path d = temp_dir("yaml");
  const auto names = [&](const std::string& text) {
    std::ofstream(d / "data.yaml") << text;
    return load_data_yaml_names((d / "data.yaml").string());
  };
  EXPECT_EQ(names("names: [person, car]\n"), (std::vector<std::string>{"person", "car"}));
  EXPECT_EQ(names("names:\n  1: car\n  0: person\n"), (std::vector<std::string>{"person", "car"}));
  // A scalar root once escaped as yaml-cpp's BadSubscript ("internal").
  EXPECT_THROW(names("just a string\n"), InputError);
  EXPECT_THROW(names("- a\n- b\n"), InputError);
  EXPECT_THROW(names("names:\n  0: a\n  2: b\n"), InputError);
  EXPECT_THROW(names("names:\n  x: a\n"), InputError);
  EXPECT_THROW(names("names: [a, [b, c]]\n"), InputError);
}

TEST(YoloLabels, NormalisedBoxesBecomeIntegerPixelCorners) {
  const fs::path d = temp_dir("labels");
  fs::create_directories(d / "labels");
  fs::create_directories(d / "images");
  write_bytes(d / "images" / "img.png",
              {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0,   0, 0, 13, 'I', 'H', 'D',
               'R',  0,   0,   0,   200,  0,    0,    0,    100, 8, 2, 0,  0,   0});
  std::ofstream(d / "labels" / "img.txt") << "1 0.5 0.5 0.2 0.4\n\n";
  const std::vector<std::string> names = {"cat", "person"};
  const auto boxes = load_yolo_boxes((d / "labels").string(), (d / "images").string(), names, false);
  ASSERT_EQ(boxes.size(), 1U);
  EXPECT_EQ(boxes[0].label, "person");
  EXPECT_EQ(boxes[0].image, "img");
  EXPECT_DOUBLE_EQ(boxes[0].box.x, 80);
  EXPECT_DOUBLE_EQ(boxes[0].box.y, 30);
  EXPECT_DOUBLE_EQ(boxes[0].box.w, 40);
  EXPECT_DOUBLE_EQ(boxes[0].box.h, 40);
  std::ofstream(d / "labels" / "img.txt") << "5 0.5 0.5 0.2 0.4\n";
  try {
    load_yolo_boxes((d / "labels").string(), (d / "images").string(), names, false);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("img.txt:1"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("class id 5"), std::string::npos);
  }
  std::ofstream(d / "labels" / "img.txt") << "1 0.5 0.5 1.2 0.4\n";
  EXPECT_THROW(load_yolo_boxes((d / "labels").string(), (d / "images").string(), names, false), InputError);
  std::ofstream(d / "labels" / "other.txt") << "1 0.5 0.5 0.2 0.4\n";
  std::ofstream(d / "labels" / "img.txt") << "1 0.5 0.5 0.2 0.4\n";
  EXPECT_THROW(load_yolo_boxes((d / "labels").string(), (d / "images").string(), names, false),
               InputError);  // no image
  fs::remove_all(d);
}

TEST(YoloLabels, VocToyYoloDetectionsGiveTheExpectedAp) {
  SARBENCH_REQUIRE_DATA(data);
  const std::string dir = data + "/detection/voc-toy/";
  const auto names = load_names(dir + "voc.names");
  const auto gt = load_voc_xml(dir + "gts_vocpascal_format");
  const auto dets = load_yolo_boxes(dir + "dets_classid_rel_xcycwh", dir + "images", names, true);
  EXPECT_NEAR(evaluate_voc(gt, dets, 0.5, true).map, 0.886364, 5e-7);
  EXPECT_NEAR(evaluate_voc(gt, dets, 0.5, false).map, 0.895833, 5e-7);
  EXPECT_NEAR(evaluate_voc(gt, dets, 0.75, true).map, 0.492424, 5e-7);
  EXPECT_NEAR(evaluate_voc(gt, dets, 0.75, false).map, 0.509722, 5e-7);
}

}  // namespace
}  // namespace sarbench::datasets
