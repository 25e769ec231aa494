#include "sarbench/planners/trajopt/ego_optimizer.hpp"

#include <LBFGS.h>
#include <LBFGSpp/LineSearchMoreThuente.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "banded_cholesky.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/maps/distance_field.hpp"
#include "sarbench/maps/raycast.hpp"
#include "sarbench/planners/registry.hpp"

namespace sarbench::planners::trajopt {

const char* to_string(EgoStatus s) {
  switch (s) {
    case EgoStatus::kSuccess:
      return "success";
    case EgoStatus::kFrontEndFailed:
      return "front_end_failed";
    case EgoStatus::kEndpointInCollision:
      return "start_or_goal_in_collision";
    case EgoStatus::kOptimizerFailed:
      return "optimizer_failed";
    case EgoStatus::kCollidesAfterRefinement:
      return "collides_after_refinement";
    case EgoStatus::kInfeasible:
      return "infeasible";
    case EgoStatus::kTimeout:
      return "timeout";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// LBFGSpp 0.2 offers More-Thuente only to its bound-constrained solver; this adapter gives it to the
// unconstrained one (no upper bound on the step beyond max_step).
template <class Scalar>
struct LineSearchMoreThuente {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  template <class Foo>
  static void LineSearch(Foo& f, Scalar& fx, Vector& x, Vector& grad, Scalar& step, const Vector& drt,
                         const Vector& xp, const LBFGSpp::LBFGSParam<Scalar>& param) {
    LBFGSpp::LBFGSBParam<Scalar> p;
    p.max_linesearch = param.max_linesearch;
    p.min_step = param.min_step;
    p.max_step = param.max_step;
    p.ftol = param.ftol;
    p.wolfe = param.wolfe;
    LBFGSpp::LineSearchMoreThuente<Scalar>::LineSearch(f, fx, x, grad, step, param.max_step, drt, xp, p);
  }
};

// L-BFGS iterations of this thread's current run, counted as line searches (one per iteration; LBFGSpp's
// own count is 1 for a run that stops at its first evaluation, and none is returned after a line-search
// failure).
thread_local int t_line_searches = 0;
template <template <class> class Inner>
struct Counted {
  template <class Scalar>
  struct Search {
    template <class Foo, class Vector, class Param>
    static void LineSearch(Foo& f, Scalar& fx, Vector& x, Vector& grad, Scalar& step, const Vector& drt,
                           const Vector& xp, const Param& param) {
      ++t_line_searches;
      Inner<Scalar>::LineSearch(f, fx, x, grad, step, drt, xp, param);
    }
  };
};

// Exceptions that end a plan from inside an L-BFGS run (rare: a run ends normally by its return value).
// A plan ended by the deadline is a timeout whichever of them was thrown; otherwise `why` is its message.
struct PlanEnd {
  const char* why;
};
struct OutOfBudget : PlanEnd {  // evaluations or time exhausted
  OutOfBudget() : PlanEnd{"evaluation budget or deadline exhausted"} {}
};
struct SearchFailed : PlanEnd {  // a segment search found no path (or was cut by the deadline)
  SearchFailed() : PlanEnd{"a segment search found no path"} {}
};

}  // namespace

struct EgoOptimizer::Impl {
  const PlannerRegistry* registry;
  std::unique_ptr<Planner> search;
  std::string search_name;
  SegmentObserver observer;
};

namespace {

// The segment search and who watches it (EgoOptimizer::set_segment_observer; may be empty).
struct SegmentSearch {
  Planner& planner;
  const SegmentObserver& observer;
};

// Every option as a named parameter with its range: the optimizer's ParamSet and EgoOptions::validate.
void declare_params(ParamSet& ps, EgoOptions& o, const PlannerRegistry& registry) {
  ps.declare_double("ctrl_pt_dist", &o.ctrl_pt_dist_m, "control-point spacing, m", 0.01, 10);
  ps.declare_double("max_vel", &o.max_vel, "velocity limit, m/s", 0.01, 100);
  ps.declare_double("max_acc", &o.max_acc, "acceleration limit, m/s^2", 0.01, 100);
  ps.declare_double("max_jerk", &o.max_jerk, "jerk limit, m/s^3 (paper terms only)", 0.01, 1000);
  ps.declare_double("lambda_smooth", &o.lambda_smooth,
                    "smoothness weight; 0 = automatic (1.0 with smoothness=reference, 1e-3 with paper)", 0,
                    1e6);
  ps.declare_double("lambda_collision", &o.lambda_collision, "collision weight", 0, 1e6);
  ps.declare_double("lambda_feasibility", &o.lambda_feasibility, "feasibility weight", 0, 1e6);
  ps.declare_double("lambda_fitness", &o.lambda_fitness, "refinement fitness weight", 0, 1e6);
  ps.declare_double("clearance", &o.clearance_m, "safety clearance s_f, m", 0.01, 10);
  ps.declare_choice("smoothness", &o.smoothness,
                    "paper: sum |A|^2 + |J|^2 (eq. 3); reference: EGO's jerk-only, unscaled",
                    kSmoothnessModels);
  ps.declare_choice("feasibility", &o.feasibility,
                    "paper: piecewise cubic on V, A, J (eq. 8); reference: quadratic on V and A",
                    kFeasibilityModels);
  ps.declare_double("feasibility_lambda", &o.feasibility_lambda, "eq. 8 lambda", 0.1, 2);
  ps.declare_bool("time_ratio_jerk", &o.time_ratio_jerk, "eq. 11 with the jerk term (false: the reference)");
  ps.declare_int("lbfgs_memory", &o.lbfgs_memory, "L-BFGS memory", 1, 100);
  ps.declare_choice("line_search", &o.line_search,
                    "strong-Wolfe line search: nocedal_wright, or more_thuente (the reference's LBFGS-Lite)",
                    kLineSearches);
  ps.declare_double("precondition", &o.precondition,
                    "L-BFGS preconditioner: the smoothness Hessian plus this times the identity (sarbench; "
                    "0 = none, the reference)",
                    0, 1e6);
  ps.declare_int("max_iterations", &o.max_iterations, "iterations per L-BFGS run", 1, 100000);
  ps.declare_double("gtol_rebound", &o.gtol_rebound, "gradient tolerance, rebound phase", 1e-12, 1);
  ps.declare_double("gtol_refine", &o.gtol_refine, "gradient tolerance, refinement", 1e-12, 1);
  ps.declare_int("max_rebounds", &o.max_rebounds, "rebounds per plan", 0, 10000);
  ps.declare_int("max_restarts", &o.max_restarts, "collision restarts per plan", 0, 1000);
  ps.declare_int("max_refine_retries", &o.max_refine_retries,
                 "refinement retries with doubled fitness weight", 0, 100);
  ps.declare_double("rebound_check_fraction", &o.rebound_check_fraction,
                    "share of control points checked for new obstacles (reference: 0.667)", 0.01, 1);
  ps.declare_bool(
      "stretch_fallback", &o.stretch_fallback,
      "rest-to-rest plans whose refinement collides keep the safe curve, time-stretched (sarbench)");
  ps.declare_bool(
      "path_fallback", &o.path_fallback,
      "a failed plan from the polynomial initialisation is planned again from the segment search's "
      "start-goal path (sarbench)");
  ps.declare_double("refine_tolerance", &o.refine_tolerance, "refine when a limit is exceeded by more", 0,
                    10);
  ps.declare_double("feasibility_tolerance", &o.feasibility_tolerance, "verification tolerance on limits", 0,
                    10);
  ps.declare_bool("clamped_fit", &o.clamped_fit,
                  "curves from a front end's path and refined curves meet the start and goal states "
                  "exactly (sarbench; false: EGO's least-squares fit, whose ends may miss them)");
  ps.declare_double("endpoint_tolerance", &o.endpoint_tolerance_m,
                    "verification: largest distance of the trajectory's ends from start and goal, m", 0, 10);
  ps.declare_int64("max_evaluations", &o.max_evaluations, "cost evaluations per plan (budget)", 1,
                   1000000000);
  ps.declare_double("smooth_enough", &o.smooth_enough,
                    "rebound checks start when the reference jerk cost per free control point is below "
                    "this",
                    0, 1e12);
  ps.declare_double("fitness_a2", &o.fitness_a2, "refinement fitness: weight along the tangent (eq. 12)", 0,
                    1e6);
  ps.declare_double("fitness_b2", &o.fitness_b2, "refinement fitness: weight across the tangent (eq. 12)", 0,
                    1e6);
  ps.declare_double("segment_snap", &o.segment_snap_m,
                    "blocked segment-search endpoints snap to free voxels within this, m", 0, 10);
  std::string searches;
  for (const std::string& n : registry.segment_searches()) searches += (searches.empty() ? "" : "|") + n;
  ps.declare_checked("segment_search", &o.segment_search,
                     "grid front end resolving colliding segments: an optimal grid search (" + searches + ")",
                     [&registry](const std::string& name) {  // the registry's rule, in one place
                       const std::vector<std::string> ok = registry.segment_searches();
                       return std::find(ok.begin(), ok.end(), name) != ok.end();
                     });
}

}  // namespace

EgoOptimizer::EgoOptimizer(const PlannerRegistry& registry) : impl_(std::make_unique<Impl>()) {
  impl_->registry = &registry;
  declare_params(params_, options_, registry);
}

bool EgoOptions::validate(std::string* error, const PlannerRegistry& registry) const {
  EgoOptions copy = *this;
  ParamSet ps;
  declare_params(ps, copy, registry);
  for (const ParamInfo& p : ps.all()) {
    try {
      ps.set(p.name, p.get(), "ego." + p.name);  // each value through its own setter's checks
    } catch (const UsageError& e) {
      if (error) *error = e.where() + ": " + e.what();
      return false;
    }
  }
  return true;
}

EgoOptimizer::~EgoOptimizer() = default;

namespace {

// State of one optimize() call.
class Run {
 public:
  Run(const EgoOptions& o, const EgoProblem& p, SegmentSearch search, const Termination& term,
      EgoStats& stats)
      : o_(o), map_(*p.map), search_(search), term_(term), stats_(stats), res_(map_.geometry().resolution) {}

  bool blocked(const Vec3& x) const { return map_.blocked_at(x); }

  // Colliding runs of the control polygon (in_id, out_id): march each edge in half-voxel steps; a run starts
  // at the first occupied sample and ends after more than 2 free samples.
  std::vector<std::pair<int, int>> colliding_runs(const ControlPoints& q, double fraction) const {
    std::vector<std::pair<int, int>> runs;
    const int n = static_cast<int>(q.rows());
    const int last = std::max(3, static_cast<int>(std::ceil((n - 3) * fraction)));
    bool occ = false;
    int in_id = 0, free_count = 0;
    for (int i = 3; i <= std::min(n - 3, last); ++i) {
      const Vec3 a = q.row(i - 1).transpose(), b = q.row(i).transpose();
      const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.5 * res_))));
      for (int s = 1; s <= steps; ++s) {
        const bool hit = blocked(a + (b - a) * (double(s) / steps));
        if (hit && !occ) {
          occ = true;
          in_id = i - 1;
          free_count = 0;
        } else if (occ) {
          free_count = hit ? 0 : free_count + 1;
          if (free_count > 2) {
            occ = false;
            runs.emplace_back(in_id, i);
          }
        }
      }
    }
    if (occ) runs.emplace_back(in_id, n - 3);
    return runs;
  }

  // Runs the segment search from a to b (counted in the stats); the path's waypoints when it succeeds.
  std::optional<std::vector<Vec3>> search_segment(const Vec3& a, const Vec3& b) {
    const auto t0 = Clock::now();
    PlanningProblem sp;
    sp.map = &map_;
    sp.start = a;
    sp.goal = b;
    sp.snap_radius_m = o_.segment_snap_m;
    PlanResult path =
        search_.planner.solve(sp, Termination::after_seconds(std::max(1e-3, term_.seconds_left())));
    if (search_.observer) search_.observer(sp, path);
    ++stats_.segment_searches;
    stats_.segment_expansions += path.counters.expansions;
    stats_.segment_search_s += since(t0);
    if (!path.solved()) return std::nullopt;
    return std::move(path.waypoints);
  }

  // The pair for `point` (paper section III-B): intersect the plane through it with normal `normal` and the
  // collision-free path (the intersection nearest the point), then step from there toward the point one
  // voxel at a time; at the first blocked voxel back off one step: that is p, and v points back to the path.
  std::optional<PvPair> pair_toward(const std::vector<Vec3>& g, const Vec3& point, const Vec3& normal) const {
    std::optional<Vec3> best;
    double best_d = INFINITY;
    for (std::size_t k = 1; k < g.size(); ++k) {
      const double s0 = (g[k - 1] - point).dot(normal), s1 = (g[k] - point).dot(normal);
      if ((s0 > 0) == (s1 > 0) && s0 != 0 && s1 != 0) continue;
      const double t = s0 == s1 ? 0.0 : s0 / (s0 - s1);
      const Vec3 x = g[k - 1] + t * (g[k] - g[k - 1]);
      const double d = (x - point).norm();
      if (d < best_d) {
        best_d = d;
        best = x;
      }
    }
    if (!best || best_d < 1e-9) return std::nullopt;
    const Vec3 dir = (point - *best) / best_d;
    for (double s = res_; s <= best_d + res_; s += res_)
      if (blocked(*best + dir * s)) return PvPair{*best + dir * (s - res_), -dir};
    return std::nullopt;
  }

  // {p, v} pairs for the control points of one run. False if the search fails.
  bool add_pairs(const ControlPoints& q, int in_id, int out_id, std::vector<std::vector<PvPair>>& pairs) {
    const auto path = search_segment(q.row(in_id).transpose(), q.row(out_id).transpose());
    if (!path || path->size() < 2) return false;
    const int n = static_cast<int>(q.rows());
    auto add = [&](int j, const PvPair& pv) {
      if (j < 3 || j > n - 4) return;  // fixed control points
      add_pair(pairs[j], pv);
    };
    if (out_id - in_id < 2) {  // no control point inside the run: use the midpoint
      const Vec3 a = q.row(in_id).transpose(), b = q.row(out_id).transpose();
      if (auto pv = pair_toward(*path, 0.5 * (a + b), b - a)) {
        add(in_id, *pv);
        add(out_id, *pv);
      }
      return true;
    }
    std::vector<int> got;
    for (int j = in_id + 1; j < out_id; ++j) {
      const Vec3 normal = (q.row(j + 1) - q.row(j - 1)).transpose();
      if (auto pv = pair_toward(*path, q.row(j).transpose(), normal)) {
        add(j, *pv);
        got.push_back(j);
      }
    }
    if (got.empty()) return true;
    for (int j = in_id + 1; j < out_id; ++j) {  // points without a pair copy the nearest neighbour's
      if (!pairs[j].empty() || j < 3 || j > n - 4) continue;
      int nearest = got.front();
      for (const int k : got)
        if (std::abs(k - j) < std::abs(nearest - j)) nearest = k;
      for (const PvPair& pv : pairs[nearest]) pairs[j].push_back(pv);
      pair_changes_ += static_cast<std::int64_t>(pairs[nearest].size());
    }
    return true;
  }

  // Adds pv to a control point's pairs unless it is already known. A known pair that faces pv across one
  // obstacle (the two directions opposed and pv's point behind the known pair's plane: the two faces of a
  // thin wall or a hoop) contradicts it, as both half-spaces cannot hold; the newer pair, from the latest
  // search around the current curve, replaces it.
  void add_pair(std::vector<PvPair>& list, const PvPair& pv) {
    for (const PvPair& e : list)
      if (e.v.dot(pv.v) > 0.95 && (e.p - pv.p).norm() < res_) return;  // already known
    std::erase_if(list, [&](const PvPair& e) { return e.v.dot(pv.v) < -0.5 && (pv.p - e.p).dot(e.v) < 0; });
    list.push_back(pv);
    ++pair_changes_;
  }
  /// Pairs added or replaced so far (a rebound or restart needs new pairs to change anything).
  std::int64_t pair_changes() const { return pair_changes_; }

  // The curve collides at time t but its control polygon may not: pairs for the four control points of
  // that span, built around the colliding curve point (a sarbench addition; EGO restarts with the same
  // pairs and a doubled weight only). False if the segment search fails.
  bool pairs_for_curve_hit(const UniformBspline& b, double t, std::vector<std::vector<PvPair>>& pairs) {
    const ControlPoints& q = b.control_points();
    const int n = static_cast<int>(q.rows());
    const int s = std::clamp(static_cast<int>(std::floor(t / b.dt())), 0, n - 4);
    const int in_id = std::max(2, s - 1), out_id = std::min(n - 3, s + 4);
    const auto path = search_segment(q.row(in_id).transpose(), q.row(out_id).transpose());
    if (!path) return false;
    if (const auto pv = pair_toward(*path, b.position(t), b.velocity(t)))
      for (int j = std::max(3, s); j <= std::min(n - 4, s + 3); ++j) {
        pairs[j].push_back(*pv);
        ++pair_changes_;
      }
    return true;
  }

  // Adds pairs for every colliding run of q. False if a segment search fails.
  bool pairs_for_runs(const ControlPoints& q, double fraction, std::vector<std::vector<PvPair>>& pairs) {
    for (const auto& [a, b] : colliding_runs(q, fraction))
      if (!add_pairs(q, a, b, pairs)) return false;
    return true;
  }

  // A blocked control point that no known pair pushes: a new obstacle (EGO's rebound trigger). The rebound
  // then searches every colliding run of the polygon again, as the restarts do (the reference searches only
  // the segment around each new obstacle: measured worse here, see the README).
  bool has_new_obstacle(const ControlPoints& q, const std::vector<std::vector<PvPair>>& pairs) const {
    const int n = static_cast<int>(q.rows());
    const int last = std::min(n - 4, static_cast<int>(std::ceil((n - 1) * o_.rebound_check_fraction)));
    for (int i = 3; i <= last; ++i) {
      const Vec3 qi = q.row(i).transpose();
      if (!blocked(qi)) continue;
      bool known = false;
      for (const PvPair& pv : pairs[i]) known = known || (qi - pv.p).dot(pv.v) < res_;
      if (!known) return true;
    }
    return false;
  }

  // First time the curve (sampled about every half voxel, chords traversed exactly) is blocked, or -1.
  /// The verifier's chord check, samples half a voxel apart at the speed limit.
  double first_collision(const UniformBspline& b) const {
    return trajopt::first_collision(b, map_, 0.5 * res_ / std::max(o_.max_vel, 1e-3));
  }

  void check_budget() const {
    if (stats_.evaluations >= o_.max_evaluations) throw OutOfBudget{};
    if ((stats_.evaluations & 15) == 0 && term_.check(0) == StopReason::kDeadline) throw OutOfBudget{};
  }

  /// Asks the L-BFGS run in progress to stop at the evaluation being computed (EGO's rebound: new
  /// obstacles got pairs). Called from the cost function.
  void request_rebound() { rebound_requested_ = true; }

  /// How an L-BFGS run ended.
  enum class End { kFinished, kRebound };

  // Runs L-BFGS on the free rows (3 .. N-4) of q with cost `f(q, grad) -> value`. With a preconditioner
  // factor L (L L^T = P, see smoothness_preconditioner) it works in the variables y = L^T x per axis (x: the
  // free control points), where the smoothness part of the cost has the identity as Hessian. Converged when
  // ||grad_x|| <= gtol max(1, ||x||) (the reference's test), checked at every evaluation; a convergence or
  // a rebound request ends the run at that evaluation, and q is its point.
  //
  // The stop is not an exception (a local replan stops several L-BFGS runs, and unwinding three frames per
  // stop was a measurable share of a replan: results/measurements/ego.md): the stopping evaluation returns
  // -infinity with a zero gradient, which both strong-Wolfe line searches accept at once (sufficient
  // decrease and curvature hold) and which LBFGSpp's gradient test (epsilon 0) then ends, before any other
  // evaluation.
  template <class F>
  End minimize(ControlPoints& q, double gtol, const std::optional<detail::BandedCholesky>& precond, F&& f) {
    const detail::BandedCholesky* L = precond ? &*precond : nullptr;
    const int n = static_cast<int>(q.rows());
    const int m = n - 6;
    using Block3 = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3>>;  // y, g: one axis after the other
    using ConstBlock3 = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3>>;
    auto to_x = [&](const Eigen::VectorXd& y, ControlPoints& w) {
      const ConstBlock3 ys(y.data(), m, 3);
      if (L)
        L->solve_upper(ys, w.middleRows(3, m));
      else
        w.middleRows(3, m) = ys;
    };
    Eigen::VectorXd y(3 * m);
    if (L)
      L->multiply_upper(q.middleRows(3, m), Block3(y.data(), m, 3));
    else
      Block3(y.data(), m, 3) = q.middleRows(3, m);
    LBFGSpp::LBFGSParam<double> param;
    param.m = o_.lbfgs_memory;
    param.epsilon = 0;  // the test is ours, on grad_x
    param.epsilon_rel = 0;
    param.max_iterations = o_.max_iterations;
    param.max_linesearch = 64;
    param.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_STRONG_WOLFE;
    ControlPoints work = q, grad;
    bool stopped = false;
    rebound_requested_ = false;
    auto fun = [&](const Eigen::VectorXd& yv, Eigen::VectorXd& g) {
      g.resize(3 * m);
      if (!stopped) {
        check_budget();
        ++stats_.evaluations;
        to_x(yv, work);
        const double v = f(work, grad);
        stopped = rebound_requested_ ||
                  grad.middleRows(3, m).norm() <= gtol * std::max(1.0, work.middleRows(3, m).norm());
        if (!stopped) {
          if (L)
            L->solve_lower(grad.middleRows(3, m), Block3(g.data(), m, 3));
          else
            Block3(g.data(), m, 3) = grad.middleRows(3, m);
          return v;
        }
      }
      g.setZero();
      return -std::numeric_limits<double>::infinity();
    };
    double fx;
    t_line_searches = 0;
    try {
      if (o_.line_search == LineSearch::kMoreThuente) {
        LBFGSpp::LBFGSSolver<double, Counted<LineSearchMoreThuente>::Search> solver(param);
        solver.minimize(fun, y, fx);
      } else {
        LBFGSpp::LBFGSSolver<double, Counted<LBFGSpp::LineSearchNocedalWright>::Search> solver(param);
        solver.minimize(fun, y, fx);
      }
      if (stopped)
        q = work;  // the point of the stopping evaluation (a rebound continues from there)
      else
        to_x(y, q);
    } catch (const InputError&) {
      throw;  // sarbench's own errors are never a line-search failure
    } catch (const UsageError&) {
      throw;
    } catch (const std::runtime_error&) {
      // Line-search failures (rounding near the optimum): keep the last evaluated point, as EGO does.
      q = work;
    } catch (const PlanEnd&) {
      stats_.iterations += t_line_searches;  // the plan ends here; its report counts this run too
      throw;
    }
    stats_.iterations += t_line_searches;
    return rebound_requested_ ? End::kRebound : End::kFinished;
  }

 private:
  const EgoOptions& o_;
  const maps::CollisionMap& map_;
  SegmentSearch search_;
  const Termination& term_;
  EgoStats& stats_;
  double res_;
  bool rebound_requested_ = false;
  std::int64_t pair_changes_ = 0;
};

