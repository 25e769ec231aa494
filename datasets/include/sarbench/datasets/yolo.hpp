#pragma once
// YOLO label folders: one `class_id [confidence] cx cy w h` line per box, coordinates normalised to the
// image size (detection-eval-reference.md, label formats), turned into absolute pixel boxes with the image
// sizes read from the image files' headers (JPEG and PNG; no decoding).

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sarbench/datasets/voc.hpp"

namespace sarbench::datasets {

/// Width and height of a JPEG or PNG file from its header. Throws InputError for other files.
std::pair<int, int> image_size(const std::string& path);

/// Class names, one per line (voc.names, coco.names); blank lines are skipped.
std::vector<std::string> load_names(const std::string& path);

/// Boxes become integer pixel corners (x1 = round(cx W - w W / 2), x2 = round(x1 + w W), likewise in y), as
/// VOC boxes are and as review_object_detection_metrics converts YOLO boxes.
/// Reads every *.txt in `labels_dir`; each file's image is `images_dir`/<stem>.jpg, .jpeg or .png. Class
/// ids index `names`. Throws InputError naming the file and line for malformed lines, ids out of range,
/// label coordinates outside [0, 1] (beyond a 1e-6 tolerance; predictions may reach past the border),
/// negative sizes or a missing image.
std::vector<LabeledBox> load_yolo_boxes(const std::string& labels_dir, const std::string& images_dir,
                                        const std::vector<std::string>& names, bool with_confidence);

/// Column layouts of YOLO txt files.
enum class YoloColumns {
  label,              ///< class_id cx cy w h (labels)
  confidence_second,  ///< class_id confidence cx cy w h (review_object_detection_metrics)
  confidence_last,    ///< class_id cx cy w h confidence (Ultralytics' save_txt with save_conf)
};

struct YoloReadOptions {
  YoloColumns columns = YoloColumns::label;
  /// Round to integer pixel corners (what the VOC metrics assume); otherwise continuous pixel boxes.
  bool integer_pixels = true;
  /// Image size by file stem, when known without the image (COCO or VOC sizes); else the image's header.
  std::function<std::optional<std::pair<int, int>>(const std::string& stem)> size_of;
};

/// The general form: `names` empty keeps the class id as the label ("0", "1", ...).
std::vector<LabeledBox> load_yolo_boxes(const std::string& labels_dir, const std::string& images_dir,
                                        const std::vector<std::string>& names, const YoloReadOptions& o);

/// The image file for `stem` in `dir` (.jpg, .jpeg, .png, .bmp in either case), or "" if there is none.
std::string find_image(const std::string& dir, const std::string& stem);

/// Class names from a YOLO data.yaml (`names:` as a list or an {id: name} map; yaml-cpp).
std::vector<std::string> load_data_yaml_names(const std::string& path);

}  // namespace sarbench::datasets
