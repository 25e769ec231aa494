// sarbench detect: run a built-in detector (HOG, Haar, an ONNX model) over a folder of images and write
// COCO results that detect-eval reads; per-image latency and throughput.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "common.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/datasets/detector.hpp"
#include "sarbench/datasets/draw.hpp"
#include "sarbench/datasets/labels.hpp"
#include "sarbench/datasets/yolo.hpp"
#include "sarbench/eval/provenance.hpp"

namespace sarbench::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct DetectArgs {
  std::string detector, images, output, report, draw, gt, gt_format = "auto", names, cascade;
  datasets::DetectorOptions o;
  int input_size = 640, warmup = 1, threads = 1, limit = -1;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

void run_detect(DetectArgs a) {
  // Every output is checked before the detector runs: a bad --report must not follow a written -o.
  check_outputs({a.output, a.report}, {a.draw});
  a.o.input_width = a.o.input_height = a.input_size;
  a.o.haar_cascade = a.cascade;
  if (!a.names.empty()) {
    const std::string ext = fs::path(a.names).extension().string();
    a.o.class_names = ext == ".yaml" || ext == ".yml" ? datasets::load_data_yaml_names(a.names)
                                                      : datasets::load_names(a.names);
  }
  cv::setNumThreads(a.threads);  // OpenCV's own parallelism; results do not depend on it
  const auto detector = datasets::make_detector(a.detector, a.o);
  // The image set: the ground truth's images when given (its ids, so detect-eval joins them directly),
  // else every image of the folder, numbered 1..N in file order.
  datasets::CocoGroundTruth set;
  if (!a.gt.empty()) {
    set = datasets::load_label_set({a.gt, a.gt_format, a.images, a.names, false, ""}).gt;
  } else {
    std::int64_t id = 0;
    for (const std::string& f : datasets::list_images(a.images)) {
      set.image_ids.push_back(++id);
      set.image_files[id] = fs::path(f).filename().string();
    }
  }
  if (set.image_ids.empty()) throw InputError(a.images, "no images (.jpg, .jpeg, .png, .bmp)");
  if (a.limit >= 0 && set.image_ids.size() > static_cast<std::size_t>(a.limit))
    set.image_ids.resize(static_cast<std::size_t>(a.limit));
  datasets::DetectionRun run = datasets::detect_images(*detector, set, a.images, a.o.class_names);
  const std::vector<datasets::Detection>& dets = run.detections;
  std::vector<double>& latency = run.latency_s;
  std::vector<double>& total = run.with_decode_s;
  const std::int64_t n = static_cast<std::int64_t>(latency.size());
  const double wall = run.wall_s;
  // The first --warmup images are left out of the medians, unless nothing would be left.
  const int warm = latency.size() > static_cast<std::size_t>(a.warmup) ? a.warmup : 0;
  latency.erase(latency.begin(), latency.begin() + warm);
  total.erase(total.begin(), total.begin() + warm);
  datasets::write_coco_results(set, dets, a.output);
  const double med = median(latency);
  std::ostringstream os;
  os << " " << detector->name() << ": " << dets.size() << " detections on " << n << " images -> " << a.output
     << "\n"
     << " latency per image (detector only, median after " << warm << " warm-up): " << std::fixed
     << std::setprecision(1) << med * 1e3 << " ms; " << std::setprecision(2) << (med > 0 ? 1.0 / med : 0.0)
     << " images/s (with decoding: " << (median(total) > 0 ? 1.0 / median(total) : 0.0) << ")\n";
  if (!a.report.empty()) {
    const json r = {{"schema_version", 1},
                    {"kind", "detect"},
                    {"provenance", eval::provenance(process_argv())},
                    {"detector", detector->name()},
                    {"score", detector->score_meaning()},
                    {"images", n},
                    {"detections", dets.size()},
                    {"predictions_file", a.output},
                    {"opencv_threads", a.threads},
                    {"timing",
                     {{"warmup_images", warm},
                      {"median_latency_seconds", med},
                      {"median_latency_with_decode_seconds", median(total)},
                      {"images_per_second", med > 0 ? 1.0 / med : 0.0},
                      {"wall_seconds", wall},
                      {"latency_seconds", latency}}}};
    write_json(a.report, r);
  }
  if (!a.draw.empty()) {
    datasets::DrawOptions d;
    d.images = a.images;
    d.confidence = -std::numeric_limits<double>::infinity();
    datasets::CocoGroundTruth shown = set;
    if (a.gt.empty()) shown.annotations.clear();
    const std::int64_t k = datasets::draw_images(shown, dets, a.draw, d);
    os << " Drew " << k << " images into " << a.draw << "\n";
  }
  std::cout << os.str();
}

}  // namespace