// The preconditioner of Run::minimize: the Hessian of lambda_s times the smoothness term with respect to
// the free control points (rows 3 .. N-4; the same for each axis), plus mu times the identity; returns its
// Cholesky factor L, or nothing when mu is 0 (plain L-BFGS). The smoothness terms are sums of squared k-th
// differences, so the Hessian is banded and assembled difference by difference.
std::optional<detail::BandedCholesky> smoothness_preconditioner(int n, double dt, SmoothnessModel model,
                                                                double lambda_s, double mu) {
  if (mu <= 0) return std::nullopt;
  static constexpr double kC[4][4] = {{1, 0, 0, 0}, {-1, 1, 0, 0}, {1, -2, 1, 0}, {-1, 3, -3, 1}};
  const int m = n - 6;
  detail::BandedCholesky P(m, 3);
  auto add = [&](int k, double weight) {  // weight * sum_i (k-th difference at i)^2
    for (int i = 0; i + k < n; ++i)
      for (int a = 0; a <= k; ++a)
        for (int b = 0; b <= a; ++b) {
          const int r = i + a - 3, c = i + b - 3;
          if (r >= 0 && r < m && c >= 0 && c < m) P.add(r, c, 2 * weight * kC[k][a] * kC[k][b]);
        }
  };
  if (model == SmoothnessModel::kReference) {
    add(3, lambda_s);
  } else {
    add(2, lambda_s / std::pow(dt, 4));
    add(3, lambda_s / std::pow(dt, 6));
  }
  for (int i = 0; i < m; ++i) P.add(i, i, mu);
  if (!P.factor()) return std::nullopt;  // cannot happen: a positive semidefinite matrix plus mu I
  return P;
}

