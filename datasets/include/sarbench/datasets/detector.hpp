#pragma once
// Built-in detectors (OpenCV 4.6): the Dalal-Triggs HOG people detector and the Haar full-body cascade as
// weight-free baselines, and ONNX models through OpenCV's dnn module with YOLOv5-, YOLOv8- and DETR-style
// output decoders.

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sarbench/datasets/coco.hpp"
#include "sarbench/datasets/voc.hpp"

namespace sarbench::datasets {

struct DetectorOptions {
  double confidence = 0.25;  ///< detections below it are dropped (ONNX; HOG and Haar keep all they find)
  double nms_iou = 0.45;     ///< YOLO decoders: class-wise NMS (DETR heads have none)
  int input_width = 640, input_height = 640;  ///< ONNX network input
  std::string decoder =
      "auto";  ///< yolov5, yolov8, detr; auto: two outputs detr, [1, 4+C, N] yolov8, else yolov5
  std::string detr_scores =
      "auto";  ///< softmax (DETR: last column = no object), sigmoid (RT-DETR); auto by column count
  bool imagenet_normalise = false;  ///< subtract ImageNet mean / divide by std after scaling to [0, 1]
  int max_detections = 300;
  std::vector<std::string> class_names;  ///< ONNX class names by index; else the index is the label
  // HOG (cv::HOGDescriptor::detectMultiScale) and Haar (cv::CascadeClassifier::detectMultiScale).
  double hog_hit_threshold = 0.0, hog_scale = 1.05;
  double hog_upscale = 1.0;  ///< HOG: enlarge the image first (its 64 x 128 window misses smaller people)
  int hog_group_threshold = 2;
  double haar_scale = 1.1;
  int haar_min_neighbors = 3;
  std::string haar_cascade;  ///< cascade file; default haarcascade_fullbody.xml of opencv-data
};

class Detector {
 public:
  virtual ~Detector() = default;
  /// Boxes in the image's pixels, highest confidence first; `image` is empty (the caller knows it).
  virtual std::vector<LabeledBox> detect(const cv::Mat& bgr) = 0;
  virtual std::string name() const = 0;
  /// What the confidence means for this detector (an SVM margin, a level weight, a probability).
  virtual std::string score_meaning() const = 0;
};

/// `hog`, `haar-fullbody` or `onnx:MODEL`. Throws InputError for an unreadable model; for an operator
/// OpenCV 4.6 cannot import (RT-DETR exports) the message names it and says to evaluate exported
/// predictions instead.
std::unique_ptr<Detector> make_detector(const std::string& spec, const DetectorOptions& o);

/// The detector names make_detector accepts, for --help.
std::string detector_help();

/// What `detect_images` found and how long it took per image.
struct DetectionRun {
  std::vector<Detection> detections;  ///< ids from 1 in image then detector order
  std::vector<double> latency_s;      ///< per image: the detector alone
  std::vector<double> with_decode_s;  ///< per image: reading and decoding the file too
  double wall_s = 0;
};

/// Runs `detector` on every image of `set` (files found through image_file(set, id, images_dir)), in id
/// order. Records each image's size in `set`, and gives each new label a category of `set`: its index in
/// `class_names`, else a numeric label's value, else COCO's person id 1 for "person", else the next id
/// (moved up past ids in use). InputError for an image that cannot be read.
DetectionRun detect_images(Detector& detector, CocoGroundTruth& set, const std::string& images_dir,
                           const std::vector<std::string>& class_names);

}  // namespace sarbench::datasets
