#include "sarbench/datasets/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>

#include "numeric.hpp"

namespace sarbench::datasets {
namespace {

struct ByImage {
  std::map<std::int64_t, std::vector<const GtAnnotation*>> gt;
  std::map<std::int64_t, std::vector<const Detection*>> dets;
};

ByImage group(const CocoGroundTruth& gt, const std::vector<Detection>& dets) {
  ByImage g;
  for (const auto& a : gt.annotations) g.gt[a.image_id].push_back(&a);
  for (const auto& d : dets) g.dets[d.image_id].push_back(&d);
  for (auto& [id, v] : g.dets)
    std::stable_sort(v.begin(), v.end(),
                     [](const Detection* a, const Detection* b) { return a->score > b->score; });
  return g;
}

// numpy.interp(x, xp, fp, left, right) for increasing xp (ties allowed).
double interp(double x, const std::vector<double>& xp, const std::vector<double>& fp, double left,
              double right) {
  const std::size_t n = xp.size();
  if (n == 0) return left;
  if (x < xp[0]) return left;
  if (x > xp[n - 1]) return right;
  if (x == xp[n - 1]) return fp[n - 1];
  const std::size_t j = static_cast<std::size_t>(std::upper_bound(xp.begin(), xp.end(), x) - xp.begin()) - 1;
  const double slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]);
  return slope * (x - xp[j]) + fp[j];
}

using detail::linspace;

// Ultralytics' compute_ap, method "interp": 101-point trapezoidal integration of the precision envelope.
double compute_ap(const std::vector<double>& recall, const std::vector<double>& precision) {
  std::vector<double> mrec{0.0}, mpre{1.0};
  mrec.insert(mrec.end(), recall.begin(), recall.end());
  mpre.insert(mpre.end(), precision.begin(), precision.end());
  mrec.push_back(1.0);
  mpre.push_back(0.0);
  for (std::size_t i = mpre.size() - 1; i-- > 0;) mpre[i] = std::max(mpre[i], mpre[i + 1]);
  const std::vector<double> x = linspace(0, 1, 101);
  double ap = 0, prev = interp(x[0], mrec, mpre, mpre.front(), mpre.back());
  for (std::size_t i = 1; i < x.size(); ++i) {
    const double y = interp(x[i], mrec, mpre, mpre.front(), mpre.back());
    ap += (x[i] - x[i - 1]) * (y + prev) / 2;
    prev = y;
  }
  return ap;
}

// Ultralytics' smooth(y, f): a box filter of round(len * f * 2) // 2 + 1 points, the ends padded.
std::vector<double> smooth(const std::vector<double>& y, double f) {
  const int nf = static_cast<int>(std::round(static_cast<double>(y.size()) * f * 2)) / 2 + 1;
  const int half = nf / 2;
  std::vector<double> padded(static_cast<std::size_t>(half), y.front());
  padded.insert(padded.end(), y.begin(), y.end());
  padded.insert(padded.end(), static_cast<std::size_t>(half), y.back());
  std::vector<double> out(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    double s = 0;
    for (int k = 0; k < nf; ++k) s += padded[i + static_cast<std::size_t>(k)] * (1.0 / nf);
    out[i] = s;
  }
  return out;
}

}  // namespace

double box_iou(const Box& a, const Box& b) {
  return detail::coco_iou(a, b, false);
}

namespace {

// Every prediction with its correctness at each IoU threshold (bit t), in image then confidence order.
struct Predictions {
  std::vector<double> conf;
  std::vector<std::int64_t> cls;
  std::vector<std::uint16_t> correct;
};

// The validator's class-masked IoU matrix [ground truth][detection] (no +1, eps 1e-7).
std::vector<double> class_masked_iou(const std::vector<const GtAnnotation*>& g,
                                     const std::vector<const Detection*>& ds) {
  std::vector<double> iou(g.size() * ds.size());
  for (std::size_t i = 0; i < g.size(); ++i)
    for (std::size_t j = 0; j < ds.size(); ++j) {
      const Box& a = g[i]->bbox;
      const Box& b = ds[j]->bbox;
      const double w = std::fmax(0.0, std::fmin(a.x + a.w, b.x + b.w) - std::fmax(a.x, b.x));
      const double h = std::fmax(0.0, std::fmin(a.y + a.h, b.y + b.h) - std::fmax(a.y, b.y));
      const double inter = w * h;
      iou[i * ds.size() + j] =
          g[i]->category_id == ds[j]->category_id ? inter / (a.w * a.h + b.w * b.h - inter + 1e-7) : 0.0;
    }
  return iou;
}

struct Pair {
  std::size_t g, d;
  double iou;
};

// The validator's match at threshold `thr`: the pairs with IoU >= thr sorted by IoU descending, unique per
// detection, then (in detection order) unique per ground truth.
void match_at(const std::vector<double>& iou, std::size_t G, std::size_t D, double thr,
              std::vector<Pair>& pairs) {
  pairs.clear();
  for (std::size_t i = 0; i < G; ++i)  // np.nonzero: row-major (ground truth, detection)
    for (std::size_t j = 0; j < D; ++j)
      if (iou[i * D + j] >= thr) pairs.push_back({i, j, iou[i * D + j]});
  if (pairs.size() <= 1) return;
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.iou > b.iou; });
  // unique per detection (the first = highest IoU), then ordered by detection index ...
  std::vector<Pair> by_det;
  std::vector<char> seen(D, 0);
  for (const Pair& p : pairs)
    if (!seen[p.d]) {
      seen[p.d] = 1;
      by_det.push_back(p);
    }
  std::sort(by_det.begin(), by_det.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  // ... then unique per ground truth: the first in detection order.
  std::vector<char> used(G, 0);
  pairs.clear();
  for (const Pair& p : by_det)
    if (!used[p.g]) {
      used[p.g] = 1;
      pairs.push_back(p);
    }
}

