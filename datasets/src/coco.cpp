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
  res.precision.assign(static_cast<std::size_t>(T) * R * K * A * M, -1.0);
  res.recall.assign(static_cast<std::size_t>(T) * K * A * M, -1.0);
  // Cells (category k, image i), k-major, in compressed rows: the ground truths in file order and the
  // detections in file order (= id order), later sorted by score.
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
  for (const GtAnnotation& g : gt.annotations)
    if (g.id == 0) res.zero_annotation_id_seen = true;
  std::vector<std::size_t> g_off, d_off;
  std::vector<std::uint32_t> g_idx, d_idx;
  compress(gt.annotations, g_off, g_idx);
  compress(dets, d_off, d_idx);
  const double eps = std::numeric_limits<double>::epsilon();  // np.spacing(1)

  // One category: evaluateImg for every (area, image), then accumulate for every (area, maxDets).
  const auto evaluate_category = [&](int k) {
    // The category's detections as accumulate concatenates them: images in id order, each image's
    // detections in stable score order truncated to maxDets[-1]; `rank` is the position in its image.
    std::vector<double> score;
    std::vector<int> rank;
    // Per detection and (area, threshold): bit 0 matched (a non-zero match id), bit 1 ignored. `raw` holds
    // them image by image as [A][T][D]; `flags` as [A][T][n] for the category's n detections.
    std::vector<std::uint8_t> raw, flags;
    std::vector<std::int64_t> npig(static_cast<std::size_t>(A), 0);
    bool any = false;
    struct Span {
      std::size_t begin, count, raw;
    };
    std::vector<Span> spans;
    std::vector<std::uint32_t> d_sorted;
    std::vector<char> ig, gtm;
    std::vector<std::size_t> g_order;
    std::vector<double> ious;
    std::vector<std::uint8_t> img_flags;
    for (int i = 0; i < I; ++i) {
      const std::size_t c = static_cast<std::size_t>(k) * I + i;
      const std::size_t g0 = g_off[c], G = g_off[c + 1] - g0, d0 = d_off[c], D_all = d_off[c + 1] - d0;
      if (G == 0 && D_all == 0) continue;
      any = true;
      d_sorted.assign(d_idx.begin() + static_cast<std::ptrdiff_t>(d0),
                      d_idx.begin() + static_cast<std::ptrdiff_t>(d0 + D_all));
      std::stable_sort(d_sorted.begin(), d_sorted.end(),
                       [&](std::uint32_t x, std::uint32_t y) { return dets[x].score > dets[y].score; });
      if (static_cast<int>(d_sorted.size()) > max_det_last)
        d_sorted.resize(static_cast<std::size_t>(max_det_last));
      const std::size_t D = d_sorted.size();
      ious.resize(D * G);
      for (std::size_t dd = 0; dd < D; ++dd)
        for (std::size_t gg = 0; gg < G; ++gg) {
          const GtAnnotation& g = gt.annotations[g_idx[g0 + gg]];
          ious[dd * G + gg] = coco_iou(dets[d_sorted[dd]].bbox, g.bbox, g.iscrowd);
        }
      img_flags.assign(static_cast<std::size_t>(A) * T * D, 0);
      for (int a = 0; a < A; ++a) {
        const auto& rng = o.area_ranges[static_cast<std::size_t>(a)];
        ig.resize(G);
        for (std::size_t n = 0; n < G; ++n) {
          const GtAnnotation& g = gt.annotations[g_idx[g0 + n]];
          ig[n] = g.iscrowd || (o.ignore_difficult && g.difficult) || g.area < rng[0] || g.area > rng[1];
          npig[static_cast<std::size_t>(a)] += ig[n] == 0;
        }
        g_order.resize(G);
        std::iota(g_order.begin(), g_order.end(), 0);
        std::stable_sort(g_order.begin(), g_order.end(),
                         [&](std::size_t x, std::size_t y) { return ig[x] < ig[y]; });
        gtm.assign(static_cast<std::size_t>(T) * G, 0);
        std::uint8_t* f = img_flags.data() + static_cast<std::size_t>(a) * T * D;
        if (D > 0 && G > 0)
          for (int t = 0; t < T; ++t)
            for (std::size_t dd = 0; dd < D; ++dd) {
              double best = std::min(thr[static_cast<std::size_t>(t)], 1 - 1e-10);
              std::ptrdiff_t m = -1;
              for (std::size_t gg = 0; gg < G; ++gg) {
                const std::size_t go = g_order[gg];
                const GtAnnotation& g = gt.annotations[g_idx[g0 + go]];
                if (gtm[static_cast<std::size_t>(t) * G + gg] && !g.iscrowd) continue;
                if (m > -1 && ig[g_order[static_cast<std::size_t>(m)]] == 0 && ig[go] == 1) break;
                const double v = ious[dd * G + go];
                if (v < best) continue;
                best = v;
                m = static_cast<std::ptrdiff_t>(gg);
              }
              if (m == -1) continue;
              const std::size_t mo = g_order[static_cast<std::size_t>(m)];
              // Quirk: the match is stored as the annotation id, and 0 means "unmatched".
              const bool matched = gt.annotations[g_idx[g0 + mo]].id != 0 || o.fix_zero_annotation_id;
              f[static_cast<std::size_t>(t) * D + dd] =
                  static_cast<std::uint8_t>((matched ? 1 : 0) | (ig[mo] ? 2 : 0));
              gtm[static_cast<std::size_t>(t) * G + static_cast<std::size_t>(m)] = 1;
            }
        for (std::size_t dd = 0; dd < D; ++dd) {
          const Detection& d = dets[d_sorted[dd]];
          if (d.area >= rng[0] && d.area <= rng[1]) continue;
          for (int t = 0; t < T; ++t) {
            std::uint8_t& x = f[static_cast<std::size_t>(t) * D + dd];
            if (!(x & 1)) x |= 2;  // unmatched and outside the area range: ignored
          }
        }
      }
      spans.push_back({score.size(), D, raw.size()});
      raw.insert(raw.end(), img_flags.begin(), img_flags.end());
      for (std::size_t dd = 0; dd < D; ++dd) {
        score.push_back(dets[d_sorted[dd]].score);
        rank.push_back(static_cast<int>(dd));
      }
    }
    if (!any) return;
    const std::size_t n = score.size();
    flags.assign(static_cast<std::size_t>(A) * T * n, 0);
    for (std::size_t s = 0; s < spans.size(); ++s) {
      const std::size_t D = spans[s].count;
      for (int at = 0; at < A * T; ++at)
        std::copy_n(raw.data() + spans[s].raw + static_cast<std::size_t>(at) * D, D,
                    flags.data() + static_cast<std::size_t>(at) * n + spans[s].begin);
    }
    // accumulate: one stable sort by score; smaller maxDets take the subsequence of lower ranks, which
    // a stable sort of their own concatenation orders the same way.
    std::vector<std::uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t x, std::uint32_t y) { return score[x] > score[y]; });
    std::vector<double> rc, pr;
    for (int a = 0; a < A; ++a) {
      if (npig[static_cast<std::size_t>(a)] == 0) continue;
      for (int m = 0; m < M; ++m) {
        const int max_det = o.max_dets[static_cast<std::size_t>(m)];
        for (int t = 0; t < T; ++t) {
          const std::uint8_t* f = flags.data() + (static_cast<std::size_t>(a) * T + t) * n;
          rc.clear();
          pr.clear();
          double tp = 0, fp = 0;
          for (const std::uint32_t j : order) {
            if (rank[j] >= max_det) continue;
            const bool ignored = f[j] & 2, matched = f[j] & 1;
            tp += matched && !ignored;
            fp += !matched && !ignored;
            rc.push_back(tp / static_cast<double>(npig[static_cast<std::size_t>(a)]));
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
  };
  tbb::parallel_for(0, K, evaluate_category);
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
  // pycocotools' twelve: AP at IoU .50:.95, .50, .75, then by area; AR at three maxDets, then by area.
  const double stat_iou[12] = {-1, 0.5, 0.75, -1, -1, -1, -1, -1, -1, -1, -1, -1};
  const char* stat_area[12] = {"all", "all", "all", "small", "medium", "large",
                               "all", "all", "all", "small", "medium", "large"};
  for (std::size_t i = 0; i < 12; ++i)
    res.stats[i] = summarize(i < 6, stat_iou[i], stat_area[i], res.stat_max_dets[i]);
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
