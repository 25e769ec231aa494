#include "sarbench/datasets/coco.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>

#include "sarbench/core/error.hpp"
#include "sarbench/core/rng.hpp"

namespace sarbench::datasets {
namespace {

using nlohmann::json;

json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open for reading");
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(path, std::string("malformed JSON: ") + e.what());
  }
}

double number(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number())
    throw InputError(where, std::string("missing or non-numeric '") + key + "'");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw InputError(where, std::string("'") + key + "' is not finite");
  return v;
}

Box box(const json& j, const std::string& where) {
  if (!j.contains("bbox") || !j["bbox"].is_array() || j["bbox"].size() != 4)
    throw InputError(where, "expected 'bbox': [x, y, w, h]");
  Box b;
  double* f[4] = {&b.x, &b.y, &b.w, &b.h};
  for (int k = 0; k < 4; ++k) {
    if (!j["bbox"][k].is_number()) throw InputError(where, "bbox values must be numbers");
    *f[k] = j["bbox"][k].get<double>();
    if (!std::isfinite(*f[k])) throw InputError(where, "bbox values must be finite");
  }
  if (b.w < 0 || b.h < 0) throw InputError(where, "negative box size");
  return b;
}

// pycocotools' stable argsort of -score (np.argsort(-s, kind='mergesort')).
template <class T, class Key>
std::vector<std::size_t> stable_order(const std::vector<T>& v, Key key) {
  std::vector<std::size_t> idx(v.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(),
                   [&](std::size_t a, std::size_t b) { return key(v[a]) < key(v[b]); });
  return idx;
}

// maskApi.c bbIou: continuous coordinates, no +1; a crowd ground truth's union is the detection's area.
double iou(const Box& d, const Box& g, bool crowd) {
  const double w = std::fmin(d.w + d.x, g.w + g.x) - std::fmax(d.x, g.x);
  if (w <= 0) return 0;
  const double h = std::fmin(d.h + d.y, g.h + g.y) - std::fmax(d.y, g.y);
  if (h <= 0) return 0;
  const double i = w * h, da = d.w * d.h, ga = g.w * g.h;
  return i / (crowd ? da : da + ga - i);
}

struct EvalImg {
  bool valid = false;
  std::vector<double> dt_scores;   // sorted, truncated to maxDet
  std::vector<double> dt_matches;  // [T x D], the matched annotation id (0 = none)
  std::vector<char> dt_ignore;     // [T x D]
  std::vector<char> gt_ignore;     // [G]
  int D = 0;
};

// numpy.linspace(start, stop, num) as numpy computes it: i * step + start, the last value set to stop.
std::vector<double> linspace(double start, double stop, int num) {
  std::vector<double> y(static_cast<std::size_t>(num));
  const double step = (stop - start) / (num - 1);
  for (int i = 0; i < num; ++i) y[i] = static_cast<double>(i) * step + start;
  y.back() = stop;
  return y;
}

}  // namespace

const std::array<const char*, 12>& coco_stat_names() {
  static const std::array<const char*, 12> n = {"AP",  "AP50", "AP75",  "AP_small", "AP_medium", "AP_large",
                                                "AR1", "AR10", "AR100", "AR_small", "AR_medium", "AR_large"};
  return n;
}

