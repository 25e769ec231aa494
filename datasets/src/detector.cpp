#include "sarbench/datasets/detector.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"
#include "sarbench/datasets/labels.hpp"

namespace sarbench::datasets {
namespace {

namespace fs = std::filesystem;

void sort_by_confidence(std::vector<LabeledBox>& v) {
  std::stable_sort(v.begin(), v.end(), [](const LabeledBox& a, const LabeledBox& b) {
    if (a.confidence != b.confidence) return a.confidence > b.confidence;
    if (a.box.x != b.box.x) return a.box.x < b.box.x;
    return a.box.y < b.box.y;
  });
}

// OpenCV's rectangles and scores as person boxes in the original image (`scale`: the image was enlarged).
std::vector<LabeledBox> person_boxes(const std::vector<cv::Rect>& found, const std::vector<double>& scores,
                                     cv::Size image, double scale) {
  std::vector<LabeledBox> out;
  for (std::size_t i = 0; i < found.size(); ++i) {
    const cv::Rect r = found[i] & cv::Rect(0, 0, image.width, image.height);
    LabeledBox b;
    b.label = "person";
    b.box = Box{r.x / scale, r.y / scale, r.width / scale, r.height / scale};
    b.confidence = i < scores.size() ? scores[i] : 0.0;
    out.push_back(b);
  }
  sort_by_confidence(out);
  return out;
}

class HogDetector final : public Detector {
 public:
  explicit HogDetector(const DetectorOptions& o) : o_(o) {
    hog_.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
  }
  std::vector<LabeledBox> detect(const cv::Mat& bgr) override {
    std::vector<cv::Rect> found;
    std::vector<double> weights;
    cv::Mat img = bgr;
    const double up = o_.hog_upscale;
    if (up != 1.0) cv::resize(bgr, img, cv::Size(), up, up, cv::INTER_LINEAR);
    // No window fits an image smaller than the 64 x 128 window (and OpenCV 4.6's detectMultiScale reads
    // out of bounds on one: a segmentation fault).
    if (img.cols < hog_.winSize.width || img.rows < hog_.winSize.height) return {};
    hog_.detectMultiScale(img, found, weights, o_.hog_hit_threshold, cv::Size(8, 8), cv::Size(), o_.hog_scale,
                          o_.hog_group_threshold);
    return person_boxes(found, weights, img.size(), up);
  }
  std::string name() const override { return "hog"; }
  std::string score_meaning() const override {
    return "HOG + linear SVM margin (cv::HOGDescriptor default people detector; not a probability)";
  }

 private:
  DetectorOptions o_;
  cv::HOGDescriptor hog_;
};

/// OpenCV's own log is silent while it lives: a failed load is reported once, by sarbench, as an InputError.
class QuietOpenCv {
 public:
  QuietOpenCv() : level_(cv::utils::logging::getLogLevel()) {
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  }
  ~QuietOpenCv() { cv::utils::logging::setLogLevel(level_); }
  QuietOpenCv(const QuietOpenCv&) = delete;
  QuietOpenCv& operator=(const QuietOpenCv&) = delete;

 private:
  cv::utils::logging::LogLevel level_;
};

std::string default_cascade() {
  for (const char* dir : {"/usr/share/opencv4/haarcascades", "/usr/share/opencv/haarcascades",
                          "/usr/local/share/opencv4/haarcascades"}) {
    const fs::path p = fs::path(dir) / "haarcascade_fullbody.xml";
    if (fs::exists(p)) return p.string();
  }
  return {};
}

class HaarDetector final : public Detector {
 public:
  explicit HaarDetector(const DetectorOptions& o) : o_(o) {
    const std::string file = o.haar_cascade.empty() ? default_cascade() : o.haar_cascade;
    if (file.empty())
      throw InputError("haarcascade_fullbody.xml", "not found: install opencv-data or give --cascade FILE");
    require_regular_file(file, "Haar cascade file");
    bool loaded = false;
    try {
      const QuietOpenCv quiet;
      loaded = cascade_.load(file);
    } catch (const cv::Exception& e) {
      throw InputError(file, "cannot load the Haar cascade: " + e.err);
    }
    if (!loaded) throw InputError(file, "cannot load the Haar cascade (expected an OpenCV cascade XML file)");
  }
  std::vector<LabeledBox> detect(const cv::Mat& bgr) override {
    cv::Mat gray;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    cv::equalizeHist(gray, gray);
    std::vector<cv::Rect> found;
    std::vector<int> levels;
    std::vector<double> weights;
    cascade_.detectMultiScale(gray, found, levels, weights, o_.haar_scale, o_.haar_min_neighbors, 0,
                              cv::Size(), cv::Size(), true);
    return person_boxes(found, weights, gray.size(), 1.0);
  }
  std::string name() const override { return "haar-fullbody"; }
  std::string score_meaning() const override {
    return "Haar cascade level weight of the last stage (outputRejectLevels; not a probability)";
  }