struct LimitRatios {
  double vel, acc, jerk;  ///< max |derivative control point| per axis over its limit
};
LimitRatios limit_ratios(const UniformBspline& b, const EgoOptions& o) {
  return {b.derivative_points(1).cwiseAbs().maxCoeff() / o.max_vel,
          b.derivative_points(2).cwiseAbs().maxCoeff() / o.max_acc,
          b.derivative_points(3).cwiseAbs().maxCoeff() / o.max_jerk};
}

// Initial samples and boundary derivatives (EGO's polynomial, a front-end path or a kinodynamic trajectory).
// Samples of the initial curve at knot spacing ts, and the boundary states the fit holds.
struct CurveSamples {
  std::vector<Vec3> pts;
  double ts = 0;
  Vec3 v0 = Vec3::Zero(), a0 = Vec3::Zero(), v1 = Vec3::Zero(), a1 = Vec3::Zero();
};

// A kinodynamic front end's trajectory, sampled at >= 7 equal times; its own boundary velocities.
void sample_guide_trajectory(const std::vector<StateSample>& tr, CurveSamples& c) {
  const double T = tr.back().t - tr.front().t;
  const int K = std::max(7, static_cast<int>(std::ceil(T / c.ts)) + 1);
  c.ts = T / (K - 1);
  std::size_t k = 0;
  for (int i = 0; i < K; ++i) {
    const double t = tr.front().t + i * c.ts;
    while (k + 1 < tr.size() && tr[k + 1].t <= t) ++k;
    const StateSample& s = tr[k];
    c.pts.push_back(s.p + s.v * (t - s.t) + 0.5 * s.a * (t - s.t) * (t - s.t));
  }
  c.pts.back() = tr.back().p;
  c.v0 = tr.front().v;
  c.a0 = tr.front().a;
  c.v1 = tr.back().v;
  c.a1 = Vec3::Zero();
}

