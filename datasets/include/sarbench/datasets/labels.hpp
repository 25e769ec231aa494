#pragma once
// Every label format in one form. Ground truth of any format (COCO json, Pascal VOC XML, YOLO txt, plain
// `class left top width height` txt) becomes a CocoGroundTruth: images with file names and sizes,
// categories, annotations with continuous pixel boxes. Predictions of any format become Detections joined
// to it. Every metric runs on that form, and `dataset convert` writes it back in any format.
//
// Box conventions (docs/detection.md): COCO [x, y, w, h] as is; VOC <bndbox> as x = xmin, w = xmax - xmin
// (as Ultralytics converts VOC; VOC's own +1 inclusive-pixel IoU is applied by the VOC metric, not
// stored); YOLO normalised centre and size times the image size (continuous, or rounded to integer pixel
// corners for the VOC metrics). Writing rounds VOC corners to integers and YOLO values to 6 decimals, so
// VOC -> YOLO -> VOC and VOC -> COCO -> VOC give the same files.

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "sarbench/datasets/coco.hpp"
#include "sarbench/datasets/voc.hpp"

namespace sarbench::datasets {

/// Where labels or predictions come from.
struct LabelSource {
  std::string path;             ///< a COCO json file, or a folder of label files
  std::string format = "auto";  ///< see label_formats() / prediction_formats()
  /// Images folder: YOLO image sizes, and the image list (images without a label file have no objects).
  /// YOLO: default the labels folder with its last "labels" component replaced by "images".
  std::string images;
  /// Class names: a file with one per line, or a YOLO data.yaml. YOLO default: classes.txt in the labels
  /// folder, else data.yaml one or two folders up (Ultralytics' layout).
  std::string names;
  bool integer_pixels = false;  ///< YOLO: round boxes to integer pixel corners (the VOC metrics)
  /// YOLO: a size list, lines `stem width height`, for images that are not at hand; default
  /// image_sizes.txt in the labels folder (what write_label_set writes) if it is there.
  std::string sizes;
  /// txt: the four numbers are left top width height (xywh), left top right bottom (xyxy) or centre and
  /// size (cxcywh); `relative` divides them by the image size (then the sizes must be known).
  std::string txt_boxes = "xywh";
  bool relative = false;
};

/// Reads a size list (`stem width height` per line; '#' comments). Throws InputError naming the line.
std::map<std::string, std::pair<int, int>> load_size_list(const std::string& path);

/// Ground-truth formats: coco, voc-xml, yolo, txt ("auto" picks by extension and folder contents).
const std::vector<std::string>& label_formats();
/// The prediction format "auto" stands for: coco for a .json file, else txt.
std::string resolve_prediction_format(const LabelSource& src);
/// Prediction formats: coco (results json), txt (`class confidence left top width height`), yolo
/// (`class_id confidence cx cy w h`), ultralytics (`class_id cx cy w h confidence`).
const std::vector<std::string>& prediction_formats();

/// "auto" resolved: a .json file is coco; a folder with .xml files voc-xml; a folder with a names file
/// (given, classes.txt or data.yaml) yolo; otherwise txt.
std::string resolve_label_format(const LabelSource& src);

struct LabelSet {
  CocoGroundTruth gt;
  std::string format;  ///< resolved
  /// Folder formats: images in the images folder without a label file (kept: they have no objects).
  std::int64_t images_without_labels = 0;
  /// Folder formats with an images folder: label files whose image is not there (kept; counted).
  std::int64_t labels_without_image = 0;
  std::vector<std::string> names;  ///< the names file used (YOLO), else empty
  std::string images_dir;          ///< the images folder used (given, or YOLO's default), may be empty
};

/// Images are numbered 1..N in file-stem order for folder formats; categories take their index in the
/// names file (0-based, as YOLO class ids) when there is one, else 1..K in label order. Throws InputError
/// naming the file, line or field.
LabelSet load_label_set(const LabelSource& src);

/// Predictions joined to `gt`: folder formats by file stem and class name (YOLO class ids through the
/// names, else as category ids); every prediction for an unknown image or class is counted in `report`.
/// Detection ids run 1.. in reading order (files in stem order).
std::vector<Detection> load_predictions(const LabelSource& src, const CocoGroundTruth& gt,
                                        ResultsReport& report);

/// Keeps only the categories named in `classes` (names, or ids as decimal numbers): the other categories,
/// their annotations and the detections of them are removed. Returns the number of detections removed.
/// Throws UsageError naming a class that is not a category.
std::int64_t restrict_classes(CocoGroundTruth& gt, std::vector<Detection>& dets,
                              const std::vector<std::string>& classes);

/// The image files (.jpg, .jpeg, .png, .bmp in any case) of `dir`, sorted by path. Throws InputError when
/// `dir` is not a folder.
std::vector<std::string> list_images(const std::string& dir);

/// The file of image `image_id` in `dir`: its file name there, else any image with its stem; "" if none.
std::string image_file(const CocoGroundTruth& gt, std::int64_t image_id, const std::string& dir);

/// The file stem of an image (its file_name's stem, else its id).
std::string image_stem(const CocoGroundTruth& gt, std::int64_t image_id);

/// The VOC metric's inputs: boxes with file stems and category names (detections with their scores).
std::vector<LabeledBox> to_labeled_boxes(const CocoGroundTruth& gt);
std::vector<LabeledBox> to_labeled_boxes(const CocoGroundTruth& gt, const std::vector<Detection>& dets);

struct WriteReport {
  std::int64_t images = 0, boxes = 0;
  std::int64_t dropped_crowd = 0;  ///< VOC and YOLO have no crowd regions: such annotations are left out
  std::int64_t lost_difficult_flags = 0;  ///< YOLO has no difficult flag: the boxes are kept without it
};

/// Writes `gt` as `format` (coco: a json file; voc-xml and yolo: a folder, one file per image, empty
/// images included, YOLO with classes.txt in category id order). Atomic: a folder is written beside and
/// renamed; an existing non-empty folder is refused. YOLO needs every image size, and writes them to
/// image_sizes.txt beside classes.txt so that the folder converts back without the images.
WriteReport write_label_set(const CocoGroundTruth& gt, const std::string& format, const std::string& out);

/// Detections as a COCO results list, with `file_name` and `category_name` keys so that detect-eval can
/// join them to any ground truth by name.
void write_coco_results(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                        const std::string& path);

}  // namespace sarbench::datasets
