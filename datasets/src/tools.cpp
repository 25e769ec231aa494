#include "sarbench/datasets/tools.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "sarbench/core/error.hpp"
#include "sarbench/core/rng.hpp"

namespace sarbench::datasets {

std::vector<Split> split_images(const CocoGroundTruth& gt, const std::vector<double>& ratios,
                                std::uint64_t seed, std::vector<std::string> names) {
  if (ratios.empty()) throw UsageError("--ratios", "give at least one ratio");
  double sum = 0;
  for (const double r : ratios) {
    if (!(r > 0)) throw UsageError("--ratios", "every ratio must be positive");
    sum += r;
  }
  if (std::abs(sum - 1) > 1e-6)
    throw UsageError("--ratios", "the ratios sum to " + std::to_string(sum) + "; expected 1");
  if (names.empty()) {
    if (ratios.size() <= 3) {
      const char* d[3] = {"train", "val", "test"};
      for (std::size_t i = 0; i < ratios.size(); ++i) names.emplace_back(d[i]);
    } else {
      for (std::size_t i = 0; i < ratios.size(); ++i) names.push_back("split" + std::to_string(i));
    }
  }
  if (names.size() != ratios.size()) throw UsageError("--names", "give one name per ratio");
  std::set<std::int64_t> with;
  for (const auto& a : gt.annotations)
    if (!a.iscrowd) with.insert(a.image_id);
  std::vector<std::int64_t> strata[2];
  for (const std::int64_t id : gt.image_ids) strata[with.count(id) ? 0 : 1].push_back(id);
  std::vector<Split> out(ratios.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i].name = names[i];
  Rng rng(seed);
  for (int s = 0; s < 2; ++s) {  // stratum 0: images with objects, then 1: without
    std::vector<std::int64_t>& v = strata[s];
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.below(i)]);
    // Largest remainder: floor shares, then one more to the largest fractional parts (ties: first split).
    const double n = static_cast<double>(v.size());
    std::vector<std::size_t> count(ratios.size());
    std::vector<std::pair<double, std::size_t>> rest;
    std::size_t given = 0;
    for (std::size_t i = 0; i < ratios.size(); ++i) {
      const double exact = n * ratios[i];
      count[i] = static_cast<std::size_t>(std::floor(exact + 1e-9));
      given += count[i];
      rest.emplace_back(exact - static_cast<double>(count[i]), i);
    }
    std::stable_sort(rest.begin(), rest.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    for (std::size_t k = 0; given < v.size(); ++k, ++given) ++count[rest[k % rest.size()].second];
    std::size_t at = 0;
    for (std::size_t i = 0; i < ratios.size(); ++i)
      for (std::size_t k = 0; k < count[i]; ++k, ++at) {
        out[i].images.push_back(v[at]);
        ++(s == 0 ? out[i].with_objects : out[i].without_objects);
      }
  }
  const auto file_of = [&](std::int64_t id) {
    const auto f = gt.image_files.find(id);
    return f == gt.image_files.end() ? std::to_string(id) : f->second;
  };
  for (Split& sp : out)
    std::sort(sp.images.begin(), sp.images.end(), [&](std::int64_t a, std::int64_t b) {
      const std::string fa = file_of(a), fb = file_of(b);
      return fa != fb ? fa < fb : a < b;
    });
  return out;
}

DatasetStats dataset_stats(const CocoGroundTruth& gt) {
  DatasetStats s;
  s.images = static_cast<std::int64_t>(gt.image_ids.size());
  s.annotations = static_cast<std::int64_t>(gt.annotations.size());
  s.size_edges = {0, 8, 16, 32, 64, 96, 128, 256, std::numeric_limits<double>::infinity()};
  s.size_counts.assign(s.size_edges.size() - 1, 0);
  std::map<std::int64_t, ClassStats> per;
  for (const std::int64_t c : gt.category_ids) {
    ClassStats cs;
    cs.category_id = c;
    cs.name = gt.category_names.count(c) ? gt.category_names.at(c) : std::to_string(c);
    per.emplace(c, cs);
  }
  std::map<std::int64_t, std::set<std::int64_t>> images_of;
  std::set<std::int64_t> with;
  std::vector<double> sides, relative;
  for (const GtAnnotation& a : gt.annotations) {
    s.crowd += a.iscrowd;
    s.difficult += a.difficult;
    with.insert(a.image_id);
    const double area = a.bbox.w * a.bbox.h, side = std::sqrt(area);
    sides.push_back(side);
    if (const auto z = gt.image_sizes.find(a.image_id); z != gt.image_sizes.end() && z->second.first > 0)
      relative.push_back(std::sqrt(area / (static_cast<double>(z->second.first) * z->second.second)));
    const bool small = area < 32.0 * 32.0;
    s.small += small;
    s.medium += !small && area < 96.0 * 96.0;
    s.large += area >= 96.0 * 96.0;
    for (std::size_t b = 0; b + 1 < s.size_edges.size(); ++b)
      if (side >= s.size_edges[b] && side < s.size_edges[b + 1]) ++s.size_counts[b];
    auto it = per.find(a.category_id);
    if (it == per.end()) continue;
    ++it->second.boxes;
    it->second.small += small;
    images_of[a.category_id].insert(a.image_id);
  }
  for (auto& [c, cs] : per) {
    cs.images = static_cast<std::int64_t>(images_of[c].size());
    s.classes.push_back(cs);
  }
  s.images_without_objects = s.images - static_cast<std::int64_t>(with.size());
  const auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
  };
  s.median_box_side = median(sides);
  s.median_relative_side = median(relative);
  std::map<std::array<int, 2>, std::int64_t> sizes;
  for (const auto& [id, wh] : gt.image_sizes) ++sizes[{wh.first, wh.second}];
  for (const auto& [wh, n] : sizes) s.image_sizes.emplace_back(wh, n);
  std::stable_sort(s.image_sizes.begin(), s.image_sizes.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  return s;
}

}  // namespace sarbench::datasets