// Cumulative arc length along a path's vertices.
std::vector<double> arc_lengths(const std::vector<Vec3>& path) {
  std::vector<double> cum{0};
  for (std::size_t i = 1; i < path.size(); ++i) cum.push_back(cum.back() + (path[i] - path[i - 1]).norm());
  return cum;
}

// The point at arc length s of the path (k: the segment search's start, advanced monotonically).
Vec3 point_at(const std::vector<Vec3>& path, const std::vector<double>& cum, double s, std::size_t& k) {
  while (k + 2 < cum.size() && cum[k + 1] < s) ++k;
  const double seg = cum[k + 1] - cum[k];
  const double u = seg > 0 ? std::clamp((s - cum[k]) / seg, 0.0, 1.0) : 0.0;
  return path[k] + u * (path[k + 1] - path[k]);
}

// sarbench before the clamped fit: the path at constant speed max_vel / 1.2 from t = 0, least squares.
void sample_path_constant_speed(const EgoOptions& o, const std::vector<Vec3>& path, CurveSamples& c) {
  const std::vector<double> cum = arc_lengths(path);
  const double L = cum.back();
  const int K = std::max(7, static_cast<int>(std::ceil(L / o.ctrl_pt_dist_m)) + 1);
  const double step = L / (K - 1);
  c.ts = step / o.max_vel * 1.2;
  std::size_t k = 0;
  for (int i = 0; i < K; ++i) c.pts.push_back(point_at(path, cum, i * step, k));
}

