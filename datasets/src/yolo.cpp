#include "sarbench/datasets/yolo.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "files.hpp"
#include "sarbench/core/error.hpp"

namespace sarbench::datasets {

namespace fs = std::filesystem;

std::pair<int, int> image_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the image");
  std::array<unsigned char, 24> head{};
  in.read(reinterpret_cast<char*>(head.data()), head.size());
  const auto be16 = [](const unsigned char* p) { return (p[0] << 8) | p[1]; };
  const auto be32 = [](const unsigned char* p) {
    return static_cast<int>((static_cast<unsigned>(p[0]) << 24) | (p[1] << 16) | (p[2] << 8) | p[3]);
  };
  if (in.gcount() >= 24 && head[0] == 0x89 && head[1] == 'P' && head[2] == 'N' && head[3] == 'G')
    return {be32(&head[16]), be32(&head[20])};                   // IHDR follows the 8-byte signature
  if (in.gcount() >= 2 && head[0] == 0xFF && head[1] == 0xD8) {  // JPEG: scan the markers for a SOFn
    in.clear();
    in.seekg(2);
    for (;;) {
      int c = in.get();
      while (c != EOF && c != 0xFF) c = in.get();
      while (c == 0xFF) c = in.get();
      if (c == EOF) break;
      const int marker = c;
      if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) continue;  // no length
      unsigned char len[2];
      if (!in.read(reinterpret_cast<char*>(len), 2)) break;
      const int n = be16(len);
      if (n < 2) break;
      const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
      if (sof) {
        unsigned char b[5];
        if (!in.read(reinterpret_cast<char*>(b), 5)) break;
        return {be16(&b[3]), be16(&b[1])};  // precision, height, width
      }
      in.seekg(n - 2, std::ios::cur);
    }
    throw InputError(path, "no frame header (SOF) in this JPEG");
  }
  throw InputError(path, "not a JPEG or PNG image");
}

std::vector<std::string> load_names(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open the class names file");
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) {
    line.erase(line.find_last_not_of(" \t\r\n") + 1);
    line.erase(0, line.find_first_not_of(" \t"));
    if (!line.empty()) out.push_back(line);
  }
  if (out.empty()) throw InputError(path, "no class names");
  return out;
}

std::vector<LabeledBox> load_yolo_boxes(const std::string& labels_dir, const std::string& images_dir,
                                        const std::vector<std::string>& names, bool with_confidence) {
  const std::vector<std::string> files =
      detail::files_with_extension(labels_dir, ".txt", "expected a folder of YOLO .txt label files");
  std::vector<LabeledBox> out;
  for (const std::string& f : files) {
    const std::string stem = fs::path(f).stem().string();
    std::string image;
    for (const char* ext : {".jpg", ".jpeg", ".png", ".JPG", ".PNG"})
      if (fs::exists(fs::path(images_dir) / (stem + ext))) {
        image = (fs::path(images_dir) / (stem + ext)).string();
        break;
      }
    if (image.empty())
      throw InputError(f, "no image " + stem + ".jpg/.jpeg/.png in " + images_dir + " to give its size");
    const auto [W, H] = image_size(image);
    std::ifstream in(f);
    std::string line;
    long n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      std::istringstream ss(line);
      long id = -1;
      double conf = 1.0, cx = 0, cy = 0, w = 0, h = 0;
      bool ok = static_cast<bool>(ss >> id);
      if (with_confidence) ok = ok && static_cast<bool>(ss >> conf);
      ok = ok && static_cast<bool>(ss >> cx >> cy >> w >> h);
      std::string rest;
      if (!ok || (ss >> rest))
        throw InputError(at_line(f, n), std::string("expected 'class_id ") +
                                            (with_confidence ? "confidence " : "") + "cx cy w h'");
      if (id < 0 || id >= static_cast<long>(names.size()))
        throw InputError(at_line(f, n), "class id " + std::to_string(id) + " is not in the names file (" +
                                            std::to_string(names.size()) + " names)");
      // Labels lie in the image; predictions may reach past its border, but their size is not negative.
      const double tol = 1e-6;
      for (const double v : {cx, cy, w, h})
        if (!std::isfinite(v) || (!with_confidence && (v < -tol || v > 1 + tol)))
          throw InputError(at_line(f, n), "normalised coordinates must lie in [0, 1]");
      if (w < 0 || h < 0) throw InputError(at_line(f, n), "negative box size");
      LabeledBox b;
      b.image = stem;
      b.label = names[static_cast<std::size_t>(id)];
      b.confidence = conf;
      // Integer pixel corners, as VOC boxes are and as review_object_detection_metrics converts YOLO boxes
      // (round x1, y1, x2 = x1 + w, y2 = y1 + h): the +1 pixel IoU convention assumes them.
      const double x1 = cx * W - w * W / 2, y1 = cy * H - h * H / 2;
      const double rx1 = std::round(x1), ry1 = std::round(y1);
      b.box = Box{rx1, ry1, std::round(x1 + w * W) - rx1, std::round(y1 + h * H) - ry1};
      out.push_back(b);
    }
  }
  return out;
}

}  // namespace sarbench::datasets