Predictions match_predictions(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                              const std::vector<double>& thresholds) {
  const ByImage by = group(gt, dets);
  Predictions out;
  std::vector<Pair> pairs;
  for (const auto& [image, ds] : by.dets) {
    std::vector<const GtAnnotation*> g;
    if (const auto it = by.gt.find(image); it != by.gt.end())
      for (const GtAnnotation* a : it->second)
        if (!a->iscrowd && !a->difficult) g.push_back(a);
    const std::size_t base = out.conf.size();
    for (const Detection* d : ds) {
      out.conf.push_back(d->score);
      out.cls.push_back(d->category_id);
      out.correct.push_back(0);
    }
    if (g.empty()) continue;
    const std::vector<double> iou = class_masked_iou(g, ds);
    for (std::size_t t = 0; t < thresholds.size(); ++t) {
      match_at(iou, g.size(), ds.size(), thresholds[t], pairs);
      for (const Pair& p : pairs) out.correct[base + p.d] |= static_cast<std::uint16_t>(1u << t);
    }
  }
  return out;
}

// ap_per_class for class uc (its predictions in descending confidence `order`): AP at every threshold, and
// the precision and recall curves at the first on the confidence grid x.
void class_curves(const Predictions& pred, const std::vector<std::size_t>& order, std::size_t T,
                  const std::vector<double>& x, UltralyticsClass& uc, std::vector<double>& pc,
                  std::vector<double>& rc) {
  std::vector<double> cf;
  std::vector<std::uint16_t> tp;
  for (const std::size_t i : order)
    if (pred.cls[i] == uc.category_id) {
      cf.push_back(-pred.conf[i]);
      tp.push_back(pred.correct[i]);
    }
  uc.predictions = static_cast<std::int64_t>(cf.size());
  pc.assign(x.size(), 0.0);
  rc.assign(x.size(), 0.0);
  if (cf.empty()) return;
  std::vector<double> ap(T);
  for (std::size_t t = 0; t < T; ++t) {
    std::vector<double> recall(cf.size()), precision(cf.size());
    double tpc = 0, fpc = 0;
    for (std::size_t n = 0; n < cf.size(); ++n) {
      const bool ok = (tp[n] >> t) & 1u;
      tpc += ok;
      fpc += !ok;
      recall[n] = tpc / (static_cast<double>(uc.labels) + 1e-16);
      precision[n] = tpc / (tpc + fpc);
    }
    if (t == 0)
      for (std::size_t k = 0; k < x.size(); ++k) {
        rc[k] = interp(-x[k], cf, recall, 0.0, recall.back());
        pc[k] = interp(-x[k], cf, precision, 1.0, precision.back());
      }
    ap[t] = compute_ap(recall, precision);
  }
  uc.ap50 = ap[0];
  uc.ap50_95 = std::accumulate(ap.begin(), ap.end(), 0.0) / static_cast<double>(T);
}

// P, R and F1 of every class at the confidence of the highest smoothed mean F1, and the class means.
void at_best_f1(const std::vector<double>& x, const std::vector<std::vector<double>>& p_curve,
                const std::vector<std::vector<double>>& r_curve, UltralyticsResult& res) {
  const std::size_t nc = res.classes.size();
  std::vector<double> f1_mean(x.size(), 0.0);
  for (std::size_t k = 0; k < x.size(); ++k) {
    for (std::size_t c = 0; c < nc; ++c)
      f1_mean[k] += 2 * p_curve[c][k] * r_curve[c][k] / (p_curve[c][k] + r_curve[c][k] + 1e-16);
    f1_mean[k] /= static_cast<double>(nc);
  }
  const std::vector<double> sm = smooth(f1_mean, 0.1);
  const std::size_t best = static_cast<std::size_t>(std::max_element(sm.begin(), sm.end()) - sm.begin());
  res.best_confidence = x[best];
  for (std::size_t c = 0; c < nc; ++c) {
    UltralyticsClass& uc = res.classes[c];
    uc.precision = p_curve[c][best];
    uc.recall = r_curve[c][best];
    uc.f1 = 2 * uc.precision * uc.recall / (uc.precision + uc.recall + 1e-16);
    uc.tp = std::round(uc.recall * static_cast<double>(uc.labels));
    uc.fp = std::round(uc.tp / (uc.precision + 1e-16) - uc.tp);
    res.precision += uc.precision / static_cast<double>(nc);
    res.recall += uc.recall / static_cast<double>(nc);
    res.f1 += uc.f1 / static_cast<double>(nc);
    res.map50 += uc.ap50 / static_cast<double>(nc);
    res.map50_95 += uc.ap50_95 / static_cast<double>(nc);
  }
}

}  // namespace