// The path timed with a trapezoidal speed profile from the start speed to the end speed (rest to rest for a
// plan; a replan starts at the vehicle's speed), cruising at max_vel / 1.2 and accelerating at max_acc / 1.2,
// so the samples agree with the boundary velocities and the clamped fit keeps the path's shape up to its
// ends. False for a path of no length.
bool sample_path_trapezoidal(const EgoOptions& o, const EgoProblem& p, CurveSamples& c) {
  const std::vector<double> cum = arc_lengths(p.guide);
  const double L = cum.back();
  if (L < 1e-6) return false;
  const double vc = o.max_vel / 1.2, ac = o.max_acc / 1.2;
  const double vs = std::min(p.start_vel.norm(), vc), ve = std::min(p.goal_vel.norm(), vc);
  // Peak speed: cruise, or the meeting point of the two ramps; a path too short for the ramps is flown at
  // constant acceleration from vs to ve.
  const double vp = std::min(vc, std::sqrt(ac * L + 0.5 * (vs * vs + ve * ve)));
  double t1, t2, T, acc1, acc2;  // ramp ends, duration, ramp accelerations
  if (vp >= std::max(vs, ve)) {
    acc1 = ac;
    acc2 = ac;
    t1 = (vp - vs) / ac;
    const double d1 = 0.5 * (vs + vp) * t1, d3 = 0.5 * (vp + ve) * (vp - ve) / ac;
    t2 = t1 + (L - d1 - d3) / vp;
    T = t2 + (vp - ve) / ac;
  } else {
    T = 2 * L / std::max(vs + ve, 1e-9);
    acc1 = (ve - vs) / T;
    acc2 = -acc1;
    t1 = T;
    t2 = T;
  }
  auto arc = [&](double t) {  // distance along the path at time t
    if (t <= t1) return vs * t + 0.5 * acc1 * t * t;
    const double d1 = vs * t1 + 0.5 * acc1 * t1 * t1;
    if (t <= t2) return d1 + vp * (t - t1);
    const double u = t - t2;
    return d1 + vp * (t2 - t1) + vp * u - 0.5 * acc2 * u * u;
  };
  const int K = std::max(7, static_cast<int>(std::ceil(T / (o.ctrl_pt_dist_m / vc))) + 1);
  c.ts = T / (K - 1);
  std::size_t k = 0;
  for (int i = 0; i < K; ++i)
    c.pts.push_back(point_at(p.guide, cum, i + 1 == K ? L : std::clamp(arc(i * c.ts), 0.0, L), k));
  return true;
}