CocoGroundTruth load_coco_ground_truth(const std::string& path) {
  const json j = read_json(path);
  if (!j.is_object() || !j.contains("images") || !j.contains("annotations") || !j.contains("categories"))
    throw InputError(path, "expected a COCO object with 'images', 'annotations' and 'categories'");
  CocoGroundTruth gt;
  std::set<std::int64_t> ids;
  for (std::size_t i = 0; i < j["images"].size(); ++i) {
    const json& im = j["images"][i];
    const std::string where = path + ": images[" + std::to_string(i) + "]";
    const auto id = static_cast<std::int64_t>(number(im, "id", where));
    if (!ids.insert(id).second) throw InputError(where, "duplicate image id " + std::to_string(id));
    gt.image_ids.push_back(id);
    if (im.contains("file_name") && im["file_name"].is_string())
      gt.image_files[id] = im["file_name"].get<std::string>();
  }
  for (std::size_t i = 0; i < j["categories"].size(); ++i) {
    const json& c = j["categories"][i];
    const std::string where = path + ": categories[" + std::to_string(i) + "]";
    const auto id = static_cast<std::int64_t>(number(c, "id", where));
    if (gt.category_names.count(id)) throw InputError(where, "duplicate category id " + std::to_string(id));
    gt.category_names[id] =
        c.contains("name") && c["name"].is_string() ? c["name"].get<std::string>() : std::to_string(id);
    gt.category_ids.push_back(id);
  }
  std::sort(gt.image_ids.begin(), gt.image_ids.end());
  std::sort(gt.category_ids.begin(), gt.category_ids.end());
  std::set<std::int64_t> ann_ids;
  for (std::size_t i = 0; i < j["annotations"].size(); ++i) {
    const json& a = j["annotations"][i];
    const std::string where = path + ": annotations[" + std::to_string(i) + "]";
    GtAnnotation g;
    g.id = static_cast<std::int64_t>(number(a, "id", where));
    if (!ann_ids.insert(g.id).second)
      throw InputError(where, "duplicate annotation id " + std::to_string(g.id));
    g.image_id = static_cast<std::int64_t>(number(a, "image_id", where));
    g.category_id = static_cast<std::int64_t>(number(a, "category_id", where));
    if (!ids.count(g.image_id))
      throw InputError(where, "image_id " + std::to_string(g.image_id) + " is not in 'images'");
    g.bbox = box(a, where);
    g.area = number(a, "area", where);
    g.iscrowd = a.contains("iscrowd") && a["iscrowd"].is_number() && a["iscrowd"].get<double>() != 0;
    gt.annotations.push_back(g);
  }
  return gt;
}

std::vector<Detection> load_coco_results(const std::string& path, const CocoGroundTruth& gt,
                                         ResultsReport& report) {
  const json j = read_json(path);
  if (!j.is_array())
    throw InputError(path, "expected a COCO results list [{image_id, category_id, bbox, score}]");
  std::map<std::string, std::int64_t> by_name;
  for (const auto& [id, name] : gt.image_files) by_name[name] = id;
  const std::set<std::int64_t> images(gt.image_ids.begin(), gt.image_ids.end());
  const std::set<std::int64_t> cats(gt.category_ids.begin(), gt.category_ids.end());
  std::vector<Detection> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const json& r = j[i];
    const std::string where = path + ": [" + std::to_string(i) + "]";
    if (!r.is_object()) throw InputError(where, "expected an object");
    Detection d;
    d.id = static_cast<std::int64_t>(i) + 1;
    d.image_id = static_cast<std::int64_t>(number(r, "image_id", where));
    d.category_id = static_cast<std::int64_t>(number(r, "category_id", where));
    d.bbox = box(r, where);
    d.score = number(r, "score", where);
    d.area = d.bbox.w * d.bbox.h;
    ++report.read;
    if (!images.count(d.image_id) && r.contains("file_name") && r["file_name"].is_string()) {
      const auto it = by_name.find(r["file_name"].get<std::string>());
      if (it != by_name.end()) {
        d.image_id = it->second;
        ++report.joined_by_file_name;
      }
    }
    if (!images.count(d.image_id)) {
      ++report.unknown_image;
      continue;
    }
    if (!cats.count(d.category_id)) ++report.unknown_category;
    out.push_back(d);
  }
  return out;
}

