#pragma once
// YOLO label folders: one `class_id [confidence] cx cy w h` line per box, coordinates normalised to the
// image size (detection-eval-reference.md, label formats), turned into absolute pixel boxes with the image
// sizes read from the image files' headers (JPEG and PNG; no decoding).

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

}  // namespace sarbench::datasets
