#include "sarbench/datasets/voc.hpp"

#include <pugixml.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "files.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"

namespace sarbench::datasets {

bool has_voc_xml(const std::string& dir) {
  return std::filesystem::is_directory(dir) && !detail::files_with_extension(dir, ".xml", "").empty();
}

std::vector<LabeledBox> load_voc_xml(const std::string& dir, std::vector<VocImageInfo>* images) {
  namespace fs = std::filesystem;
  const std::vector<std::string> files =
      detail::files_with_extension(dir, ".xml", "expected a folder of Pascal VOC .xml files");
  std::vector<LabeledBox> out;
  for (const std::string& f : files) {
    require_regular_file(f, "VOC XML file");
    pugi::xml_document doc;
    const pugi::xml_parse_result ok = doc.load_file(f.c_str());
    if (!ok)
      throw InputError(
          f, std::string("invalid XML (") + ok.description() + " at byte " + std::to_string(ok.offset) + ")");
    const pugi::xml_node ann = doc.child("annotation");
    if (!ann) throw InputError(f, "expected an <annotation> root element");
    if (images) {
      VocImageInfo info;
      info.stem = fs::path(f).stem().string();
      info.file_name = ann.child_value("filename");
      info.width = std::atoi(ann.child("size").child_value("width"));
      info.height = std::atoi(ann.child("size").child_value("height"));
      images->push_back(info);
    }
    int k = 0;
    for (const pugi::xml_node obj : ann.children("object")) {
      const std::string where = f + ": object " + std::to_string(++k);
      LabeledBox b;
      b.image = fs::path(f).stem().string();
      b.label = obj.child_value("name");
      if (b.label.empty()) throw InputError(where, "expected a <name>");
      b.difficult = std::string(obj.child_value("difficult")) == "1";
      const pugi::xml_node bb = obj.child("bndbox");
      if (!bb) throw InputError(where, "expected a <bndbox>");
      double v[4];
      const char* names[4] = {"xmin", "ymin", "xmax", "ymax"};
      for (int i = 0; i < 4; ++i) {
        const std::string text = bb.child_value(names[i]);
        char* end = nullptr;
        v[i] = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v[i]))
          throw InputError(where, std::string("expected a number in <") + names[i] + ">, got '" + text + "'");
      }
      if (v[2] < v[0] || v[3] < v[1]) throw InputError(where, "xmax/ymax below xmin/ymin");
      b.box = Box{v[0], v[1], v[2] - v[0], v[3] - v[1]};
      out.push_back(b);
    }
  }
  return out;
}

std::vector<LabeledBox> load_txt_boxes(const std::string& dir, bool with_confidence) {
  namespace fs = std::filesystem;
  const std::vector<std::string> files =
      detail::files_with_extension(dir, ".txt", "expected a folder of .txt files");
  std::vector<LabeledBox> out;
  for (const std::string& f : files) {
    detail::for_each_line(f, [&](std::istringstream& ls, long n) {
      LabeledBox b;
      b.image = fs::path(f).stem().string();
      ls >> b.label;
      if (with_confidence) ls >> b.confidence;
      ls >> b.box.x >> b.box.y >> b.box.w >> b.box.h;
      if (!ls)
        throw InputError(at_line(f, n), with_confidence ? "expected 'class confidence left top width height'"
                                                        : "expected 'class left top width height'");
      if (!std::isfinite(b.confidence) || !std::isfinite(b.box.x) || !std::isfinite(b.box.y) ||
          !std::isfinite(b.box.w) || !std::isfinite(b.box.h))
        throw InputError(at_line(f, n), "non-finite number");
      if (b.box.w < 0 || b.box.h < 0) throw InputError(at_line(f, n), "negative box size");
      out.push_back(b);
    });
  }
  return out;
}

double voc_iou(const Box& a, const Box& b) {
  const double ax2 = a.x + a.w, ay2 = a.y + a.h, bx2 = b.x + b.w, by2 = b.y + b.h;
  const double xa = std::max(a.x, b.x), ya = std::max(a.y, b.y), xb = std::min(ax2, bx2),
               yb = std::min(ay2, by2);
  if (xb < xa || yb < ya) return 0.0;
  const double inter = (xb - xa + 1) * (yb - ya + 1);
  const double ua = (ax2 - a.x + 1) * (ay2 - a.y + 1) + (bx2 - b.x + 1) * (by2 - b.y + 1) - inter;
  return inter / ua;
}