CocoEvalResult evaluate_coco(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                             const CocoEvalOptions& o) {
  CocoEvalResult res;
  res.iou_thresholds = o.iou_thresholds.empty() ? linspace(0.5, 0.95, 10) : o.iou_thresholds;
  res.recall_thresholds = linspace(0.0, 1.0, 101);
  const std::vector<double>& thr = res.iou_thresholds;
  const int T = static_cast<int>(thr.size()), R = 101, K = static_cast<int>(gt.category_ids.size()),
            A = static_cast<int>(o.area_ranges.size()), M = static_cast<int>(o.max_dets.size());
  const int I = static_cast<int>(gt.image_ids.size());
  res.T = T;
  res.R = R;
  res.K = K;
  res.A = A;
  res.M = M;
  const int max_det_last = o.max_dets.back();
  // Group by (image, category).
  std::map<std::int64_t, int> img_index, cat_index;
  for (int i = 0; i < I; ++i) img_index[gt.image_ids[i]] = i;
  for (int k = 0; k < K; ++k) cat_index[gt.category_ids[k]] = k;
  std::vector<std::vector<const GtAnnotation*>> gts(static_cast<std::size_t>(I) * K);
  std::vector<std::vector<const Detection*>> dts(static_cast<std::size_t>(I) * K);
  for (const GtAnnotation& g : gt.annotations) {
    if (g.id == 0) res.zero_annotation_id_seen = true;
    const auto ci = cat_index.find(g.category_id);
    if (ci == cat_index.end()) continue;
    gts[static_cast<std::size_t>(img_index.at(g.image_id)) * K + ci->second].push_back(&g);
  }
  for (const Detection& d : dets) {
    const auto ci = cat_index.find(d.category_id);
    const auto ii = img_index.find(d.image_id);
    if (ci == cat_index.end() || ii == img_index.end()) continue;
    dts[static_cast<std::size_t>(ii->second) * K + ci->second].push_back(&d);
  }
  // evaluateImg for every (category, area, image), with maxDet = the last maxDets.
  std::vector<EvalImg> evals(static_cast<std::size_t>(K) * A * I);
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < I; ++i) {
      const auto& g_all = gts[static_cast<std::size_t>(i) * K + k];
      const auto& d_all = dts[static_cast<std::size_t>(i) * K + k];
      if (g_all.empty() && d_all.empty()) continue;
      // computeIoU: detections in stable score order, truncated to maxDets[-1]; ground truths in file order.
      const auto d_order = stable_order(d_all, [](const Detection* d) { return -d->score; });
      std::vector<const Detection*> d_sorted;
      for (std::size_t n = 0; n < d_order.size() && static_cast<int>(n) < max_det_last; ++n)
        d_sorted.push_back(d_all[d_order[n]]);
      for (int a = 0; a < A; ++a) {
        EvalImg& e = evals[(static_cast<std::size_t>(k) * A + a) * I + i];
        e.valid = true;
        const auto& rng = o.area_ranges[a];
        std::vector<char> ig(g_all.size());
        for (std::size_t n = 0; n < g_all.size(); ++n)
          ig[n] = g_all[n]->iscrowd || g_all[n]->area < rng[0] || g_all[n]->area > rng[1];
        const auto g_order = stable_order(ig, [](char c) { return c; });  // non-ignored first
        std::vector<const GtAnnotation*> g;
        for (const std::size_t n : g_order) g.push_back(g_all[n]);
        const int G = static_cast<int>(g.size());
        const int D =
            static_cast<int>(d_sorted.size());  // evaluateImg truncates to maxDet = maxDets[-1] again
        e.D = D;
        e.gt_ignore.resize(G);
        for (int n = 0; n < G; ++n) e.gt_ignore[n] = ig[g_order[n]];
        std::vector<double> ious(static_cast<std::size_t>(D) * G);
        for (int dd = 0; dd < D; ++dd)
          for (int gg = 0; gg < G; ++gg)
            ious[static_cast<std::size_t>(dd) * G + gg] =
                iou(d_sorted[dd]->bbox, g[gg]->bbox, g[gg]->iscrowd);
        std::vector<double> gtm(static_cast<std::size_t>(T) * G, 0.0);
        e.dt_matches.assign(static_cast<std::size_t>(T) * D, 0.0);
        e.dt_ignore.assign(static_cast<std::size_t>(T) * D, 0);
        if (D > 0 && G > 0) {
          for (int t = 0; t < T; ++t)
            for (int dd = 0; dd < D; ++dd) {
              double best = std::min(thr[t], 1 - 1e-10);
              int m = -1;
              for (int gg = 0; gg < G; ++gg) {
                if (gtm[static_cast<std::size_t>(t) * G + gg] > 0 && !g[gg]->iscrowd) continue;
                if (m > -1 && e.gt_ignore[m] == 0 && e.gt_ignore[gg] == 1) break;
                const double v = ious[static_cast<std::size_t>(dd) * G + gg];
                if (v < best) continue;
                best = v;
                m = gg;
              }
              if (m == -1) continue;
              e.dt_ignore[static_cast<std::size_t>(t) * D + dd] = e.gt_ignore[m];
              // Quirk: the match is stored as the annotation id, and 0 means "unmatched".
              double mid = static_cast<double>(g[m]->id);
              if (o.fix_zero_annotation_id && g[m]->id == 0) mid = -1;  // any non-zero marker
              e.dt_matches[static_cast<std::size_t>(t) * D + dd] = mid;
              gtm[static_cast<std::size_t>(t) * G + m] = static_cast<double>(d_sorted[dd]->id);
            }
        }
        for (int dd = 0; dd < D; ++dd) {
          e.dt_scores.push_back(d_sorted[dd]->score);
          const bool out_of_range = d_sorted[dd]->area < rng[0] || d_sorted[dd]->area > rng[1];
          for (int t = 0; t < T; ++t) {
            char& di = e.dt_ignore[static_cast<std::size_t>(t) * D + dd];
            di = di || (e.dt_matches[static_cast<std::size_t>(t) * D + dd] == 0 && out_of_range);
          }
        }
      }
    }
  // accumulate
  res.precision.assign(static_cast<std::size_t>(T) * R * K * A * M, -1.0);
  res.recall.assign(static_cast<std::size_t>(T) * K * A * M, -1.0);
  const double eps = std::numeric_limits<double>::epsilon();  // np.spacing(1)
  for (int k = 0; k < K; ++k)
    for (int a = 0; a < A; ++a)
      for (int m = 0; m < M; ++m) {
        const int max_det = o.max_dets[m];
        std::vector<double> scores;
        std::vector<std::vector<double>> matches(T);
        std::vector<std::vector<char>> ignores(T);
        std::int64_t npig = 0;
        bool any = false;
        for (int i = 0; i < I; ++i) {
          const EvalImg& e = evals[(static_cast<std::size_t>(k) * A + a) * I + i];
          if (!e.valid) continue;
          any = true;
          const int nd = std::min(max_det, e.D);
          for (int dd = 0; dd < nd; ++dd) scores.push_back(e.dt_scores[dd]);
          for (int t = 0; t < T; ++t)
            for (int dd = 0; dd < nd; ++dd) {
              matches[t].push_back(e.dt_matches[static_cast<std::size_t>(t) * e.D + dd]);
              ignores[t].push_back(e.dt_ignore[static_cast<std::size_t>(t) * e.D + dd]);
            }
          for (const char c : e.gt_ignore) npig += c == 0;
        }
        if (!any || npig == 0) continue;
        const auto order = stable_order(scores, [](double s) { return -s; });
        const int nd = static_cast<int>(scores.size());
        for (int t = 0; t < T; ++t) {
          std::vector<double> rc(nd), pr(nd);
          double tp = 0, fp = 0;
          for (int n = 0; n < nd; ++n) {
            const std::size_t j = order[n];
            const bool ig = ignores[t][j];
            const bool matched = matches[t][j] != 0;
            tp += matched && !ig;
            fp += !matched && !ig;
            rc[n] = tp / static_cast<double>(npig);
            pr[n] = tp / (fp + tp + eps);
          }
          res.recall[((static_cast<std::size_t>(t) * K + k) * A + a) * M + m] = nd ? rc[nd - 1] : 0.0;
          for (int n = nd - 1; n > 0; --n)
            if (pr[n] > pr[n - 1]) pr[n - 1] = pr[n];
          for (int r = 0; r < R; ++r) {
            const auto it =
                std::lower_bound(rc.begin(), rc.end(), res.recall_thresholds[r]);  // searchsorted 'left'
            if (it == rc.end()) break;  // pycocotools' IndexError: the rest stay 0
            res.precision[(((static_cast<std::size_t>(t) * R + r) * K + k) * A + a) * M + m] =
                pr[it - rc.begin()];
          }
          for (int r = 0; r < R; ++r) {
            double& v = res.precision[(((static_cast<std::size_t>(t) * R + r) * K + k) * A + a) * M + m];
            if (v < 0) v = 0;  // q starts as zeros
          }
        }
      }
  // summarize
  auto find_area = [&](const std::string& l) {
    for (int a = 0; a < A; ++a)
      if (o.area_labels[a] == l) return a;
    return -1;
  };
  auto find_m = [&](int md) {
    for (int m = 0; m < M; ++m)
      if (o.max_dets[m] == md) return m;
    return -1;
  };
  auto summarize = [&](bool ap, double iou_thr, const std::string& area, int max_dets) {
    const int a = find_area(area), m = find_m(max_dets);
    if (a < 0 || m < 0) return -1.0;
    double sum = 0;
    std::int64_t n = 0;
    for (int t = 0; t < T; ++t) {
      if (iou_thr >= 0 && thr[t] != iou_thr) continue;
      for (int k = 0; k < K; ++k) {
        if (ap) {
          for (int r = 0; r < R; ++r) {
            const double v = res.precision_at(t, r, k, a, m);
            if (v > -1) {
              sum += v;
              ++n;
            }
          }
        } else {
          const double v = res.recall_at(t, k, a, m);
          if (v > -1) {
            sum += v;
            ++n;
          }
        }
      }
    }
    return n ? sum / static_cast<double>(n) : -1.0;
  };
  const int md2 = o.max_dets.size() > 2 ? o.max_dets[2] : o.max_dets.back();
  res.stats[0] = summarize(true, -1, "all", o.fix_stat0_max_dets ? o.max_dets.back() : 100);
  res.stats[1] = summarize(true, 0.5, "all", md2);
  res.stats[2] = summarize(true, 0.75, "all", md2);
  res.stats[3] = summarize(true, -1, "small", md2);
  res.stats[4] = summarize(true, -1, "medium", md2);
  res.stats[5] = summarize(true, -1, "large", md2);
  res.stats[6] = summarize(false, -1, "all", o.max_dets[0]);
  res.stats[7] = summarize(false, -1, "all", o.max_dets.size() > 1 ? o.max_dets[1] : o.max_dets.back());
  res.stats[8] = summarize(false, -1, "all", md2);
  res.stats[9] = summarize(false, -1, "small", md2);
  res.stats[10] = summarize(false, -1, "medium", md2);
  res.stats[11] = summarize(false, -1, "large", md2);
  // Per-category AP@[.50:.95], area all, last maxDets.
  const int aa = find_area("all"), mm = M - 1;
  for (int k = 0; k < K; ++k) {
    double sum = 0;
    std::int64_t n = 0;
    for (int t = 0; t < T; ++t)
      for (int r = 0; r < R; ++r) {
        const double v = aa >= 0 ? res.precision_at(t, r, k, aa, mm) : -1;
        if (v > -1) {
          sum += v;
          ++n;
        }
      }
    res.per_category_ap.push_back(n ? sum / static_cast<double>(n) : -1.0);
  }
  return res;
}