 private:
  DetectorOptions o_;
  cv::CascadeClassifier cascade_;
};

// The operator named in OpenCV's import error: "Node [GridSample@ai.onnx]:(...) parse error".
std::string operator_in(const std::string& message) {
  const auto a = message.find("Node [");
  if (a == std::string::npos) return {};
  const auto b = message.find_first_of("@]", a + 6);
  return b == std::string::npos ? std::string{} : message.substr(a + 6, b - a - 6);
}

class OnnxDetector final : public Detector {
 public:
  OnnxDetector(const std::string& model, const DetectorOptions& o) : o_(o), model_(model) {
    if (!fs::exists(model)) throw InputError(model, "no such ONNX model file");
    try {
      const QuietOpenCv quiet;
      net_ = cv::dnn::readNetFromONNX(model);
    } catch (const cv::Exception& e) {
      const std::string op = operator_in(e.what());
      if (!op.empty())
        throw InputError(model,
                         "OpenCV " CV_VERSION " dnn cannot import operator '" + op +
                             "' (RT-DETR exports need GridSample, TopK, GatherElements and others it lacks): "
                             "export predictions with PaddleDetection (tools/infer.py or eval.py, bbox.json) "
                             "and evaluate them with `sarbench detect-eval --pred bbox.json`");
      throw InputError(model, std::string("OpenCV dnn cannot import this ONNX model: ") + e.err);
    }
    outputs_ = net_.getUnconnectedOutLayersNames();
    detr_ = o.decoder == "detr" || (o.decoder == "auto" && outputs_.size() >= 2);
  }

  std::vector<LabeledBox> detect(const cv::Mat& bgr) override {
    const int W = o_.input_width, H = o_.input_height;
    std::vector<cv::Mat> outs;
    const bool detr = detr_;
    // YOLO: letterbox (aspect kept, grey padding, centred); DETR: a plain resize.
    double scale_x = static_cast<double>(W) / bgr.cols, scale_y = static_cast<double>(H) / bgr.rows;
    double pad_x = 0, pad_y = 0;
    cv::Mat input;
    if (detr) {
      cv::resize(bgr, input, cv::Size(W, H));
    } else {
      const double s = std::min(scale_x, scale_y);
      scale_x = scale_y = s;
      const int w = static_cast<int>(std::round(bgr.cols * s)),
                h = static_cast<int>(std::round(bgr.rows * s));
      cv::Mat resized;
      cv::resize(bgr, resized, cv::Size(w, h));
      pad_x = (W - w) / 2.0;
      pad_y = (H - h) / 2.0;
      const int top = static_cast<int>(std::round(pad_y - 0.1)),
                left = static_cast<int>(std::round(pad_x - 0.1));
      cv::copyMakeBorder(resized, input, top, H - h - top, left, W - w - left, cv::BORDER_CONSTANT,
                         cv::Scalar(114, 114, 114));
      pad_x = left;
      pad_y = top;
    }
    cv::Mat blob = cv::dnn::blobFromImage(input, 1.0 / 255.0, cv::Size(W, H), cv::Scalar(), true, false);
    if (o_.imagenet_normalise) {
      const float mean[3] = {0.485f, 0.456f, 0.406f}, sd[3] = {0.229f, 0.224f, 0.225f};
      for (int c = 0; c < 3; ++c) {
        cv::Mat plane(H, W, CV_32F, blob.ptr<float>(0, c));
        plane = (plane - mean[c]) / sd[c];
      }
    }
    net_.setInput(blob);
    net_.forward(outs, outputs_);
    const bool v8 = o_.decoder == "yolov8" ||
                    (o_.decoder == "auto" && outs[0].dims == 3 && outs[0].size[1] < outs[0].size[2]);
    std::vector<LabeledBox> out = detr ? decode_detr(outs, W, H) : decode_yolo(outs[0], v8);
    // Back to the image's pixels.
    for (LabeledBox& b : out) {
      double x1 = (b.box.x - pad_x) / scale_x, y1 = (b.box.y - pad_y) / scale_y;
      double x2 = (b.box.x + b.box.w - pad_x) / scale_x, y2 = (b.box.y + b.box.h - pad_y) / scale_y;
      x1 = std::clamp(x1, 0.0, static_cast<double>(bgr.cols));
      x2 = std::clamp(x2, 0.0, static_cast<double>(bgr.cols));
      y1 = std::clamp(y1, 0.0, static_cast<double>(bgr.rows));
      y2 = std::clamp(y2, 0.0, static_cast<double>(bgr.rows));
      b.box = Box{x1, y1, x2 - x1, y2 - y1};
    }
    sort_by_confidence(out);
    if (static_cast<int>(out.size()) > o_.max_detections)
      out.resize(static_cast<std::size_t>(o_.max_detections));
    return out;
  }
  std::string name() const override { return "onnx:" + model_; }
  std::string score_meaning() const override {
    return "class probability (YOLO: objectness x class score; DETR: softmax or sigmoid class score)";
  }