// EGO's polynomial initialisation: the quintic from start to goal sampled at ts, shrunk by 1.5 until
// consecutive samples are <= 1.5 x the control point spacing apart and there are >= 7; the goal
// acceleration is the quintic's at the last sample. False when start and goal coincide.
bool sample_polynomial(const EgoOptions& o, const EgoProblem& p, CurveSamples& c) {
  const double dist = (p.goal - p.start).norm();
  if (dist < 1e-6) return false;
  const QuinticSegment poly(p.start, p.start_vel, p.start_acc, p.goal, p.goal_vel, p.goal_acc,
                            ego_initial_time(dist, o.max_vel, o.max_acc));
  c.ts *= 1.5;
  bool too_far;
  double t_last = 0;
  do {
    c.ts /= 1.5;
    c.pts.clear();
    too_far = false;
    Vec3 last = poly.derivative(0, 0);
    double t = 0;
    for (; t < poly.duration(); t += c.ts) {
      const Vec3 pt = poly.derivative(t, 0);
      if ((last - pt).norm() > o.ctrl_pt_dist_m * 1.5) {
        too_far = true;
        break;
      }
      last = pt;
      c.pts.push_back(pt);
    }
    t_last = t - c.ts;
  } while (too_far || c.pts.size() < 7);
  c.a1 = poly.derivative(t_last, 2);
  return true;
}

// The initial B-spline: from the front end's trajectory, its path, or EGO's polynomial; false (and why)
// when start and goal coincide.
bool initial_curve(const EgoOptions& o, const EgoProblem& p, UniformBspline& out, std::string& why) {
  CurveSamples c;
  c.ts = o.ctrl_pt_dist_m / o.max_vel * 1.2;
  c.v0 = p.start_vel;
  c.a0 = p.start_acc;
  c.v1 = p.goal_vel;
  c.a1 = p.goal_acc;
  if (!p.guide_trajectory.empty()) {
    sample_guide_trajectory(p.guide_trajectory, c);
  } else if (!p.guide.empty() && !o.clamped_fit) {
    sample_path_constant_speed(o, p.guide, c);
  } else if (!p.guide.empty()) {
    if (!sample_path_trapezoidal(o, p, c)) {
      why = "start and goal coincide";
      return false;
    }
  } else {
    if (!sample_polynomial(o, p, c)) {
      why = "start and goal coincide";
      return false;
    }
    // EGO's own fit, whatever clamped_fit says: the polynomial's samples agree with its boundary states, so
    // the least-squares curve ends within millimetres of them, and holding them exactly costs evaluations
    // (the quintic's initial jerk; results/measurements/ego.md).
    out = UniformBspline::fit(c.pts, c.ts, c.v0, c.a0, c.v1, c.a1);
    return true;
  }
  out = o.clamped_fit ? UniformBspline::fit_clamped(c.pts, c.ts, c.v0, c.a0, c.v1, c.a1)
                      : UniformBspline::fit(c.pts, c.ts, c.v0, c.a0, c.v1, c.a1);
  return true;
}

}  // namespace

const PlannerRegistry& EgoOptimizer::registry() const {
  return *impl_->registry;
}

Planner& EgoOptimizer::segment_search_planner() {
  if (!impl_->search || impl_->search_name != options_.segment_search) {
    impl_->search = impl_->registry->create(options_.segment_search);
    impl_->search_name = options_.segment_search;
  }
  return *impl_->search;
}

EgoResult EgoOptimizer::optimize(const EgoProblem& problem, const Termination& termination) {
  const auto t0 = Clock::now();
  EgoOptions o = options_;
  if (o.lambda_smooth <= 0) o.lambda_smooth = o.smoothness == SmoothnessModel::kPaper ? 1e-3 : 1.0;
  EgoResult first = attempt(problem, termination, o);
  const bool polynomial = problem.guide.empty() && problem.guide_trajectory.empty();
  const bool retry = first.status == EgoStatus::kOptimizerFailed ||
                     first.status == EgoStatus::kCollidesAfterRefinement ||
                     first.status == EgoStatus::kInfeasible;
  if (!o.path_fallback || !polynomial || !retry || termination.check(0) != StopReason::kNone) return first;
  // The fallback: the segment search from start to goal (counted in the first attempt's stats), its path as
  // the initial curve.
  EgoStats& fs = first.stats;
  std::optional<std::vector<Vec3>> path =
      Run(o, problem, {segment_search_planner(), impl_->observer}, termination, fs)
          .search_segment(problem.start, problem.goal);
  if (!path || path->size() < 2) {
    fs.total_s = since(t0);
    return first;
  }
  EgoProblem again = problem;
  again.guide = std::move(*path);
  again.guide.front() = problem.start;  // grid paths join voxel centres: keep the exact endpoints
  again.guide.back() = problem.goal;
  EgoResult second = attempt(again, termination, o);
  // Counters and times over both attempts; the final cost terms, shape and flags are the second's.
  EgoStats& ss = second.stats;
  ss.path_fallback = true;
  ss.init_s += fs.init_s;
  ss.rebound_s += fs.rebound_s;
  ss.refine_s += fs.refine_s;
  ss.iterations += fs.iterations;
  ss.evaluations += fs.evaluations;
  ss.rebounds += fs.rebounds;
  ss.restarts += fs.restarts;
  ss.refine_retries += fs.refine_retries;
  ss.segment_searches += fs.segment_searches;
  ss.segment_search_s += fs.segment_search_s;
  ss.segment_expansions += fs.segment_expansions;
  ss.total_s = since(t0);
  if (!second.ok())
    second.message =
        "polynomial initialisation: " + first.message + "; path initialisation: " + second.message;
  return second;
}

