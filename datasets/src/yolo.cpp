#include "sarbench/datasets/yolo.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include <map>

#include "files.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"

namespace sarbench::datasets {

namespace fs = std::filesystem;

std::pair<int, int> image_size(const std::string& path) {
  std::ifstream in = open_input_file(path, "image");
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
  std::ifstream in = open_input_file(path, "class names file");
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

std::string find_image(const std::string& dir, const std::string& stem) {
  if (dir.empty()) return {};
  for (const char* ext : {".jpg", ".jpeg", ".png", ".bmp", ".JPG", ".JPEG", ".PNG", ".BMP"}) {
    const fs::path p = fs::path(dir) / (stem + ext);
    if (fs::exists(p)) return p.string();
  }
  return {};
}

std::vector<std::string> load_data_yaml_names(const std::string& path) {
  require_regular_file(path, "data.yaml file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, "cannot open the data.yaml file");
  } catch (const YAML::Exception& e) {
    throw InputError(path, std::string("invalid YAML: ") + e.what());
  }
  if (!root.IsMap()) throw InputError(path, "expected a YAML mapping with a 'names:' key at the top");
  std::vector<std::string> out;
  try {
    const YAML::Node names = root["names"];
    if (names && names.IsSequence()) {
      for (const auto& n : names) out.push_back(n.as<std::string>());
    } else if (names && names.IsMap()) {
      std::map<long, std::string> by_id;
      for (const auto& kv : names) {
        const long id = kv.first.as<long>();
        if (!by_id.emplace(id, kv.second.as<std::string>()).second)
          throw InputError(path, "names: class id " + std::to_string(id) + " appears twice");
      }
      long expect = 0;
      for (const auto& [id, name] : by_id) {
        if (id != expect++) throw InputError(path, "names: class ids must run 0, 1, 2, ... without gaps");
        out.push_back(name);
      }
    }
  } catch (const YAML::Exception& e) {
    throw InputError(path, std::string("names: ") + e.what());
  }
  if (out.empty()) throw InputError(path, "expected 'names:' as a list or an {id: name} map");
  return out;
}

std::vector<LabeledBox> load_yolo_boxes(const std::string& labels_dir, const std::string& images_dir,
                                        const std::vector<std::string>& names, bool with_confidence) {
  YoloReadOptions o;
  o.columns = with_confidence ? YoloColumns::confidence_second : YoloColumns::label;
  return load_yolo_boxes(labels_dir, images_dir, names, o);
}

std::vector<LabeledBox> load_yolo_boxes(const std::string& labels_dir, const std::string& images_dir,
                                        const std::vector<std::string>& names, const YoloReadOptions& o) {
  const std::vector<std::string> files =
      detail::files_with_extension(labels_dir, ".txt", "expected a folder of YOLO .txt label files");
  const bool with_confidence = o.columns != YoloColumns::label;
  std::vector<LabeledBox> out;
  for (const std::string& f : files) {
    const std::string stem = fs::path(f).stem().string();
    if (stem == "classes" || stem == "image_sizes") continue;  // class and size lists beside the labels
    std::optional<std::pair<int, int>> size = o.size_of ? o.size_of(stem) : std::nullopt;
    if (!size) {
      const std::string image = find_image(images_dir, stem);
      if (image.empty())
        throw InputError(f, "no image " + stem + ".jpg/.jpeg/.png in '" + images_dir + "' to give its size");
      size = image_size(image);
    }
    const auto [W, H] = *size;
    detail::for_each_line(f, [&, W = W, H = H](std::istringstream& ss, long n) {
      long id = -1;
      double conf = 1.0, cx = 0, cy = 0, w = 0, h = 0;
      bool ok = static_cast<bool>(ss >> id);
      if (o.columns == YoloColumns::confidence_second) ok = ok && static_cast<bool>(ss >> conf);
      ok = ok && static_cast<bool>(ss >> cx >> cy >> w >> h);
      if (o.columns == YoloColumns::confidence_last) ok = ok && static_cast<bool>(ss >> conf);
      std::string rest;
      if (!ok || (ss >> rest))
        throw InputError(at_line(f, n), std::string("expected '") +
                                            (o.columns == YoloColumns::label ? "class_id cx cy w h"
                                             : o.columns == YoloColumns::confidence_second
                                                 ? "class_id confidence cx cy w h"
                                                 : "class_id cx cy w h confidence") +
                                            "'");
      if (id < 0 || (!names.empty() && id >= static_cast<long>(names.size())))
        throw InputError(at_line(f, n), "class id " + std::to_string(id) + " is not in the names file (" +
                                            std::to_string(names.size()) + " names)");
      if (!std::isfinite(conf)) throw InputError(at_line(f, n), "the confidence is not a finite number");
      // Labels lie in the image; predictions may reach past its border, but their size is not negative.
      const double tol = 1e-6;
      for (const double v : {cx, cy, w, h})
        if (!std::isfinite(v) || (!with_confidence && (v < -tol || v > 1 + tol)))
          throw InputError(at_line(f, n), "normalised coordinates must lie in [0, 1]");
      if (w < 0 || h < 0) throw InputError(at_line(f, n), "negative box size");
      LabeledBox b;
      b.image = stem;
      b.label = names.empty() ? std::to_string(id) : names[static_cast<std::size_t>(id)];
      b.confidence = conf;
      const double x1 = cx * W - w * W / 2, y1 = cy * H - h * H / 2;
      if (o.integer_pixels) {
        // Integer pixel corners, as VOC boxes are and as review_object_detection_metrics converts YOLO
        // boxes (round x1, y1, x2 = x1 + w, y2 = y1 + h): the +1 pixel IoU convention assumes them.
        const double rx1 = std::round(x1), ry1 = std::round(y1);
        b.box = Box{rx1, ry1, std::round(x1 + w * W) - rx1, std::round(y1 + h * H) - ry1};
      } else {
        b.box = Box{x1, y1, w * W, h * H};
      }
      out.push_back(b);
    });
  }
  return out;
}

}  // namespace sarbench::datasets
