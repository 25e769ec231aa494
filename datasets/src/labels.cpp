#include "sarbench/datasets/labels.hpp"

#include <unistd.h>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "files.hpp"
#include "sarbench/core/atomic_file.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"
#include "sarbench/datasets/yolo.hpp"

namespace sarbench::datasets {
namespace {

namespace fs = std::filesystem;

// Image files of a folder by stem (the first in path order when two share a stem).
std::map<std::string, std::string> images_in(const std::string& dir) {
  std::map<std::string, std::string> out;
  if (dir.empty()) return out;
  for (const std::string& f : list_images(dir)) out.emplace(fs::path(f).stem().string(), f);
  return out;
}

std::vector<std::string> names_from(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  return ext == ".yaml" || ext == ".yml" ? load_data_yaml_names(path) : load_names(path);
}

// The names file of a label folder: given, classes.txt inside, or data.yaml one or two folders up.
std::string find_names_file(const LabelSource& src) {
  if (!src.names.empty()) return src.names;
  if (!fs::is_directory(src.path)) return {};
  const fs::path dir = fs::absolute(src.path).lexically_normal();
  if (fs::exists(dir / "classes.txt")) return (dir / "classes.txt").string();
  fs::path up = dir;
  for (int i = 0; i < 2 && up.has_parent_path(); ++i) {
    up = up.parent_path();
    if (fs::exists(up / "data.yaml")) return (up / "data.yaml").string();
  }
  return {};
}

// Ultralytics' layout: .../labels/<split> beside .../images/<split>.
std::string default_images(const LabelSource& src) {
  if (!src.images.empty()) return src.images;
  fs::path p = fs::absolute(src.path).lexically_normal();
  std::vector<std::string> parts;
  for (const auto& c : p) parts.push_back(c.string());
  for (std::size_t i = parts.size(); i-- > 0;)
    if (parts[i] == "labels") {
      parts[i] = "images";
      fs::path q;
      for (const auto& c : parts) q /= c;
      if (fs::is_directory(q)) return q.string();
      break;
    }
  return {};
}

std::vector<std::string> label_stems(const std::string& dir, const std::string& ext) {
  std::vector<std::string> out;
  for (const std::string& f :
       detail::files_with_extension(dir, ext, "expected a folder of " + ext + " label files")) {
    const std::string stem = fs::path(f).stem().string();
    if (!(ext == ".txt" && (stem == "classes" || stem == "image_sizes"))) out.push_back(stem);
  }
  return out;
}

bool numeric_label(const std::string& s, std::int64_t& out) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) return false;
  out = std::stoll(s);
  return true;
}

// The txt variants to left top width height in pixels.
void to_pixel_xywh(std::vector<LabeledBox>& boxes, const LabelSource& src,
                   const std::function<std::optional<std::pair<int, int>>(const std::string&)>& size_of) {
  if (src.txt_boxes != "xywh" && src.txt_boxes != "xyxy" && src.txt_boxes != "cxcywh")
    throw UsageError("--txt-boxes", "'" + src.txt_boxes + "': expected xywh, xyxy or cxcywh");
  for (LabeledBox& b : boxes) {
    Box& x = b.box;
    if (src.relative) {
      const auto size = size_of(b.image);
      if (!size)
        throw InputError(src.path + "/" + b.image + ".txt",
                         "relative boxes need the image size: give --images");
      x = Box{x.x * size->first, x.y * size->second, x.w * size->first, x.h * size->second};
    }
    if (src.txt_boxes == "xyxy") x = Box{x.x, x.y, x.w - x.x, x.h - x.y};
    if (src.txt_boxes == "cxcywh") x = Box{x.x - x.w / 2, x.y - x.h / 2, x.w, x.h};
    if (x.w < 0 || x.h < 0)
      throw InputError(src.path + "/" + b.image + ".txt", "a box with x2 < x1 or y2 < y1");
  }
}

std::string temp_sibling(const std::string& out) {
  return out + ".tmp-" + std::to_string(::getpid());
}

