#pragma once
// The range check every option of the simulator goes through (internal to sarbench::sim).

#include "sarbench/core/error.hpp"
#include "sarbench/planners/params.hpp"

namespace sarbench::sim::detail {

/// Throws UsageError(field, "expected a value in [lo, hi], got v") unless lo <= v <= hi (NaN fails too).
inline void check_range(const char* field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi))
    throw UsageError(field, "expected a value in [" + planners::format_double(lo) + ", " +
                                planners::format_double(hi) + "], got " + planners::format_double(v));
}

}  // namespace sarbench::sim::detail