UltralyticsResult evaluate_ultralytics(const CocoGroundTruth& gt, const std::vector<Detection>& dets) {
  UltralyticsResult res;
  res.iou_thresholds = linspace(0.5, 0.95, 10);
  std::unordered_map<std::int64_t, std::int64_t> labels;  // per category, crowd and difficult left out
  for (const auto& a : gt.annotations)
    if (!a.iscrowd && !a.difficult) ++labels[a.category_id];
  const Predictions pred = match_predictions(gt, dets, res.iou_thresholds);
  // ap_per_class: predictions by confidence, descending (stable).
  std::vector<std::size_t> order(pred.conf.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return pred.conf[a] > pred.conf[b]; });
  const std::vector<double> x = linspace(0, 1, 1000);
  std::vector<std::vector<double>> p_curve, r_curve;
  for (const std::int64_t c : gt.category_ids) {
    const auto nl = labels.find(c);
    if (nl == labels.end() || nl->second == 0) continue;
    UltralyticsClass uc;
    uc.category_id = c;
    uc.name = gt.category_names.count(c) ? gt.category_names.at(c) : std::to_string(c);
    uc.labels = nl->second;
    p_curve.emplace_back();
    r_curve.emplace_back();
    class_curves(pred, order, res.iou_thresholds.size(), x, uc, p_curve.back(), r_curve.back());
    res.classes.push_back(uc);
  }
  if (!res.classes.empty()) at_best_f1(x, p_curve, r_curve, res);
  return res;
}

ThresholdResult evaluate_at_threshold(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                                      double confidence, double iou_threshold, int max_false_positives) {
  ThresholdResult res;
  res.confidence = confidence;
  res.iou = iou_threshold;
  const ByImage by = group(gt, dets);
  std::map<std::int64_t, Counts> per;
  for (const std::int64_t c : gt.category_ids) per[c];
  for (const std::int64_t image : gt.image_ids) {
    std::vector<const GtAnnotation*> g;
    if (const auto it = by.gt.find(image); it != by.gt.end()) g = it->second;
    std::vector<const Detection*> d;
    if (const auto it = by.dets.find(image); it != by.dets.end())
      for (const Detection* x : it->second)
        if (x->score >= confidence && per.count(x->category_id)) d.push_back(x);
    std::vector<char> used(g.size(), 0);
    ImageErrors err;
    err.image_id = image;
    for (const Detection* x : d) {  // already in stable score order
      double best = iou_threshold;
      std::ptrdiff_t m = -1;
      bool ignored = false;
      for (std::size_t i = 0; i < g.size(); ++i) {
        if (g[i]->category_id != x->category_id || used[i]) continue;
        const double v = box_iou(x->bbox, g[i]->bbox);
        if (v < iou_threshold) continue;
        if (g[i]->iscrowd || g[i]->difficult) {
          ignored = true;
          continue;
        }
        if (v >= best) {
          best = v;
          m = static_cast<std::ptrdiff_t>(i);
        }
      }
      if (m >= 0) {
        used[static_cast<std::size_t>(m)] = 1;
        ++per[x->category_id].tp;
        continue;
      }
      if (ignored) continue;
      ++per[x->category_id].fp;
      ++err.false_positives_total;
      if (static_cast<int>(err.false_positives.size()) >= max_false_positives) continue;
      FalsePositive fp;
      fp.detection = *x;
      bool same_class_overlap = false;
      for (const GtAnnotation* a : g) {
        const double v = box_iou(x->bbox, a->bbox);
        if (a->category_id == x->category_id && v >= iou_threshold) same_class_overlap = true;
        if (v > fp.best_iou) {
          fp.best_iou = v;
          fp.best_category_id = a->category_id;
        }
      }
      fp.kind = same_class_overlap                                                      ? "duplicate"
                : fp.best_iou >= iou_threshold && fp.best_category_id != x->category_id ? "wrong_class"
                : fp.best_iou >= 0.1                                                    ? "poor_localisation"
                                                                                        : "background";
      err.false_positives.push_back(fp);
    }
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (used[i] || g[i]->iscrowd || g[i]->difficult || !per.count(g[i]->category_id)) continue;
      ++per[g[i]->category_id].fn;
      err.missed.push_back(*g[i]);
    }
    if (!err.missed.empty() || err.false_positives_total > 0) res.images.push_back(std::move(err));
  }
  for (const auto& [c, n] : per) {
    res.per_class.emplace_back(c, n);
    res.all.tp += n.tp;
    res.all.fp += n.fp;
    res.all.fn += n.fn;
  }
  return res;
}

}  // namespace sarbench::datasets