 private:
  std::string label_of(int c) const {
    return c >= 0 && static_cast<std::size_t>(c) < o_.class_names.size()
               ? o_.class_names[static_cast<std::size_t>(c)]
               : std::to_string(c);
  }

  // Rows [cx, cy, w, h, (objectness,) class scores...] in input pixels; class-wise NMS.
  std::vector<LabeledBox> decode_yolo(const cv::Mat& raw, bool v8) const {
    if (raw.dims != 3)
      throw InputError(model_, "expected a [1, N, 5 + C] (YOLOv5) or [1, 4 + C, N] (YOLOv8) output");
    cv::Mat m(raw.size[1], raw.size[2], CV_32F, const_cast<float*>(raw.ptr<float>()));
    if (v8) m = m.t();
    const int cols = m.cols, first_class = v8 ? 4 : 5;
    if (cols <= first_class) throw InputError(model_, "the output has no class columns");
    std::map<int, std::vector<cv::Rect2d>> boxes;
    std::map<int, std::vector<float>> scores;
    for (int r = 0; r < m.rows; ++r) {
      const float* p = m.ptr<float>(r);
      const float obj = v8 ? 1.0f : p[4];
      int best = first_class;
      for (int c = first_class + 1; c < cols; ++c)
        if (p[c] > p[best]) best = c;
      const float score = obj * p[best];
      if (score < o_.confidence) continue;
      boxes[best - first_class].emplace_back(p[0] - p[2] / 2, p[1] - p[3] / 2, p[2], p[3]);
      scores[best - first_class].push_back(score);
    }
    std::vector<LabeledBox> out;
    for (auto& [c, bs] : boxes) {
      std::vector<int> keep;
      cv::dnn::NMSBoxes(bs, scores[c], static_cast<float>(o_.confidence), static_cast<float>(o_.nms_iou),
                        keep);
      for (const int k : keep) {
        LabeledBox b;
        b.label = label_of(c);
        b.box = Box{bs[static_cast<std::size_t>(k)].x, bs[static_cast<std::size_t>(k)].y,
                    bs[static_cast<std::size_t>(k)].width, bs[static_cast<std::size_t>(k)].height};
        b.confidence = scores[c][static_cast<std::size_t>(k)];
        out.push_back(b);
      }
    }
    return out;
  }

  // DETR: logits [1, Q, C (+1)] and boxes [1, Q, 4] (cx, cy, w, h normalised), or one [1, Q, 4 + C]
  // output with sigmoid scores (Ultralytics' RT-DETR export); no NMS.
  std::vector<LabeledBox> decode_detr(const std::vector<cv::Mat>& outs, int W, int H) const {
    const cv::Mat* boxes = nullptr;
    const cv::Mat* logits = nullptr;
    for (const cv::Mat& o : outs) {
      if (o.dims != 3) throw InputError(model_, "DETR outputs must be [1, Q, K]");
      (o.size[2] == 4 && !boxes ? boxes : logits) = &o;
    }
    const int Q = (boxes ? *boxes : *logits).size[1];
    const bool joined = boxes == nullptr || logits == nullptr;
    const cv::Mat& sc = joined ? outs[0] : *logits;
    const int C = joined ? sc.size[2] - 4 : sc.size[2];
    const bool softmax = o_.detr_scores == "softmax" || (o_.detr_scores == "auto" && !joined);
    std::vector<LabeledBox> out;
    for (int q = 0; q < Q; ++q) {
      const float* s = joined ? sc.ptr<float>(0, q) + 4 : sc.ptr<float>(0, q);
      const float* b = joined ? sc.ptr<float>(0, q) : boxes->ptr<float>(0, q);
      std::vector<double> p(static_cast<std::size_t>(C));
      if (softmax) {
        const double mx = *std::max_element(s, s + C);
        double sum = 0;
        for (int c = 0; c < C; ++c) sum += p[static_cast<std::size_t>(c)] = std::exp(s[c] - mx);
        for (double& v : p) v /= sum;
      } else {
        for (int c = 0; c < C; ++c) p[static_cast<std::size_t>(c)] = 1.0 / (1.0 + std::exp(-s[c]));
      }
      const int classes = softmax ? C - 1 : C;  // softmax: the last column is "no object"
      const int best = static_cast<int>(std::max_element(p.begin(), p.begin() + classes) - p.begin());
      const double score = p[static_cast<std::size_t>(best)];
      if (score < o_.confidence) continue;
      LabeledBox l;
      l.label = label_of(best);
      l.confidence = score;
      l.box = Box{(b[0] - b[2] / 2) * W, (b[1] - b[3] / 2) * H, b[2] * W, b[3] * H};
      out.push_back(l);
    }
    return out;
  }

