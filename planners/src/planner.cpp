#include "sarbench/planners/planner.hpp"

#include <cmath>
#include <sstream>
#include <tuple>

namespace sarbench::planners {

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kSolved:
      return "solved";
    case PlanStatus::kNoPath:
      return "no_path";
    case PlanStatus::kStartInvalid:
      return "start_invalid";
    case PlanStatus::kGoalInvalid:
      return "goal_invalid";
    case PlanStatus::kTimeout:
      return "timeout";
    case PlanStatus::kBudgetExhausted:
      return "budget_exhausted";
    case PlanStatus::kApproximate:
      return "approximate";
    case PlanStatus::kError:
      return "error";
  }
  return "?";
}

double polyline_length(const std::vector<Vec3>& pts) {
  double l = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) l += (pts[i] - pts[i - 1]).norm();
  return l;
}

std::optional<Index3> nearest_free_voxel(const maps::CollisionMap& map, const Vec3& p, double radius_m) {
  const maps::GridGeometry& g = map.geometry();
  const Index3 c = g.index_of(p);
  const int r = static_cast<int>(std::ceil(radius_m / g.resolution));
  std::optional<Index3> best;
  double best_d = radius_m + 1e-12;
  // Shells of Chebyshev radius k = 0, 1, ... around c: every voxel beyond shell k is at least (k + 1/2)
  // voxels from p, so the search stops once the best distance is below that. Ties go to the smallest
  // (z, y, x), as a full scan in that order would give.
  for (int k = 0; k <= r; ++k) {
    maps::for_each_in_shell(c, k, [&](const Index3& q, int, int, int) {
      if (map.blocked(q)) return;
      const double d = (g.center(q) - p).norm();
      const bool tie_first =
          d == best_d && best && std::tie(q.z(), q.y(), q.x()) < std::tie(best->z(), best->y(), best->x());
      if (d < best_d || tie_first) {
        best_d = d;
        best = q;
      }
    });
    if (best && best_d < (k + 0.5) * g.resolution * (1 - 1e-9)) break;
  }
  return best;
}

namespace {

std::string fmt(const Vec3& v) {
  std::ostringstream os;
  os << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

bool resolve_one(const maps::CollisionMap& map, const Vec3& p, double snap, const char* what, Vec3& used,
                 bool& snapped, std::string& message) {
  const maps::GridGeometry& g = map.geometry();
  const Index3 i = g.index_of(p);
  if (!g.in_bounds(i) && snap <= 0.0) {
    message = std::string(what) + " " + fmt(p) + " is outside the map bounds " + fmt(g.origin) + " - " +
              fmt(g.max_corner());
    return false;
  }
  if (!map.blocked(i)) {
    used = g.center(i);
    return true;
  }
  if (snap > 0.0) {
    if (const auto q = nearest_free_voxel(map, p, snap)) {
      used = g.center(*q);
      snapped = true;
      return true;
    }
    message = std::string(what) + " " + fmt(p) +
              " is blocked and no free voxel lies within the snap radius of " + std::to_string(snap) + " m";
    return false;
  }
  message = std::string(what) + " " + fmt(p) + " is in an obstacle" +
            (map.inflation_voxels() > 0
                 ? " (after inflation by " + std::to_string(map.effective_inflation_m()) + " m)"
                 : "") +
            "; set a snap radius to move it to the nearest free voxel";
  return false;
}

}  // namespace

bool resolve_endpoints(const PlanningProblem& problem, PlanResult& result) {
  if (!resolve_one(*problem.map, problem.start, problem.snap_radius_m, "start", result.start_used,
                   result.start_snapped, result.message)) {
    result.status = PlanStatus::kStartInvalid;
    return false;
  }
  if (!resolve_one(*problem.map, problem.goal, problem.snap_radius_m, "goal", result.goal_used,
                   result.goal_snapped, result.message)) {
    result.status = PlanStatus::kGoalInvalid;
    return false;
  }
  return true;
}

}  // namespace sarbench::planners
