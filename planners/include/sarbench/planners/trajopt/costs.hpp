#pragma once
// The cost terms of the EGO optimizer as pure functions of the control points (style lesson 7).
// Contract: each returns the value; when `grad` is not null it is resized to N x 3 and OVERWRITTEN (never
// accumulated) with the gradient w.r.t. every control point. Equations: the seed paper (section IV) and
// ego-planner-reference.md section 1.

#include <vector>

#include "sarbench/core/choices.hpp"
#include "sarbench/planners/trajopt/bspline.hpp"

namespace sarbench::planners::trajopt {

enum class SmoothnessModel {
  kPaper,      ///< eq. 3: sum ||A_i||^2 + sum ||J_i||^2 with the derivative control points of eq. 1 (default)
  kReference,  ///< EGO's code: sum ||Q_{i+3} - 3 Q_{i+2} + 3 Q_{i+1} - Q_i||^2, jerk only, no dt scaling
};
enum class FeasibilityModel {
  kPaper,      ///< eq. 8-9: per axis of V, A and J, cubic beyond lambda*c_m, then quadratic (C2) (default)
  kReference,  ///< EGO's code: per axis (|V| - v_max)^2 / dt^2 and (|A| - a_max)^2, no jerk term
};

inline constexpr Choices<SmoothnessModel, 2> kSmoothnessModels{
    {{{SmoothnessModel::kPaper, "paper"}, {SmoothnessModel::kReference, "reference"}}}};
inline constexpr Choices<FeasibilityModel, 2> kFeasibilityModels{
    {{{FeasibilityModel::kPaper, "paper"}, {FeasibilityModel::kReference, "reference"}}}};

double smoothness_cost(const ControlPoints& q, double dt, SmoothnessModel model, ControlPoints* grad);

/// One {p, v} pair of a control point: an obstacle-surface point and the repulsion direction (unit).
struct PvPair {
  Vec3 p;
  Vec3 v;
};

/// The collision penalty of paper eq. 4-7 for every control point i and its pairs: d = (Q_i - p).v,
/// c = s_f - d; 0 for c <= 0, c^3 for 0 < c <= s_f, 3 s_f c^2 - 3 s_f^2 c + s_f^3 beyond (C2).
double collision_cost(const ControlPoints& q, const std::vector<std::vector<PvPair>>& pairs,
                      double clearance_m, ControlPoints* grad);

struct FeasibilityLimits {
  double max_vel = 2.0, max_acc = 3.0, max_jerk = 4.0;
  double lambda = 1.0;  ///< the penalty starts at lambda * c_m (paper eq. 8)
};
/// The paper's piecewise penalty of one value: x = |c| - lambda*c_m; 0 for x <= 0, x^3 up to x0 = c_m, then
/// 3 x0 x^2 - 3 x0^2 x + x0^3 (value, slope and curvature continuous). `d` receives df/dc.
double feasibility_penalty(double c, double limit, double lambda, double* d);
double feasibility_cost(const ControlPoints& q, double dt, const FeasibilityLimits& limits,
                        FeasibilityModel model, ControlPoints* grad);

/// Anisotropic fitness of the refinement (paper section IV-B): for each knot j of the new curve, x = its
/// point (Q_j + 4 Q_{j+1} + Q_{j+2})/6 minus reference[j], t = tangent[j] (unit):
/// (x.t)^2 / a2 + ||x cross t||^2 / b2, summed. a2 = 25 (axial, low weight), b2 = 1 (radial).
double fitness_cost(const ControlPoints& q, const std::vector<Vec3>& reference,
                    const std::vector<Vec3>& tangent, double a2, double b2, ControlPoints* grad);

}  // namespace sarbench::planners::trajopt