namespace {

// How a phase ended the attempt.
struct Ended {
  EgoStatus status;
  std::string why;
};

// One attempt at a plan, in EGO's phases: initialisation (the initial curve), rebound (smoothness,
// collision and feasibility, with collision restarts), refinement (time reallocation and anisotropic
// fitting), the final stretch, and the verification of the limits. Each phase times itself; the phase
// running when the attempt ends is timed too (a failed plan reports its rebound time).
class Attempt {
 public:
  Attempt(const EgoProblem& problem, const Termination& termination, const EgoOptions& o,
          SegmentSearch search)
      : t0_(Clock::now()),
        p_(problem),
        term_(termination),
        o_(o),
        map_(*problem.map),
        search_(search),
        lim_{o.max_vel, o.max_acc, o.max_jerk, o.feasibility_lambda},
        // Time stretching changes the boundary velocity and acceleration too: exact only from rest to rest.
        at_rest_(problem.start_vel.norm() < 1e-9 && problem.start_acc.norm() < 1e-9 &&
                 problem.goal_vel.norm() < 1e-9 && problem.goal_acc.norm() < 1e-9) {}

  EgoResult run() {
    if (auto e = initialise()) return finish(*e);
    Run run(o_, p_, search_, term_, st());
    std::vector<std::vector<PvPair>> pairs(n_);
    st().init_s = since(t0_);
    try {
      if (auto e = rebound(run, pairs)) return finish(*e);
      if (auto e = refine(run)) return finish(*e);
    } catch (const PlanEnd& e) {
      if (term_.check(0) == StopReason::kDeadline)  // the budget check or a search was cut by it
        return finish({EgoStatus::kTimeout, OutOfBudget{}.why});
      return finish({EgoStatus::kOptimizerFailed, e.why});
    }
    final_stretch();
    // Verification: limits on the final curve's derivative control points (convex hull bound).
    if (!hull_within_limits(r_.trajectory, verification_limits(o_)))
      return finish({EgoStatus::kInfeasible, "the trajectory exceeds the velocity or acceleration limit"});
    return finish({EgoStatus::kSuccess, ""});
  }

 private:
  EgoStats& st() { return r_.stats; }

  EgoResult finish(const Ended& e) {
    r_.status = e.status;
    r_.message = e.why;
    if (rebound_open_) st().rebound_s = since(*rebound_open_);
    if (refine_open_) st().refine_s = since(*refine_open_);
    st().total_s = since(t0_);
    return r_;
  }

  // Endpoints free, and the initial curve (from the guide, or EGO's polynomial).
  std::optional<Ended> initialise() {
    if (map_.blocked_at(p_.start) || map_.blocked_at(p_.goal))
      return Ended{EgoStatus::kEndpointInCollision,
                   map_.blocked_at(p_.start) ? "start is blocked" : "goal is blocked"};
    UniformBspline curve;
    std::string why;
    if (!initial_curve(o_, p_, curve, why)) return Ended{EgoStatus::kOptimizerFailed, why};
    q_ = curve.control_points();
    dt_ = curve.dt();
    n_ = static_cast<int>(q_.rows());
    st().control_points = n_;
    return std::nullopt;
  }

  // Rebound phase: f = l_s J_s + l_c J_c + l_d J_d until the curve is collision-free, l_c doubled at each
  // collision restart.
  std::optional<Ended> rebound(Run& run, std::vector<std::vector<PvPair>>& pairs) {
    EgoStats& st = r_.stats;
    const EgoOptions& o = o_;
    const int n = n_;
    const double dt = dt_;
    ControlPoints& q = q_;
    const auto pre_rebound = smoothness_preconditioner(n, dt, o.smoothness, o.lambda_smooth, o.precondition);
    rebound_open_ = Clock::now();
    double lambda_c = o.lambda_collision;
    if (!run.pairs_for_runs(q, 1.0, pairs)) throw SearchFailed{};
    bool success = false;
    for (int restart = 0; restart <= o.max_restarts && !success; ++restart) {
      st.restarts = restart;
      ControlPoints gs, gc, gd;  // term gradients, kept between evaluations (no allocation per evaluation)
      for (;;) {
        auto cost = [&](const ControlPoints& w, ControlPoints& g) {
          const double js = smoothness_cost(w, dt, o.smoothness, &gs);
          const double jc = collision_cost(w, pairs, o.clearance_m, &gc);
          const double jd = feasibility_cost(w, dt, lim_, o.feasibility, &gd);
          g = o.lambda_smooth * gs + lambda_c * gc + o.lambda_feasibility * gd;
          st.final_smoothness = js;
          st.final_collision = jc;
          st.final_feasibility = jd;
          // Rebound: once smooth enough (measured with the reference's jerk sum), new obstacles met by the
          // control points get pairs and cancel this L-BFGS run.
          const double jerk_sum = o.smoothness == SmoothnessModel::kReference
                                      ? js
                                      : smoothness_cost(w, dt, SmoothnessModel::kReference, nullptr);
          if (st.evaluations > 3 && jerk_sum / std::max(1, n - 6) < o.smooth_enough &&
              run.has_new_obstacle(w, pairs)) {
            const std::int64_t before = run.pair_changes();
            if (!run.pairs_for_runs(w, o.rebound_check_fraction, pairs)) throw SearchFailed{};
            if (run.pair_changes() > before) run.request_rebound();  // only when the new obstacle got pairs
          }
          return o.lambda_smooth * js + lambda_c * jc + o.lambda_feasibility * jd;
        };
        if (run.minimize(q, o.gtol_rebound, pre_rebound, cost) != Run::End::kRebound) break;
        if (++st.rebounds > o.max_rebounds) return Ended{EgoStatus::kOptimizerFailed, "rebounds exhausted"};
      }
      const double hit = run.first_collision(UniformBspline(q, dt));
      if (hit < 0) {
        success = true;
        break;
      }
      if (hit < dt) return Ended{EgoStatus::kOptimizerFailed, "collision within the first knot span"};
      const std::int64_t before = run.pair_changes();
      if (!run.pairs_for_runs(q, 1.0, pairs)) throw SearchFailed{};
      if (run.pair_changes() == before && !run.pairs_for_curve_hit(UniformBspline(q, dt), hit, pairs))
        throw SearchFailed{};
      lambda_c *= 2;
    }
    if (!success) return Ended{EgoStatus::kOptimizerFailed, "collision restarts exhausted"};
    st.rebound_s = since(*rebound_open_);
    rebound_open_.reset();
    return std::nullopt;
  }

