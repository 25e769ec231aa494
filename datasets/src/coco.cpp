#include "sarbench/datasets/coco.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>
#include <unordered_map>

#include <tbb/parallel_for.h>

#include "numeric.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/core/rng.hpp"

namespace sarbench::datasets {
namespace {

using detail::coco_iou;
using detail::linspace;

}  // namespace

const std::array<const char*, 12>& coco_stat_names() {
  static const std::array<const char*, 12> n = {"AP",  "AP50", "AP75",  "AP_small", "AP_medium", "AP_large",
                                                "AR1", "AR10", "AR100", "AR_small", "AR_medium", "AR_large"};
  return n;
}

namespace {

// The ground truths and detections of each cell (category k, image i), k-major, in compressed rows: in file
// order (for detections = id order); cells of unknown images or categories are left out.
struct CellRows {
  std::vector<std::size_t> g_off, d_off;
  std::vector<std::uint32_t> g_idx, d_idx;
};

CellRows cell_rows(const CocoGroundTruth& gt, const std::vector<Detection>& dets) {
  const int I = static_cast<int>(gt.image_ids.size()), K = static_cast<int>(gt.category_ids.size());
  std::unordered_map<std::int64_t, int> img_index, cat_index;
  for (int i = 0; i < I; ++i) img_index.emplace(gt.image_ids[static_cast<std::size_t>(i)], i);
  for (int k = 0; k < K; ++k) cat_index.emplace(gt.category_ids[static_cast<std::size_t>(k)], k);
  const std::size_t cells = static_cast<std::size_t>(K) * I;
  const auto cell_of = [&](std::int64_t image, std::int64_t category) -> std::int64_t {
    const auto ci = cat_index.find(category);
    const auto ii = img_index.find(image);
    if (ci == cat_index.end() || ii == img_index.end()) return -1;
    return static_cast<std::int64_t>(ci->second) * I + ii->second;
  };
  const auto compress = [&](const auto& items, std::vector<std::size_t>& offsets,
                            std::vector<std::uint32_t>& index) {
    std::vector<std::int64_t> cell(items.size());
    offsets.assign(cells + 1, 0);
    for (std::size_t n = 0; n < items.size(); ++n) {
      cell[n] = cell_of(items[n].image_id, items[n].category_id);
      if (cell[n] >= 0) ++offsets[static_cast<std::size_t>(cell[n]) + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) offsets[c + 1] += offsets[c];
    index.resize(offsets[cells]);
    std::vector<std::size_t> fill(offsets.begin(), offsets.end() - 1);
    for (std::size_t n = 0; n < items.size(); ++n)
      if (cell[n] >= 0) index[fill[static_cast<std::size_t>(cell[n])]++] = static_cast<std::uint32_t>(n);
  };
  CellRows rows;
  compress(gt.annotations, rows.g_off, rows.g_idx);
  compress(dets, rows.d_off, rows.d_idx);
  return rows;
}

// One category's detections as accumulate concatenates them: images in id order, each image's detections
// in stable score order truncated to maxDets[-1]; `rank` is the position in its image. Per detection and
// (area, threshold): bit 0 matched (a non-zero match id), bit 1 ignored; `raw` holds them image by image
// as [A][T][D].
struct CategoryMatches {
  struct Span {
    std::size_t begin, count, raw;
  };
  std::vector<double> score;
  std::vector<int> rank;
  std::vector<std::uint8_t> raw;
  std::vector<Span> spans;
  std::vector<std::int64_t> npig;  ///< per area range: the ground truths not ignored
  bool any = false;
};

// pycocotools' evaluateImg for the images of one category, with its buffers kept from image to image.
class ImageMatcher {
 public:
  ImageMatcher(const CocoGroundTruth& gt, const std::vector<Detection>& dets, const CocoEvalOptions& o,
               const std::vector<double>& thr, const CellRows& rows)
      : gt_(gt), dets_(dets), o_(o), thr_(thr), rows_(rows) {}

  // Cell c's detections matched to its ground truths at every area range and threshold, into `out`.
  void match(std::size_t c, CategoryMatches& out) {
    g0_ = rows_.g_off[c];
    G_ = rows_.g_off[c + 1] - g0_;
    const std::size_t d0 = rows_.d_off[c], D_all = rows_.d_off[c + 1] - d0;
    if (G_ == 0 && D_all == 0) return;
    out.any = true;
    d_sorted_.assign(rows_.d_idx.begin() + static_cast<std::ptrdiff_t>(d0),
                     rows_.d_idx.begin() + static_cast<std::ptrdiff_t>(d0 + D_all));
    std::stable_sort(d_sorted_.begin(), d_sorted_.end(),
                     [&](std::uint32_t x, std::uint32_t y) { return dets_[x].score > dets_[y].score; });
    if (static_cast<int>(d_sorted_.size()) > o_.max_dets.back())
      d_sorted_.resize(static_cast<std::size_t>(o_.max_dets.back()));
    D_ = d_sorted_.size();
    ious_.resize(D_ * G_);
    for (std::size_t dd = 0; dd < D_; ++dd)
      for (std::size_t gg = 0; gg < G_; ++gg) {
        const GtAnnotation& g = annotation(gg);
        ious_[dd * G_ + gg] = coco_iou(dets_[d_sorted_[dd]].bbox, g.bbox, g.iscrowd);
      }
    const int A = static_cast<int>(o_.area_ranges.size()), T = static_cast<int>(thr_.size());
    img_flags_.assign(static_cast<std::size_t>(A) * T * D_, 0);
    for (int a = 0; a < A; ++a) match_area(a, out.npig[static_cast<std::size_t>(a)]);
    out.spans.push_back({out.score.size(), D_, out.raw.size()});
    out.raw.insert(out.raw.end(), img_flags_.begin(), img_flags_.end());
    for (std::size_t dd = 0; dd < D_; ++dd) {
      out.score.push_back(dets_[d_sorted_[dd]].score);
      out.rank.push_back(static_cast<int>(dd));
    }
  }

 private:
  const GtAnnotation& annotation(std::size_t gg) const { return gt_.annotations[rows_.g_idx[g0_ + gg]]; }

  // One area range: ground truths outside it (and crowds, difficult ones when asked) are ignored and sorted
  // last; each detection, best score first, takes the unmatched ground truth of highest IoU >= the
  // threshold, preferring ones not ignored; unmatched detections outside the range are ignored.
  void match_area(int a, std::int64_t& npig) {
    const auto& rng = o_.area_ranges[static_cast<std::size_t>(a)];
    const std::size_t G = G_, D = D_, T = thr_.size();
    ig_.resize(G);
    for (std::size_t n = 0; n < G; ++n) {
      const GtAnnotation& g = annotation(n);
      ig_[n] = g.iscrowd || (o_.ignore_difficult && g.difficult) || g.area < rng[0] || g.area > rng[1];
      npig += ig_[n] == 0;
    }
    g_order_.resize(G);
    std::iota(g_order_.begin(), g_order_.end(), 0);
    std::stable_sort(g_order_.begin(), g_order_.end(),
                     [&](std::size_t x, std::size_t y) { return ig_[x] < ig_[y]; });
    gtm_.assign(T * G, 0);
    std::uint8_t* f = img_flags_.data() + static_cast<std::size_t>(a) * T * D;
    // Raw pointers in the hot loop: the byte stores would otherwise make the compiler reload every vector.
    const GtAnnotation* ann = gt_.annotations.data();
    const std::uint32_t* gi = rows_.g_idx.data() + g0_;
    const std::size_t* order = g_order_.data();
    const char* ig = ig_.data();
    char* gtm = gtm_.data();
    const double* ious = ious_.data();
    if (D > 0 && G > 0)
      for (std::size_t t = 0; t < T; ++t)
        for (std::size_t dd = 0; dd < D; ++dd) {
          double best = std::min(thr_[t], 1 - 1e-10);
          std::ptrdiff_t m = -1;
          for (std::size_t gg = 0; gg < G; ++gg) {
            const std::size_t go = order[gg];
            if (gtm[t * G + gg] && !ann[gi[go]].iscrowd) continue;
            if (m > -1 && ig[order[static_cast<std::size_t>(m)]] == 0 && ig[go] == 1) break;
            const double v = ious[dd * G + go];
            if (v < best) continue;
            best = v;
            m = static_cast<std::ptrdiff_t>(gg);
          }
          if (m == -1) continue;
          const std::size_t mo = order[static_cast<std::size_t>(m)];
          // Quirk: the match is stored as the annotation id, and 0 means "unmatched".
          const bool matched = ann[gi[mo]].id != 0 || o_.fix_zero_annotation_id;
          f[t * D + dd] = static_cast<std::uint8_t>((matched ? 1 : 0) | (ig[mo] ? 2 : 0));
          gtm[t * G + static_cast<std::size_t>(m)] = 1;
        }
    for (std::size_t dd = 0; dd < D; ++dd) {
      const Detection& d = dets_[d_sorted_[dd]];
      if (d.area >= rng[0] && d.area <= rng[1]) continue;
      for (std::size_t t = 0; t < T; ++t) {
        std::uint8_t& x = f[t * D + dd];
        if (!(x & 1)) x |= 2;  // unmatched and outside the area range: ignored
      }
    }
  }

  const CocoGroundTruth& gt_;
  const std::vector<Detection>& dets_;
  const CocoEvalOptions& o_;
  const std::vector<double>& thr_;
  const CellRows& rows_;
  std::size_t g0_ = 0, G_ = 0, D_ = 0;
  std::vector<std::uint32_t> d_sorted_;
  std::vector<char> ig_, gtm_;
  std::vector<std::size_t> g_order_;
  std::vector<double> ious_;
  std::vector<std::uint8_t> img_flags_;
};

// pycocotools' accumulate for category k: one stable sort by score; smaller maxDets take the subsequence
// of lower ranks, which a stable sort of their own concatenation orders the same way. Fills res's precision
// and recall of k.
void accumulate_category(const CategoryMatches& cm, int k, const CocoEvalOptions& o, CocoEvalResult& res) {
  const int T = res.T, R = res.R, K = res.K, A = res.A, M = res.M;
  const double eps = std::numeric_limits<double>::epsilon();  // np.spacing(1)
  const std::size_t n = cm.score.size();
  std::vector<std::uint8_t> flags(static_cast<std::size_t>(A) * T * n, 0);  // [A][T][n]
  for (const CategoryMatches::Span& span : cm.spans)
    for (int at = 0; at < A * T; ++at)
      std::copy_n(cm.raw.data() + span.raw + static_cast<std::size_t>(at) * span.count, span.count,
                  flags.data() + static_cast<std::size_t>(at) * n + span.begin);
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t x, std::uint32_t y) { return cm.score[x] > cm.score[y]; });
  std::vector<double> rc, pr;
  for (int a = 0; a < A; ++a) {
    const std::int64_t npig = cm.npig[static_cast<std::size_t>(a)];
    if (npig == 0) continue;
    for (int m = 0; m < M; ++m) {
      const int max_det = o.max_dets[static_cast<std::size_t>(m)];
      for (int t = 0; t < T; ++t) {
        const std::uint8_t* f = flags.data() + (static_cast<std::size_t>(a) * T + t) * n;
        rc.clear();
        pr.clear();
        double tp = 0, fp = 0;
        for (const std::uint32_t j : order) {
          if (cm.rank[j] >= max_det) continue;
          const bool ignored = f[j] & 2, matched = f[j] & 1;
          tp += matched && !ignored;
          fp += !matched && !ignored;
          rc.push_back(tp / static_cast<double>(npig));
          pr.push_back(tp / (fp + tp + eps));
        }
        const std::size_t nd = rc.size();
        res.recall[((static_cast<std::size_t>(t) * K + k) * A + a) * M + m] = nd ? rc[nd - 1] : 0.0;
        for (std::size_t q = nd; q-- > 1;)
          if (pr[q] > pr[q - 1]) pr[q - 1] = pr[q];
        for (int r = 0; r < R; ++r) {
          // searchsorted 'left'; thresholds beyond the last recall stay 0 (pycocotools' IndexError)
          const auto it =
              std::lower_bound(rc.begin(), rc.end(), res.recall_thresholds[static_cast<std::size_t>(r)]);
          res.precision[(((static_cast<std::size_t>(t) * R + r) * K + k) * A + a) * M + m] =
              it == rc.end() ? 0.0 : pr[static_cast<std::size_t>(it - rc.begin())];
        }
      }
    }
  }
}

// The mean of the defined (> -1) precisions (ap) or recalls at IoU `iou_thr` (-1: all), area range `area`
// and maxDets `max_dets`; -1 when none is defined or the area or maxDets is not evaluated.
double summarize(const CocoEvalResult& res, const CocoEvalOptions& o, bool ap, double iou_thr,
                 const std::string& area, int max_dets) {
  const auto a_it = std::find(o.area_labels.begin(), o.area_labels.end(), area);
  const auto m_it = std::find(o.max_dets.begin(), o.max_dets.end(), max_dets);
  if (a_it == o.area_labels.end() || m_it == o.max_dets.end()) return -1.0;
  const int a = static_cast<int>(a_it - o.area_labels.begin()),
            m = static_cast<int>(m_it - o.max_dets.begin());
  double sum = 0;
  std::int64_t n = 0;
  const auto add = [&](double v) {
    if (v > -1) {
      sum += v;
      ++n;
    }
  };
  for (int t = 0; t < res.T; ++t) {
    if (iou_thr >= 0 && res.iou_thresholds[static_cast<std::size_t>(t)] != iou_thr) continue;
    for (int k = 0; k < res.K; ++k) {
      if (ap) {
        for (int r = 0; r < res.R; ++r) add(res.precision_at(t, r, k, a, m));
      } else {
        add(res.recall_at(t, k, a, m));
      }
    }
  }
  return n ? sum / static_cast<double>(n) : -1.0;
}

// pycocotools' twelve: AP at IoU .50:.95, .50, .75, then by area; AR at three maxDets, then by area; and
// each category's AP@[.50:.95] (area all, last maxDets).
void summarize_all(const CocoEvalOptions& o, CocoEvalResult& res) {
  const int md2 = o.max_dets.size() > 2 ? o.max_dets[2] : o.max_dets.back();
  res.stat_max_dets = {o.fix_stat0_max_dets ? o.max_dets.back() : 100,
                       md2,
                       md2,
                       md2,
                       md2,
                       md2,
                       o.max_dets[0],
                       o.max_dets.size() > 1 ? o.max_dets[1] : o.max_dets.back(),
                       md2,
                       md2,
                       md2,
                       md2};
  const double stat_iou[12] = {-1, 0.5, 0.75, -1, -1, -1, -1, -1, -1, -1, -1, -1};
  const char* stat_area[12] = {"all", "all", "all", "small", "medium", "large",
                               "all", "all", "all", "small", "medium", "large"};
  for (std::size_t i = 0; i < 12; ++i)
    res.stats[i] = summarize(res, o, i < 6, stat_iou[i], stat_area[i], res.stat_max_dets[i]);
  const auto all = std::find(o.area_labels.begin(), o.area_labels.end(), "all");
  const int aa = all == o.area_labels.end() ? -1 : static_cast<int>(all - o.area_labels.begin()),
            mm = res.M - 1;
  for (int k = 0; k < res.K; ++k) {
    double sum = 0;
    std::int64_t n = 0;
    for (int t = 0; t < res.T; ++t)
      for (int r = 0; r < res.R; ++r) {
        const double v = aa >= 0 ? res.precision_at(t, r, k, aa, mm) : -1;
        if (v > -1) {
          sum += v;
          ++n;
        }
      }
    res.per_category_ap.push_back(n ? sum / static_cast<double>(n) : -1.0);
  }
}

}  // namespace