void register_detect_command(CLI::App& app) {
  auto a = std::make_shared<DetectArgs>();
  CLI::App* cmd =
      app.add_subcommand("detect", "Run a built-in detector over images; write COCO results for detect-eval");
  cmd->add_option("--detector", a->detector, datasets::detector_help())->required();
  cmd->add_option("--images", a->images, "Folder of images (.jpg, .jpeg, .png, .bmp)")->required();
  cmd->add_option(
         "-o,--output", a->output,
         "COCO results json (with file_name and category_name, so detect-eval joins them to any labels)")
      ->required();
  cmd->add_option("--report", a->report,
                  "Also write a JSON report: detector, counts, per-image latency, images/s");
  cmd->add_option(
      "--gt", a->gt,
      "Labels of these images (any detect-eval format): their image ids are used, and --draw shows them");
  cmd->add_option("--gt-format", a->gt_format, "Format of --gt")
      ->capture_default_str()
      ->check(CLI::IsMember(datasets::label_formats()));
  cmd->add_option("--names", a->names,
                  "Class names of an ONNX model (one per line, or data.yaml); also the YOLO --gt names");
  cmd->add_option("--conf", a->o.confidence, "ONNX: minimum confidence kept")->capture_default_str();
  cmd->add_option("--nms-iou", a->o.nms_iou, "ONNX YOLO decoders: class-wise NMS IoU")->capture_default_str();
  cmd->add_option("--input-size", a->input_size, "ONNX: network input size (square)")->capture_default_str();
  cmd->add_option("--decoder", a->o.decoder, "ONNX output decoder: auto, yolov5, yolov8, detr")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "yolov5", "yolov8", "detr"}));
  cmd->add_option("--detr-scores", a->o.detr_scores,
                  "DETR class scores: auto (softmax with a no-object column for two outputs, else sigmoid), "
                  "softmax, sigmoid")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "softmax", "sigmoid"}));
  cmd->add_flag("--imagenet-normalise", a->o.imagenet_normalise,
                "ONNX: ImageNet mean/std normalisation after scaling to [0, 1]");
  cmd->add_option("--max-dets", a->o.max_detections, "Most detections kept per image")->capture_default_str();
  cmd->add_option("--hog-hit-threshold", a->o.hog_hit_threshold, "HOG: SVM margin threshold")
      ->capture_default_str();
  cmd->add_option("--hog-scale", a->o.hog_scale, "HOG: pyramid scale step")->capture_default_str();
  cmd->add_option("--hog-upscale", a->o.hog_upscale,
                  "HOG: enlarge each image by this factor first (people under 128 px tall need 2)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--cascade", a->cascade,
                  "Haar: cascade file (default haarcascade_fullbody.xml of opencv-data)");
  cmd->add_option("--warmup", a->warmup, "Images left out of the latency median")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", a->threads, "OpenCV threads (the detections do not depend on it)")
      ->capture_default_str();
  cmd->add_option("--limit", a->limit, "Only the first N images (-1: all)")->capture_default_str();
  cmd->add_option("--draw", a->draw,
                  "Write every image with its detections (and --gt labels) drawn into this folder");
  cmd->callback([a] { run_detect(*a); });
}

}  // namespace sarbench::cli