  // Refinement: time reallocation (eq. 11) and anisotropic fitting (eq. 12) when a limit is exceeded, the
  // fitness weight doubled at each retry whose curve collides; the stretch fallback when every retry does.
  std::optional<Ended> refine(Run& run) {
    EgoStats& st = r_.stats;
    const EgoOptions& o = o_;
    const int n = n_;
    const double dt = dt_;
    refine_open_ = Clock::now();
    UniformBspline safe(q_, dt);
    const auto [rv, ra, rj] = limit_ratios(safe, o);
    const double ratio = std::max({rv, std::sqrt(ra), o.time_ratio_jerk ? std::cbrt(rj) : 0.0, 1.0});
    const bool exceeded = rv > 1 + o.refine_tolerance || ra > 1 + o.refine_tolerance ||
                          (o.time_ratio_jerk && rj > 1 + o.refine_tolerance);
    r_.trajectory = safe;
    if (exceeded) {
      st.refined = true;
      const double T = safe.duration();
      const int K = n - 2;
      std::vector<Vec3> ref(K), tan(K);
      for (int k = 0; k < K; ++k) {
        const double t = T * k / (K - 1);
        ref[k] = safe.position(t);
        Vec3 v = safe.velocity(t);
        if (v.norm() < 1e-9)
          v = safe.position(std::min(T, t + 1e-3)) - safe.position(std::max(0.0, t - 1e-3));
        tan[k] = v.norm() > 1e-12 ? Vec3(v.normalized()) : Vec3::UnitX();
      }
      // The stretched knot span, the fit to it and the preconditioner are the same for every retry; only the
      // fitness weight changes.
      const double ndt = ratio * dt;
      const UniformBspline fitted =
          o.clamped_fit
              ? UniformBspline::fit_clamped(ref, ndt, p_.start_vel, p_.start_acc, safe.velocity(T),
                                            p_.goal_acc)
              : UniformBspline::fit(ref, ndt, p_.start_vel, p_.start_acc, safe.velocity(T), p_.goal_acc);
      const auto pre_refine =
          smoothness_preconditioner(n, ndt, o.smoothness, o.lambda_smooth, o.precondition);
      double lambda_f = o.lambda_fitness;
      bool refined_ok = false;
      for (int attempt = 0; attempt <= o.max_refine_retries && !refined_ok; ++attempt) {
        st.refine_retries = attempt;
        ControlPoints qr = fitted.control_points();
        ControlPoints gs, gd, gf;
        auto cost = [&](const ControlPoints& w, ControlPoints& g) {
          const double js = smoothness_cost(w, ndt, o.smoothness, &gs);
          const double jd = feasibility_cost(w, ndt, lim_, o.feasibility, &gd);
          const double jf = fitness_cost(w, ref, tan, o.fitness_a2, o.fitness_b2, &gf);
          g = o.lambda_smooth * gs + o.lambda_feasibility * gd + lambda_f * gf;
          st.final_fitness = jf;
          return o.lambda_smooth * js + o.lambda_feasibility * jd + lambda_f * jf;
        };
        run.minimize(qr, o.gtol_refine, pre_refine, cost);
        UniformBspline cand(qr, ndt);
        if (run.first_collision(cand) < 0) {
          r_.trajectory = cand;
          refined_ok = true;
        } else {
          lambda_f *= 2;
        }
      }
      if (!refined_ok) {
        // Fallback (sarbench): stretching the knot span of the collision-free curve keeps its geometry
        // exactly and divides velocity by the ratio and acceleration by its square, so the limits hold.
        if (!o.stretch_fallback || !at_rest_)
          return Ended{EgoStatus::kCollidesAfterRefinement, "the refined curve collides after every retry"};
        r_.trajectory = UniformBspline(q_, ratio * dt);
        st.stretch_fallback = true;
      }
    }
    if (refine_open_) st.refine_s = since(*refine_open_);
    refine_open_.reset();
    return std::nullopt;
  }

  // A refined curve can still exceed the limits (the fitness term pulls its shape); for rest-to-rest plans a
  // final time stretch fixes that without changing the geometry (sarbench's stretch fallback).
  void final_stretch() {
    UniformBspline& b = r_.trajectory;
    const LimitRatios lr = limit_ratios(b, o_);
    const double ratio = std::max({lr.vel, std::sqrt(lr.acc), 1.0});
    if (o_.stretch_fallback && at_rest_ && ratio > 1 + o_.feasibility_tolerance) {
      b.set_dt(b.dt() * ratio);
      st().stretch_fallback = true;
    }
  }

  const Clock::time_point t0_;
  const EgoProblem& p_;
  const Termination& term_;
  const EgoOptions& o_;
  const maps::CollisionMap& map_;
  SegmentSearch search_;
  const FeasibilityLimits lim_;
  const bool at_rest_;
  EgoResult r_;
  ControlPoints q_;  // the control points being optimised
  double dt_ = 0;
  int n_ = 0;
  std::optional<Clock::time_point> rebound_open_, refine_open_;
};

}  // namespace

EgoResult EgoOptimizer::attempt(const EgoProblem& problem, const Termination& termination,
                                const EgoOptions& o) {
  return Attempt(problem, termination, o, {segment_search_planner(), impl_->observer}).run();
}

void EgoOptimizer::set_segment_observer(SegmentObserver observer) {
  impl_->observer = std::move(observer);
}

}  // namespace sarbench::planners::trajopt
