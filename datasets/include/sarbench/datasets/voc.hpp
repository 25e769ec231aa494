#pragma once
// Pascal VOC AP (VOC devkit rules; detection-eval-reference.md section 2) and the plain text box formats:
// ground truth `class left top width height`, predictions `class confidence left top width height`, in
// absolute pixels, one file per image (matched by file stem).

#include <map>
#include <string>
#include <vector>

#include "sarbench/datasets/coco.hpp"

namespace sarbench::datasets {

struct LabeledBox {
  std::string image;  ///< file stem
  std::string label;
  Box box;
  double confidence = 1.0;
  bool difficult = false;
};

/// Reads every *.txt in `dir`: 5 columns (ground truth) or 6 (with confidence). Throws InputError naming the
/// file and line for malformed lines, negative sizes or non-finite numbers.
std::vector<LabeledBox> load_txt_boxes(const std::string& dir, bool with_confidence);

/// Reads every *.xml in `dir`: Pascal VOC / LabelImg annotations (<object> with <name>, <difficult> and
/// <bndbox> xmin ymin xmax ymax in pixels; the box is stored as left = xmin, width = xmax - xmin, so the +1
/// IoU convention covers pixels xmin..xmax). The image is the file stem. Throws InputError naming the file
/// and the element for malformed XML, missing fields or xmax < xmin.
struct VocImageInfo {
  std::string stem, file_name;  ///< the XML's stem and its <filename> (may be empty)
  int width = 0, height = 0;    ///< <size>, 0 where absent
};
std::vector<LabeledBox> load_voc_xml(const std::string& dir, std::vector<VocImageInfo>* images = nullptr);

/// True if `dir` holds .xml files (and so Pascal VOC annotations rather than text boxes).
bool has_voc_xml(const std::string& dir);

struct VocClassResult {
  std::string label;
  int positives = 0;  ///< non-difficult ground truths
  int detections = 0;
  double ap = 0;
};

struct VocResult {
  std::vector<VocClassResult> classes;  ///< sorted by label
  double map = 0;                       ///< mean over classes that have ground truth
};

/// eleven_point: VOC2007's 11-point interpolation; otherwise the all-point area (VOC2010+).
VocResult evaluate_voc(const std::vector<LabeledBox>& gt, const std::vector<LabeledBox>& dets,
                       double iou_threshold, bool eleven_point);

/// IoU with the +1 inclusive-pixel convention (x2 = left + width).
double voc_iou(const Box& a, const Box& b);

}  // namespace sarbench::datasets
