#pragma once
// Private helpers of the datasets library shared by the COCO and the Ultralytics metrics.

#include <cmath>
#include <vector>

#include "sarbench/datasets/coco.hpp"

namespace sarbench::datasets::detail {

/// numpy.linspace(start, stop, num) as numpy computes it: i * step + start, the last value set to stop.
inline std::vector<double> linspace(double start, double stop, int num) {
  std::vector<double> y(static_cast<std::size_t>(num));
  const double step = (stop - start) / (num - 1);
  for (int i = 0; i < num; ++i) y[static_cast<std::size_t>(i)] = static_cast<double>(i) * step + start;
  y.back() = stop;
  return y;
}

/// maskApi.c bbIou: continuous coordinates, no +1; a crowd ground truth's union is the detection's area.
inline double coco_iou(const Box& d, const Box& g, bool crowd) {
  const double w = std::fmin(d.w + d.x, g.w + g.x) - std::fmax(d.x, g.x);
  if (w <= 0) return 0;
  const double h = std::fmin(d.h + d.y, g.h + g.y) - std::fmax(d.y, g.y);
  if (h <= 0) return 0;
  const double i = w * h, da = d.w * d.h, ga = g.w * g.h;
  return i / (crowd ? da : da + ga - i);
}

}  // namespace sarbench::datasets::detail