  DetectorOptions o_;
  std::string model_;
  cv::dnn::Net net_;
  std::vector<std::string> outputs_;
  bool detr_ = false;
};

}  // namespace

std::string detector_help() {
  return "hog (OpenCV's HOG people detector), haar-fullbody (the Haar full-body cascade of opencv-data), "
         "onnx:MODEL (an ONNX model through OpenCV dnn; --decoder yolov5|yolov8|detr)";
}

std::unique_ptr<Detector> make_detector(const std::string& spec, const DetectorOptions& o) {
  if (spec == "hog") return std::make_unique<HogDetector>(o);
  if (spec == "haar-fullbody" || spec == "haar") return std::make_unique<HaarDetector>(o);
  if (spec.rfind("onnx:", 0) == 0) return std::make_unique<OnnxDetector>(spec.substr(5), o);
  throw UsageError("--detector", "'" + spec + "' is not a detector; available: " + detector_help());
}

namespace {

// The category of a label not seen before (see detect_images).
std::int64_t new_category(CocoGroundTruth& set, const std::string& label, std::size_t known,
                          const std::vector<std::string>& class_names) {
  std::int64_t cid = label == "person" ? 1 : static_cast<std::int64_t>(known) + 1;
  if (!label.empty() && label.find_first_not_of("0123456789") == std::string::npos) cid = std::stoll(label);
  for (std::size_t k = 0; k < class_names.size(); ++k)
    if (class_names[k] == label) cid = static_cast<std::int64_t>(k);
  while (set.category_names.count(cid)) ++cid;
  set.category_names[cid] = label;
  set.category_ids.push_back(cid);
  return cid;
}

}  // namespace

DetectionRun detect_images(Detector& detector, CocoGroundTruth& set, const std::string& images_dir,
                           const std::vector<std::string>& class_names) {
  using Clock = std::chrono::steady_clock;
  DetectionRun run;
  std::map<std::string, std::int64_t> category_of;
  for (const auto& [id, name] : set.category_names) category_of.emplace(name, id);
  const auto t_all = Clock::now();
  for (const std::int64_t id : set.image_ids) {
    const std::string name = set.image_files.count(id) ? set.image_files.at(id) : std::to_string(id);
    const std::string file = image_file(set, id, images_dir);
    const auto t0 = Clock::now();
    const cv::Mat img = cv::imread(file, cv::IMREAD_COLOR);
    if (img.empty()) throw InputError(file.empty() ? images_dir + "/" + name : file, "cannot read the image");
    set.image_sizes[id] = {img.cols, img.rows};
    const auto t1 = Clock::now();
    const std::vector<LabeledBox> boxes = detector.detect(img);
    const auto t2 = Clock::now();
    run.latency_s.push_back(std::chrono::duration<double>(t2 - t1).count());
    run.with_decode_s.push_back(std::chrono::duration<double>(t2 - t0).count());
    for (const auto& b : boxes) {
      auto c = category_of.find(b.label);
      if (c == category_of.end())
        c = category_of.emplace(b.label, new_category(set, b.label, category_of.size(), class_names)).first;
      Detection d;
      d.id = static_cast<std::int64_t>(run.detections.size()) + 1;
      d.image_id = id;
      d.category_id = c->second;
      d.bbox = b.box;
      d.score = b.confidence;
      d.area = b.box.w * b.box.h;
      run.detections.push_back(d);
    }
  }
  std::sort(set.category_ids.begin(), set.category_ids.end());
  set.category_ids.erase(std::unique(set.category_ids.begin(), set.category_ids.end()),
                         set.category_ids.end());
  run.wall_s = std::chrono::duration<double>(Clock::now() - t_all).count();
  return run;
}

}  // namespace sarbench::datasets
