#include "sarbench/datasets/draw.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sarbench/core/error.hpp"
#include "sarbench/datasets/labels.hpp"

namespace sarbench::datasets {
namespace {

namespace fs = std::filesystem;

// Ultralytics' 20-colour palette (RGB), stored as BGR.
cv::Scalar class_colour(std::size_t k) {
  static const unsigned hex[] = {0xFF3838, 0xFF9D97, 0xFF701F, 0xFFB21D, 0xCFD231, 0x48F90A, 0x92CC17,
                                 0x3DDB86, 0x1A9334, 0x00D4BB, 0x2C99A8, 0x00C2FF, 0x344593, 0x6473FF,
                                 0x0018EC, 0x8438FF, 0x520085, 0xCB38FF, 0xFF95C8, 0xFF37C7};
  const unsigned c = hex[k % 20];
  return {static_cast<double>(c & 0xFF), static_cast<double>((c >> 8) & 0xFF),
          static_cast<double>((c >> 16) & 0xFF)};
}

void label(cv::Mat& img, const std::string& text, cv::Point at, const cv::Scalar& colour) {
  int base = 0;
  const double scale = std::max(0.4, img.cols / 1600.0);
  const cv::Size s = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  const int y = std::max(at.y, s.height + 2);
  cv::rectangle(img, {at.x, y - s.height - 2}, {at.x + s.width + 2, y + 1}, colour, cv::FILLED);
  cv::putText(img, text, {at.x + 1, y - 1}, cv::FONT_HERSHEY_SIMPLEX, scale, {255, 255, 255}, 1, cv::LINE_AA);
}

cv::Rect rect(const Box& b) {
  return {cv::Point(static_cast<int>(std::lround(b.x)), static_cast<int>(std::lround(b.y))),
          cv::Point(static_cast<int>(std::lround(b.x + b.w)), static_cast<int>(std::lround(b.y + b.h)))};
}

}  // namespace

std::int64_t draw_images(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                         const std::string& out_dir, const DrawOptions& o) {
  if (o.images.empty()) throw UsageError("--draw", "drawing needs the images: give --images DIR");
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir)) throw InputError(out_dir, "cannot create the folder");
  std::map<std::int64_t, std::size_t> colour_of;
  for (const std::int64_t c : gt.category_ids) colour_of.emplace(c, colour_of.size());
  std::map<std::int64_t, std::vector<const GtAnnotation*>> gts;
  std::map<std::int64_t, std::vector<const Detection*>> ds;
  for (const auto& a : gt.annotations) gts[a.image_id].push_back(&a);
  for (const auto& d : dets)
    if (d.score >= o.confidence) ds[d.image_id].push_back(&d);
  const auto name_of = [&](std::int64_t c) {
    const auto n = gt.category_names.find(c);
    return n == gt.category_names.end() ? std::to_string(c) : n->second;
  };
  std::int64_t written = 0;
  for (const std::int64_t id : gt.image_ids) {
    const std::string stem = image_stem(gt, id);
    const std::string file = image_file(gt, id, o.images);
    if (file.empty()) throw InputError(o.images, "no image file for '" + stem + "' to draw on");
    cv::Mat img = cv::imread(file, cv::IMREAD_COLOR);
    if (img.empty()) throw InputError(file, "cannot read the image");
    for (const GtAnnotation* a : gts[id]) {
      cv::rectangle(img, rect(a->bbox), {0, 200, 0}, o.line_width);
      label(img, name_of(a->category_id), {rect(a->bbox).x, rect(a->bbox).y + rect(a->bbox).height},
            {0, 140, 0});
    }
    for (const Detection* d : ds[id]) {
      const auto c = colour_of.find(d->category_id);
      const cv::Scalar col = class_colour(c == colour_of.end() ? 0 : c->second);
      cv::rectangle(img, rect(d->bbox), col, o.line_width);
      char score[32];
      std::snprintf(score, sizeof score, " %.2f", d->score);
      label(img, name_of(d->category_id) + score, {rect(d->bbox).x, rect(d->bbox).y}, col);
    }
    label(img, "ground truth", {2, 0}, {0, 140, 0});
    const fs::path out = fs::path(out_dir) / (stem + ".jpg");
    const std::string tmp = out.string() + ".tmp-" + std::to_string(::getpid()) + ".jpg";
    if (!cv::imwrite(tmp, img)) throw InputError(tmp, "cannot write the drawn image");
    fs::rename(tmp, out, ec);
    if (ec) throw InputError(out.string(), "cannot rename the drawn image into place");
    ++written;
  }
  return written;
}

}  // namespace sarbench::datasets