// Writes files into a temporary sibling folder, then renames it to `out`.
void write_folder_atomic(const std::string& out, const std::function<void(const fs::path&)>& fill) {
  std::error_code ec;
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    throw InputError(out, "exists and is not an empty folder: remove it or choose another output");
  const fs::path tmp = temp_sibling(out);
  fs::remove_all(tmp, ec);
  // The error names the output the user gave, not the temporary folder beside it.
  if (!fs::create_directories(tmp, ec) || ec)
    throw InputError(out, "cannot create the output folder" + (ec ? ": " + ec.message() : std::string()));
  try {
    fill(tmp);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  if (fs::exists(out)) fs::remove(out, ec);
  fs::rename(tmp, out, ec);
  if (ec) {
    fs::remove_all(tmp, ec);
    throw InputError(out, "cannot rename the written folder into place");
  }
}

void write_text(const fs::path& p, const std::string& content) {
  std::ofstream f(p, std::ios::binary);
  f << content;
  if (!f) throw InputError(p.string(), "cannot write");
}

std::string format_g(double v, const char* fmt) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace

std::map<std::string, std::pair<int, int>> load_size_list(const std::string& path) {
  if (!fs::is_regular_file(path)) throw InputError(path, "cannot open the size list");
  std::map<std::string, std::pair<int, int>> out;
  detail::for_each_line(path, [&](std::istringstream& ss, long n) {
    std::string stem, rest;
    int w = 0, h = 0;
    if (!(ss >> stem) || stem[0] == '#') return;
    if (!(ss >> w >> h) || (ss >> rest) || w <= 0 || h <= 0)
      throw InputError(at_line(path, n), "expected 'stem width height' with positive sizes");
    out[stem] = {w, h};
  });
  return out;
}

std::vector<std::string> list_images(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir, "expected a folder of images");
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (e.is_regular_file() && (ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp"))
      out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string image_file(const CocoGroundTruth& gt, std::int64_t image_id, const std::string& dir) {
  if (const auto f = gt.image_files.find(image_id); f != gt.image_files.end()) {
    const fs::path p = fs::path(dir) / fs::path(f->second).filename();
    if (fs::exists(p)) return p.string();
  }
  return find_image(dir, image_stem(gt, image_id));
}

const std::vector<std::string>& label_formats() {
  static const std::vector<std::string> f = {"auto", "coco", "voc-xml", "yolo", "txt"};
  return f;
}

const std::vector<std::string>& prediction_formats() {
  static const std::vector<std::string> f = {"auto", "coco", "txt", "yolo", "ultralytics"};
  return f;
}

std::string resolve_label_format(const LabelSource& src) {
  if (src.format != "auto") {
    if (std::find(label_formats().begin(), label_formats().end(), src.format) == label_formats().end())
      throw InputError(src.format, "unknown label format; expected one of coco, voc-xml, yolo, txt");
    return src.format;
  }
  if (fs::is_regular_file(src.path)) {
    if (fs::path(src.path).extension() == ".json") return "coco";
    throw InputError(src.path,
                     "cannot tell the label format of this file: expected a COCO .json or a folder");
  }
  if (!fs::exists(src.path)) throw InputError(src.path, "no such file or folder");
  if (!fs::is_directory(src.path)) require_regular_file(src.path, "label file or folder");
  if (has_voc_xml(src.path)) return "voc-xml";
  if (!find_names_file(src).empty()) return "yolo";
  return "txt";
}

std::string resolve_prediction_format(const LabelSource& src) {
  if (src.format != "auto") return src.format;
  return fs::is_regular_file(src.path) && fs::path(src.path).extension() == ".json" ? "coco" : "txt";
}

std::string image_stem(const CocoGroundTruth& gt, std::int64_t image_id) {
  const auto it = gt.image_files.find(image_id);
  return it == gt.image_files.end() ? std::to_string(image_id) : fs::path(it->second).stem().string();
}

namespace {

// The boxes of a label folder in its format, the label files' stems, VOC's image infos and a size list's
// sizes.
struct FolderBoxes {
  std::vector<LabeledBox> boxes;
  std::vector<VocImageInfo> infos;
  std::vector<std::string> stems;
  std::map<std::string, std::pair<int, int>> listed_sizes;
};

FolderBoxes read_folder_boxes(const LabelSource& src, const LabelSet& set,
                              const std::map<std::string, std::string>& images) {
  FolderBoxes f;
  if (set.format == "voc-xml") {
    f.boxes = load_voc_xml(src.path, &f.infos);
    for (const auto& i : f.infos) f.stems.push_back(i.stem);
  } else if (set.format == "yolo") {
    YoloReadOptions o;
    o.integer_pixels = src.integer_pixels;
    std::string sizes_file = src.sizes;
    if (sizes_file.empty() && fs::exists(fs::path(src.path) / "image_sizes.txt"))
      sizes_file = (fs::path(src.path) / "image_sizes.txt").string();
    if (!sizes_file.empty()) {
      f.listed_sizes = load_size_list(sizes_file);
      o.size_of = [&](const std::string& stem) -> std::optional<std::pair<int, int>> {
        const auto it = f.listed_sizes.find(stem);
        if (it == f.listed_sizes.end()) return std::nullopt;
        return it->second;
      };
    }
    f.boxes = load_yolo_boxes(src.path, set.images_dir, set.names, o);
    f.stems = label_stems(src.path, ".txt");
  } else {
    f.boxes = load_txt_boxes(src.path, false);
    f.stems = label_stems(src.path, ".txt");
    if (src.txt_boxes != "xywh" || src.relative)
      to_pixel_xywh(f.boxes, src, [&](const std::string& stem) -> std::optional<std::pair<int, int>> {
        const auto im = images.find(stem);
        if (im == images.end()) return std::nullopt;
        return image_size(im->second);
      });
  }
  return f;
}

// One image per stem of `all` (ids from 1 in stem order): its file name (the image's, else the XML's
// extension on the stem, else the stem) and size (the XML's, the size list's, else the image file's).
std::unordered_map<std::string, std::int64_t> add_images(CocoGroundTruth& gt,
                                                         const std::set<std::string>& all,
                                                         const std::map<std::string, std::string>& images,
                                                         const FolderBoxes& f) {
  std::unordered_map<std::string, const VocImageInfo*> info_of;
  for (const auto& i : f.infos) info_of.emplace(i.stem, &i);
  std::unordered_map<std::string, std::int64_t> id_of;
  std::int64_t next = 1;
  for (const std::string& stem : all) {
    const std::int64_t id = next++;
    id_of.emplace(stem, id);
    gt.image_ids.push_back(id);
    const auto im = images.find(stem);
    const auto info = info_of.find(stem);
    if (im != images.end())
      gt.image_files[id] = fs::path(im->second).filename().string();
    else if (info != info_of.end() && !info->second->file_name.empty())  // keep the XML's stem as the key
      gt.image_files[id] = stem + fs::path(info->second->file_name).extension().string();
    else
      gt.image_files[id] = stem;
    if (info != info_of.end() && info->second->width > 0 && info->second->height > 0)
      gt.image_sizes[id] = {info->second->width, info->second->height};
    else if (const auto ls = f.listed_sizes.find(stem); ls != f.listed_sizes.end())
      gt.image_sizes[id] = ls->second;
    else if (im != images.end())
      gt.image_sizes[id] = image_size(im->second);
  }
  return id_of;
}

// The categories: the names file's in its order (ids from 0), else the boxes' labels sorted (ids from 1).
std::unordered_map<std::string, std::int64_t> add_categories(CocoGroundTruth& gt,
                                                             const std::vector<std::string>& names,
                                                             const std::vector<LabeledBox>& boxes) {
  std::unordered_map<std::string, std::int64_t> cat_of;
  if (!names.empty()) {
    for (std::size_t k = 0; k < names.size(); ++k) {
      cat_of.emplace(names[k], static_cast<std::int64_t>(k));
      gt.category_ids.push_back(static_cast<std::int64_t>(k));
      gt.category_names[static_cast<std::int64_t>(k)] = names[k];
    }
    return cat_of;
  }
  std::set<std::string> labels;
  for (const auto& b : boxes) labels.insert(b.label);
  std::int64_t k = 1;
  for (const auto& l : labels) {
    cat_of.emplace(l, k);
    gt.category_ids.push_back(k);
    gt.category_names[k] = l;
    ++k;
  }
  return cat_of;
}

LabelSet load_label_set_any(const LabelSource& src) {
  LabelSet out;
  out.format = resolve_label_format(src);
  if (out.format == "coco") {
    out.gt = load_coco_ground_truth(src.path);
    return out;
  }
  out.images_dir = out.format == "yolo" ? default_images(src) : src.images;
  const std::map<std::string, std::string> images = images_in(out.images_dir);
  const std::string names_file = out.format == "txt" && src.names.empty() ? "" : find_names_file(src);
  if (out.format == "yolo" && names_file.empty())
    throw InputError(src.path, "YOLO labels need class names: give --names (classes.txt or data.yaml)");
  out.names = names_file.empty() ? std::vector<std::string>{} : names_from(names_file);
  const FolderBoxes f = read_folder_boxes(src, out, images);
  const std::set<std::string> labelled(f.stems.begin(), f.stems.end());
  std::set<std::string> all = labelled;
  for (const auto& [stem, file] : images) {
    if (all.insert(stem).second) ++out.images_without_labels;
  }
  if (!out.images_dir.empty())
    for (const auto& s : labelled) out.labels_without_image += images.count(s) == 0;
  const auto id_of = add_images(out.gt, all, images, f);
  const auto cat_of = add_categories(out.gt, out.names, f.boxes);
  std::int64_t ann = 1;
  for (const LabeledBox& b : f.boxes) {
    const auto c = cat_of.find(b.label);
    if (c == cat_of.end())
      throw InputError(src.path + "/" + b.image,
                       "class '" + b.label + "' is not in the names file " + names_file);
    GtAnnotation g;
    g.id = ann++;
    g.image_id = id_of.at(b.image);
    g.category_id = c->second;
    g.bbox = b.box;
    g.area = b.box.w * b.box.h;
    g.difficult = b.difficult;
    out.gt.annotations.push_back(g);
  }
  return out;
}

}  // namespace

LabelSet load_label_set(const LabelSource& src) {
  LabelSet out = load_label_set_any(src);
  // An empty or mistyped folder would evaluate to -1 everywhere and exit 0.
  if (out.gt.image_ids.empty())
    throw InputError(src.path, "no images: the " + out.format +
                                   " labels list none (an empty folder, or labels of another format?)");
  return out;
}

std::vector<Detection> load_predictions(const LabelSource& src, const CocoGroundTruth& gt,
                                        ResultsReport& report) {
  if (!fs::exists(src.path)) throw InputError(src.path, "cannot open: no such file or folder");
  if (!fs::is_directory(src.path)) require_regular_file(src.path, "predictions file or folder");
  const std::string format = resolve_prediction_format(src);
  if (std::find(prediction_formats().begin(), prediction_formats().end(), format) ==
      prediction_formats().end())
    throw InputError(format, "unknown prediction format; expected one of coco, txt, yolo, ultralytics");
  if (format == "coco") return load_coco_results(src.path, gt, report);
  std::unordered_map<std::string, std::int64_t> image_of, cat_of;
  for (const std::int64_t id : gt.image_ids) image_of.emplace(image_stem(gt, id), id);
  for (const auto& [id, name] : gt.category_names) cat_of.emplace(name, id);
  std::vector<LabeledBox> boxes;
  if (format == "txt") {
    boxes = load_txt_boxes(src.path, true);
    if (src.txt_boxes != "xywh" || src.relative)
      to_pixel_xywh(boxes, src, [&](const std::string& stem) -> std::optional<std::pair<int, int>> {
        const auto im = image_of.find(stem);
        if (im == image_of.end()) return std::nullopt;
        const auto s = gt.image_sizes.find(im->second);
        if (s == gt.image_sizes.end()) return std::nullopt;
        return s->second;
      });
  } else {
    const std::string names_file = find_names_file(src);
    const std::vector<std::string> names =
        names_file.empty() ? std::vector<std::string>{} : names_from(names_file);
    YoloReadOptions o;
    o.columns = format == "yolo" ? YoloColumns::confidence_second : YoloColumns::confidence_last;
    o.integer_pixels = src.integer_pixels;
    o.size_of = [&](const std::string& stem) -> std::optional<std::pair<int, int>> {
      const auto im = image_of.find(stem);
      if (im == image_of.end()) return std::nullopt;
      const auto s = gt.image_sizes.find(im->second);
      if (s == gt.image_sizes.end()) return std::nullopt;
      return s->second;
    };
    std::string images_dir = src.images;
    if (images_dir.empty()) images_dir = default_images(src);
    boxes = load_yolo_boxes(src.path, images_dir, names, o);
  }
  std::vector<Detection> out;
  out.reserve(boxes.size());
  std::int64_t id = 0;
  for (const LabeledBox& b : boxes) {
    ++report.read;
    Detection d;
    d.id = ++id;
    const auto im = image_of.find(b.image);
    if (im == image_of.end()) {
      ++report.unknown_image;
      continue;
    }
    d.image_id = im->second;
    const auto c = cat_of.find(b.label);
    std::int64_t as_id = -1;
    if (c != cat_of.end()) {
      d.category_id = c->second;
    } else if (numeric_label(b.label, as_id) && gt.category_names.count(as_id)) {
      d.category_id = as_id;  // a YOLO class id without a names file: the category id itself
    } else {
      ++report.unknown_category;
      d.category_id = std::numeric_limits<std::int64_t>::min();  // never a ground-truth category
    }
    d.bbox = b.box;
    d.score = b.confidence;
    d.area = b.box.w * b.box.h;
    out.push_back(d);
  }
  return out;
}

std::int64_t restrict_classes(CocoGroundTruth& gt, std::vector<Detection>& dets,
                              const std::vector<std::string>& classes) {
  std::set<std::int64_t> keep;
  for (const std::string& c : classes) {
    bool found = false;
    for (const auto& [id, name] : gt.category_names)
      if (name == c) {
        keep.insert(id);
        found = true;
      }
    std::int64_t id = 0;
    if (!found && numeric_label(c, id) && gt.category_names.count(id)) {
      keep.insert(id);
      found = true;
    }
    if (!found) {
      std::string some;
      for (const auto& [i, name] : gt.category_names) {
        if (some.size() > 60) {
          some += ", ...";
          break;
        }
        some += (some.empty() ? "" : ", ") + name;
      }
      throw UsageError("--classes", "'" + c + "' is not a class of the ground truth (" + some + ")");
    }
  }
  std::erase_if(gt.category_ids, [&](std::int64_t c) { return !keep.count(c); });
  std::erase_if(gt.category_names, [&](const auto& kv) { return !keep.count(kv.first); });
  std::erase_if(gt.annotations, [&](const GtAnnotation& a) { return !keep.count(a.category_id); });
  const std::size_t before = dets.size();
  std::erase_if(dets, [&](const Detection& d) { return !keep.count(d.category_id); });
  return static_cast<std::int64_t>(before - dets.size());
}

std::vector<LabeledBox> to_labeled_boxes(const CocoGroundTruth& gt) {
  std::vector<LabeledBox> out;
  out.reserve(gt.annotations.size());
  for (const GtAnnotation& a : gt.annotations) {
    LabeledBox b;
    b.image = image_stem(gt, a.image_id);
    const auto n = gt.category_names.find(a.category_id);
    b.label = n == gt.category_names.end() ? std::to_string(a.category_id) : n->second;
    b.box = a.bbox;
    b.difficult = a.difficult || a.iscrowd;  // the VOC metric ignores both
    out.push_back(b);
  }
  return out;
}

std::vector<LabeledBox> to_labeled_boxes(const CocoGroundTruth& gt, const std::vector<Detection>& dets) {
  std::vector<LabeledBox> out;
  out.reserve(dets.size());
  for (const Detection& d : dets) {
    const auto n = gt.category_names.find(d.category_id);
    if (n == gt.category_names.end()) continue;  // counted when loaded; no ground truth of that class
    LabeledBox b;
    b.image = image_stem(gt, d.image_id);
    b.label = n->second;
    b.box = d.bbox;
    b.confidence = d.score;
    out.push_back(b);
  }
  return out;
}

namespace {

std::string category_name(const CocoGroundTruth& gt, std::int64_t c) {
  const auto n = gt.category_names.find(c);
  return n == gt.category_names.end() ? std::to_string(c) : n->second;
}

// The ground truth as a COCO json document (images with their sizes, categories, annotations).
nlohmann::json coco_json(const CocoGroundTruth& gt, WriteReport& rep) {
  nlohmann::json images = nlohmann::json::array(), anns = nlohmann::json::array(),
                 cats = nlohmann::json::array();
  for (const std::int64_t id : gt.image_ids) {
    nlohmann::json im = {
        {"id", id}, {"file_name", gt.image_files.count(id) ? gt.image_files.at(id) : std::to_string(id)}};
    if (const auto s = gt.image_sizes.find(id); s != gt.image_sizes.end()) {
      im["width"] = s->second.first;
      im["height"] = s->second.second;
    }
    images.push_back(im);
  }
  for (const std::int64_t c : gt.category_ids) cats.push_back({{"id", c}, {"name", category_name(gt, c)}});
  for (const auto& a : gt.annotations) {
    nlohmann::json j = {{"id", a.id},
                        {"image_id", a.image_id},
                        {"category_id", a.category_id},
                        {"bbox", {a.bbox.x, a.bbox.y, a.bbox.w, a.bbox.h}},
                        {"area", a.area},
                        {"iscrowd", a.iscrowd ? 1 : 0}};
    if (a.difficult) j["difficult"] = 1;
    anns.push_back(j);
    ++rep.boxes;
  }
  return {{"images", images}, {"annotations", anns}, {"categories", cats}};
}

// classes.txt (in category id order) and image_sizes.txt of a YOLO folder.
void write_yolo_lists(const CocoGroundTruth& gt, const fs::path& dir) {
  std::string names, sizes = "# stem width height (what sarbench reads back instead of the images)\n";
  for (const std::int64_t c : gt.category_ids) names += category_name(gt, c) + "\n";
  write_text(dir / "classes.txt", names);
  for (const std::int64_t id : gt.image_ids)
    if (const auto z = gt.image_sizes.find(id); z != gt.image_sizes.end())
      sizes += image_stem(gt, id) + " " + std::to_string(z->second.first) + " " +
               std::to_string(z->second.second) + "\n";
  write_text(dir / "image_sizes.txt", sizes);
}

// One image's YOLO label text: class index and the normalised centre and size; crowds left out.
std::string yolo_labels(const CocoGroundTruth& gt, std::int64_t id,
                        const std::vector<const GtAnnotation*>& anns,
                        const std::map<std::int64_t, int>& yolo_class, WriteReport& rep) {
  const std::string stem = image_stem(gt, id);
  const auto size = gt.image_sizes.find(id);
  if (size == gt.image_sizes.end() && !anns.empty())
    throw InputError(stem, "YOLO output needs the image size: give --images with the image files");
  std::string text;
  for (const GtAnnotation* a : anns) {
    if (a->iscrowd) {
      ++rep.dropped_crowd;
      continue;
    }
    rep.lost_difficult_flags += a->difficult;
    const double W = size->second.first, H = size->second.second;
    text += std::to_string(yolo_class.at(a->category_id)) + " " +
            format_g((a->bbox.x + a->bbox.w / 2) / W, "%.6f") + " " +
            format_g((a->bbox.y + a->bbox.h / 2) / H, "%.6f") + " " + format_g(a->bbox.w / W, "%.6f") + " " +
            format_g(a->bbox.h / H, "%.6f") + "\n";
    ++rep.boxes;
  }
  return text;
}

// One image's Pascal VOC XML: file name, size, and an object per box (corners rounded to pixels); crowds
// left out.
std::string voc_annotation(const CocoGroundTruth& gt, std::int64_t id,
                           const std::vector<const GtAnnotation*>& anns, WriteReport& rep) {
  pugi::xml_document doc;
  pugi::xml_node root = doc.append_child("annotation");
  root.append_child("filename").text() =
      (gt.image_files.count(id) ? gt.image_files.at(id) : image_stem(gt, id)).c_str();
  if (const auto size = gt.image_sizes.find(id); size != gt.image_sizes.end()) {
    pugi::xml_node s = root.append_child("size");
    s.append_child("width").text() = size->second.first;
    s.append_child("height").text() = size->second.second;
    s.append_child("depth").text() = 3;
  }
  for (const GtAnnotation* a : anns) {
    if (a->iscrowd) {
      ++rep.dropped_crowd;
      continue;
    }
    pugi::xml_node o = root.append_child("object");
    o.append_child("name").text() = category_name(gt, a->category_id).c_str();
    o.append_child("pose").text() = "Unspecified";
    o.append_child("truncated").text() = 0;
    o.append_child("difficult").text() = a->difficult ? 1 : 0;
    pugi::xml_node b = o.append_child("bndbox");
    b.append_child("xmin").text() = static_cast<long long>(std::llround(a->bbox.x));
    b.append_child("ymin").text() = static_cast<long long>(std::llround(a->bbox.y));
    b.append_child("xmax").text() = static_cast<long long>(std::llround(a->bbox.x + a->bbox.w));
    b.append_child("ymax").text() = static_cast<long long>(std::llround(a->bbox.y + a->bbox.h));
    ++rep.boxes;
  }
  std::ostringstream os;
  doc.save(os, "  ");
  return os.str();
}

}  // namespace

WriteReport write_label_set(const CocoGroundTruth& gt, const std::string& format, const std::string& out) {
  WriteReport rep;
  rep.images = static_cast<std::int64_t>(gt.image_ids.size());
  if (format == "coco") {
    write_file_atomic(out, coco_json(gt, rep).dump() + "\n");
    return rep;
  }
  if (format != "voc-xml" && format != "yolo")
    throw InputError(format, "cannot write this format; expected coco, voc-xml or yolo");
  std::map<std::int64_t, std::vector<const GtAnnotation*>> of_image;
  for (const auto& a : gt.annotations) of_image[a.image_id].push_back(&a);
  // Category ids in order give the YOLO class indices.
  std::map<std::int64_t, int> yolo_class;
  for (const std::int64_t c : gt.category_ids) yolo_class.emplace(c, static_cast<int>(yolo_class.size()));
  write_folder_atomic(out, [&](const fs::path& dir) {
    if (format == "yolo") write_yolo_lists(gt, dir);
    for (const std::int64_t id : gt.image_ids) {
      const std::string stem = image_stem(gt, id);
      const auto& anns = of_image[id];
      if (format == "yolo")
        write_text(dir / (stem + ".txt"), yolo_labels(gt, id, anns, yolo_class, rep));
      else
        write_text(dir / (stem + ".xml"), voc_annotation(gt, id, anns, rep));
    }
  });
  return rep;
}

void write_coco_results(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                        const std::string& path) {
  nlohmann::json list = nlohmann::json::array();
  for (const Detection& d : dets) {
    nlohmann::json j = {{"image_id", d.image_id},
                        {"category_id", d.category_id},
                        {"bbox", {d.bbox.x, d.bbox.y, d.bbox.w, d.bbox.h}},
                        {"score", d.score}};
    if (const auto f = gt.image_files.find(d.image_id); f != gt.image_files.end()) j["file_name"] = f->second;
    if (const auto n = gt.category_names.find(d.category_id); n != gt.category_names.end())
      j["category_name"] = n->second;
    list.push_back(j);
  }
  write_file_atomic(path, list.dump() + "\n");
}

}  // namespace sarbench::datasets