CocoEvalResult evaluate_coco(const CocoGroundTruth& gt, const std::vector<Detection>& dets,
                             const CocoEvalOptions& o) {
  CocoEvalResult res;
  res.iou_thresholds = o.iou_thresholds.empty() ? linspace(0.5, 0.95, 10) : o.iou_thresholds;
  res.recall_thresholds = linspace(0.0, 1.0, 101);
  res.T = static_cast<int>(res.iou_thresholds.size());
  res.R = 101;
  res.K = static_cast<int>(gt.category_ids.size());
  res.A = static_cast<int>(o.area_ranges.size());
  res.M = static_cast<int>(o.max_dets.size());
  res.precision.assign(static_cast<std::size_t>(res.T) * res.R * res.K * res.A * res.M, -1.0);
  res.recall.assign(static_cast<std::size_t>(res.T) * res.K * res.A * res.M, -1.0);
  for (const GtAnnotation& g : gt.annotations)
    if (g.id == 0) res.zero_annotation_id_seen = true;
  const CellRows rows = cell_rows(gt, dets);
  const std::size_t I = gt.image_ids.size();
  // One category: evaluateImg for every (area, image), then accumulate for every (area, maxDets).
  tbb::parallel_for(0, res.K, [&](int k) {
    ImageMatcher matcher(gt, dets, o, res.iou_thresholds, rows);
    CategoryMatches cm;
    cm.npig.assign(static_cast<std::size_t>(res.A), 0);
    for (std::size_t i = 0; i < I; ++i) matcher.match(static_cast<std::size_t>(k) * I + i, cm);
    if (cm.any) accumulate_category(cm, k, o, res);
  });
  summarize_all(o, res);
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