namespace {

std::array<double, 2> percentile_interval(std::vector<double> v) {
  if (v.empty()) return {-1.0, -1.0};
  std::sort(v.begin(), v.end());
  const auto q = [&](double p) {
    const double pos = p * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  return {q(0.025), q(0.975)};
}

}  // namespace

CocoBootstrap bootstrap_coco(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                             const CocoEvalOptions& o, int resamples, std::uint64_t seed) {
  CocoBootstrap out;
  out.resamples = resamples;
  out.seed = seed;
  std::map<std::int64_t, std::vector<const GtAnnotation*>> gt_of;
  std::map<std::int64_t, std::vector<const Detection*>> det_of;
  for (const auto& a : gt.annotations) gt_of[a.image_id].push_back(&a);
  for (const auto& d : dets) det_of[d.image_id].push_back(&d);
  const std::size_t n = gt.image_ids.size(), K = gt.category_ids.size();
  std::array<std::vector<double>, 12> stats;
  std::vector<std::vector<double>> ap(K);
  Rng rng(seed);
  for (int b = 0; b < resamples && n > 0; ++b) {
    CocoGroundTruth g;
    g.category_ids = gt.category_ids;
    g.category_names = gt.category_names;
    std::vector<Detection> d;
    std::int64_t ann_id = 1;
    for (std::size_t k = 0; k < n; ++k) {
      const std::int64_t src = gt.image_ids[rng.below(n)], img = static_cast<std::int64_t>(k) + 1;
      g.image_ids.push_back(img);
      for (const GtAnnotation* a : gt_of[src]) {
        GtAnnotation c = *a;
        c.image_id = img;
        c.id = a->id == 0 ? 0 : ann_id;  // keeps pycocotools' id-0 quirk where the data has it
        ++ann_id;
        g.annotations.push_back(c);
      }
      for (const Detection* x : det_of[src]) {
        Detection c = *x;
        c.image_id = img;
        d.push_back(c);
      }
    }
    std::sort(d.begin(), d.end(), [](const Detection& a, const Detection& b2) {
      return a.image_id != b2.image_id ? a.image_id < b2.image_id : a.id < b2.id;
    });
    for (std::size_t i = 0; i < d.size(); ++i) d[i].id = static_cast<std::int64_t>(i) + 1;
    const CocoEvalResult r = evaluate_coco(g, d, o);
    for (int i = 0; i < 12; ++i)
      if (r.stats[static_cast<std::size_t>(i)] >= 0)
        stats[static_cast<std::size_t>(i)].push_back(r.stats[static_cast<std::size_t>(i)]);
    for (std::size_t k = 0; k < K; ++k)
      if (r.per_category_ap[k] >= 0) ap[k].push_back(r.per_category_ap[k]);
  }
  for (int i = 0; i < 12; ++i)
    out.stats_ci95[static_cast<std::size_t>(i)] = percentile_interval(stats[static_cast<std::size_t>(i)]);
  for (std::size_t k = 0; k < K; ++k) out.per_category_ap_ci95.push_back(percentile_interval(ap[k]));
  return out;
}

}  // namespace sarbench::datasets