namespace {

// VOC2007's 11-point AP: the mean of the best precision at recall >= 0, 0.1, ..., 1.
double eleven_point_ap(const std::vector<double>& rec, const std::vector<double>& prec) {
  double ap = 0;
  for (int k = 0; k <= 10; ++k) {
    // np.linspace(0, 1, 11) as numpy computes it (k * 0.1, so 0.30000000000000004 at k = 3): a recall of
    // exactly 0.6 is then below the 0.6 threshold, as in the reference evaluators.
    const double r = k == 10 ? 1.0 : static_cast<double>(k) * (1.0 / 10.0);
    double p = 0;
    for (std::size_t i = 0; i < rec.size(); ++i)
      if (rec[i] >= r) p = std::max(p, prec[i]);
    ap += p;
  }
  return ap / 11.0;
}

// The all-point AP (VOC 2010 on): the area under the precision envelope.
double all_point_ap(const std::vector<double>& rec, const std::vector<double>& prec) {
  std::vector<double> mrec{0}, mpre{0};
  mrec.insert(mrec.end(), rec.begin(), rec.end());
  mpre.insert(mpre.end(), prec.begin(), prec.end());
  mrec.push_back(1);
  mpre.push_back(0);
  for (std::size_t i = mpre.size() - 1; i > 0; --i) mpre[i - 1] = std::max(mpre[i - 1], mpre[i]);
  double ap = 0;
  for (std::size_t i = 1; i < mrec.size(); ++i)
    if (mrec[i] != mrec[i - 1]) ap += (mrec[i] - mrec[i - 1]) * mpre[i];
  return ap;
}

// One class: its detections by confidence, each matched to the unseen ground truth of highest IoU in its
// image (a difficult one counts as neither TP nor FP); recall and precision after each counted detection.
void class_precision_recall(const std::vector<LabeledBox>& gt, const std::vector<LabeledBox>& dets,
                            double thr, VocClassResult& c, std::vector<double>& rec,
                            std::vector<double>& prec) {
  std::map<std::string, std::vector<const LabeledBox*>> by_image;
  for (const auto& g : gt)
    if (g.label == c.label) {
      by_image[g.image].push_back(&g);
      c.positives += !g.difficult;
    }
  std::vector<const LabeledBox*> d;
  for (const auto& x : dets)
    if (x.label == c.label) d.push_back(&x);
  std::stable_sort(d.begin(), d.end(),
                   [](const LabeledBox* a, const LabeledBox* b) { return a->confidence > b->confidence; });
  c.detections = static_cast<int>(d.size());
  std::map<std::string, std::vector<char>> seen;
  for (const auto& [img, v] : by_image) seen[img].assign(v.size(), 0);
  std::vector<double> tp(d.size(), 0), fp(d.size(), 0);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const auto it = by_image.find(d[i]->image);
    double best = -1;
    int jmax = -1;
    if (it != by_image.end())
      for (std::size_t j = 0; j < it->second.size(); ++j) {
        const double o = voc_iou(d[i]->box, it->second[j]->box);
        if (o > best) {
          best = o;
          jmax = static_cast<int>(j);
        }
      }
    if (jmax >= 0 && best >= thr) {
      if (it->second[jmax]->difficult) continue;  // neither TP nor FP
      char& s = seen[d[i]->image][jmax];
      (s ? fp[i] : tp[i]) = 1;
      s = 1;
    } else {
      fp[i] = 1;
    }
  }
  double acc_tp = 0, acc_fp = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    acc_tp += tp[i];
    acc_fp += fp[i];
    if (tp[i] == 0 && fp[i] == 0) continue;  // a difficult match
    rec.push_back(c.positives ? acc_tp / c.positives : 0.0);
    prec.push_back(acc_tp / (acc_tp + acc_fp));
  }
}

}  // namespace

VocResult evaluate_voc(const std::vector<LabeledBox>& gt, const std::vector<LabeledBox>& dets, double thr,
                       bool eleven_point) {
  std::set<std::string> labels;
  for (const auto& g : gt) labels.insert(g.label);
  VocResult res;
  double sum = 0;
  int with_gt = 0;
  for (const std::string& label : labels) {
    VocClassResult c;
    c.label = label;
    std::vector<double> rec, prec;
    class_precision_recall(gt, dets, thr, c, rec, prec);
    c.ap = eleven_point ? eleven_point_ap(rec, prec) : all_point_ap(rec, prec);
    if (c.positives > 0) {
      sum += c.ap;
      ++with_gt;
    }
    res.classes.push_back(c);
  }
  res.map = with_gt ? sum / with_gt : 0.0;
  return res;
}

}  // namespace sarbench::datasets
