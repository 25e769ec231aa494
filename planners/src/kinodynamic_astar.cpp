#include "sarbench/planners/kinodynamic_astar.hpp"

#include <chrono>
#include <cmath>
#include <queue>
#include <unordered_map>

#include "sarbench/maps/raycast.hpp"

namespace sarbench::planners {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Real roots of x^3 + a x^2 + b x + c = 0.
std::vector<double> cubic_roots(double a, double b, double c) {
  const double q = (a * a - 3 * b) / 9, r = (2 * a * a * a - 9 * a * b + 27 * c) / 54;
  std::vector<double> out;
  if (r * r < q * q * q) {
    const double th = std::acos(std::clamp(r / std::sqrt(q * q * q), -1.0, 1.0)), sq = -2 * std::sqrt(q);
    out = {sq * std::cos(th / 3) - a / 3, sq * std::cos((th + 2 * M_PI) / 3) - a / 3,
           sq * std::cos((th - 2 * M_PI) / 3) - a / 3};
  } else {
    const double A = -std::copysign(std::cbrt(std::abs(r) + std::sqrt(r * r - q * q * q)), r);
    const double B = A == 0 ? 0 : q / A;
    out = {A + B - a / 3};
  }
  return out;
}

void quadratic_roots(double b, double c, std::vector<double>& out) {  // x^2 + b x + c = 0
  const double d = b * b - 4 * c;
  if (d < 0) return;
  const double s = std::sqrt(d);
  out.push_back((-b + s) / 2);
  out.push_back((-b - s) / 2);
}

}  // namespace

std::vector<double> obvp_time_roots(double rho, double c3, double c2, double c1) {
  // Depressed quartic x^4 + p x^2 + q x + r = 0, factored as (x^2 + s x + t)(x^2 - s x + u) with
  // S = s^2 a positive root of S^3 + 2p S^2 + (p^2 - 4r) S - q^2 = 0 (Ferrari).
  const double p = c3 / rho, q = c2 / rho, r = c1 / rho;
  std::vector<double> xs;
  if (std::abs(q) < 1e-14) {
    std::vector<double> zs;
    quadratic_roots(p, r, zs);
    for (const double z : zs)
      if (z >= 0) xs.push_back(std::sqrt(z));
  } else {
    double S = 0;
    for (const double v : cubic_roots(2 * p, p * p - 4 * r, -q * q)) S = std::max(S, v);
    if (S > 0) {
      const double s = std::sqrt(S);
      quadratic_roots(s, (p + S - q / s) / 2, xs);
      quadratic_roots(-s, (p + S + q / s) / 2, xs);
    }
  }
  std::vector<double> out;
  for (double x : xs) {
    for (int k = 0; k < 3; ++k) {  // polish with Newton steps
      const double f = ((x * x + p) * x + q) * x + r, df = (4 * x * x + 2 * p) * x + q;
      if (df == 0) break;
      x -= f / df;
    }
    if (x > 0 && std::isfinite(x)) out.push_back(x);
  }
  return out;
}

double obvp_cost(const Vec3& p0, const Vec3& v0, const Vec3& p1, const Vec3& v1, double rho, double max_vel,
                 double* optimal_time) {
  const Vec3 dp = p1 - p0;
  const double c1 = -36 * dp.dot(dp), c2 = 24 * (v0 + v1).dot(dp),
               c3 = -4 * (v0.dot(v0) + v0.dot(v1) + v1.dot(v1));
  const double t_bar = dp.lpNorm<Eigen::Infinity>() / (0.5 * max_vel);
  std::vector<double> ts = obvp_time_roots(rho, c3, c2, c1);
  ts.push_back(t_bar);
  double cost = kInf, best_t = t_bar;
  for (const double t : ts) {
    if (t < t_bar || t <= 0) continue;
    const double c = -c1 / (3 * t * t * t) - c2 / (2 * t * t) - c3 / t + rho * t;
    if (c < cost) {
      cost = c;
      best_t = t;
    }
  }
  if (!std::isfinite(cost)) cost = 0.0;  // dp = 0 and v0 = v1 = 0
  if (optimal_time) *optimal_time = best_t;
  return cost;
}

namespace {

struct KNode {
  Vec3 p = Vec3::Zero(), v = Vec3::Zero();
  Vec3 u = Vec3::Zero();  // input from the parent
  double tau = 0.0;       // duration from the parent
  double g = kInf;
  int parent = -1;
  bool closed = false;
};

struct KEntry {
  double f;
  double g;
  int node;
  bool operator<(const KEntry& o) const { return f > o.f || (f == o.f && node > o.node); }  // min-heap
};

}  // namespace

namespace {

void transit(const Vec3& p, const Vec3& v, const Vec3& u, double t, Vec3& po, Vec3& vo) {
  po = p + v * t + 0.5 * u * t * t;
  vo = v + u * t;
}

// One-shot: per-axis cubic a t^3 + b t^2 + c t + d from a node to the goal over T (Fast-Planner's
// computeShotTraj).
struct Shot {
  Vec3 a, b, c, d;
  double T;
  Vec3 position(double t) const { return ((a * t + b) * t + c) * t + d; }
  Vec3 velocity(double t) const { return (3 * a * t + 2 * b) * t + c; }
  Vec3 acceleration(double t) const { return 6 * a * t + 2 * b; }
};

struct Child {
  Vec3 p, v, u;
  double tau, g, f;
  std::uint64_t key;
};

// One solve from start to goal: the search (run), then the trajectory of its terminal node (finish).
class KinoSearch {
 public:
  KinoSearch(const KinodynamicOptions& o, const PlanningProblem& problem, const Vec3& start, const Vec3& goal,
             std::vector<KNode>& nodes, std::unordered_map<std::uint64_t, int>& index, PlanResult& r)
      : o_(o),
        problem_(problem),
        map_(*problem.map),
        geo_(map_.geometry()),
        start_(start),
        goal_(goal),
        res_(o.resolution_m > 0 ? o.resolution_m : geo_.resolution),
        heu_factor_(o.lambda_heu * (1.0 + o.tie_breaker)),
        nodes_(nodes),
        index_(index),
        r_(r) {}

  // As in Fast-Planner's replanning: first search keeping the start acceleration for the first
  // expansion; if that finds nothing, search again with the full input set from the start.
  void run(const Termination& termination) {
    for (int attempt = 0; attempt < 2 && terminal_ < 0 && r_.message.empty(); ++attempt)
      search(attempt == 0, termination);
    r_.counters.expansions = expansions_;
    r_.counters.peak_memory_bytes = static_cast<std::int64_t>(
        nodes_.size() * sizeof(KNode) + index_.size() * 32 + r_.counters.peak_open * sizeof(KEntry));
  }

  // The result: the path to the terminal node (and the one-shot segment), or why there is none.
  void finish() {
    if (terminal_ < 0) {
      if (r_.message.empty()) {
        r_.status = PlanStatus::kNoPath;
        r_.message =
            "no kinodynamically feasible path found (" + std::to_string(expansions_) + " expansions)";
      }
      return;
    }
    sample_trajectory();
    for (const StateSample& s : r_.trajectory) r_.waypoints.push_back(s.p);
    r_.length_m = polyline_length(r_.waypoints);
    r_.cost = nodes_[terminal_].g + (reached_ ? (o_.w_time * shot_.T) : 0.0);
    if (reached_) {
      r_.status = PlanStatus::kSolved;
    } else {
      r_.status = PlanStatus::kApproximate;
      r_.message = "reached the planning horizon of " + std::to_string(o_.horizon_m) +
                   " m before the goal (partial path)";
    }
  }

 private:
  void search(bool init_search, const Termination& termination);
  bool stop_for(const Termination& termination);
  bool ends_search(int id);
  std::vector<std::pair<Vec3, double>> inputs(int id, bool init_search) const;
  std::vector<Child> children(int id, bool init_search) const;
  bool push(const std::vector<Child>& children, int parent, std::priority_queue<KEntry>& open);
  void sample_trajectory();

  std::uint64_t key_of(const Vec3& p) const {
    const Vec3 q = (p - geo_.origin) / res_;
    const auto ix = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(q.x())) + (1 << 20));
    const auto iy = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(q.y())) + (1 << 20));
    const auto iz = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(q.z())) + (1 << 20));
    return ix | (iy << 21) | (iz << 42);
  }
  bool point_free(const Vec3& p) const { return !map_.blocked_at(p); }
  bool primitive_free(const Vec3& p, const Vec3& v, const Vec3& u, double tau) const;
  double heuristic(const Vec3& p, const Vec3& v, double* t_goal) const {
    return heu_factor_ * obvp_cost(p, v, goal_, problem_.goal_velocity, o_.w_time, o_.max_vel_mps, t_goal);
  }
  bool shot_within_limits(const Shot& s) const;
  bool try_shot(const Vec3& p, const Vec3& v, double T);

  const KinodynamicOptions& o_;
  const PlanningProblem& problem_;
  const maps::CollisionMap& map_;
  const maps::GridGeometry& geo_;
  const Vec3 start_, goal_;
  const double res_, heu_factor_;
  std::vector<KNode>& nodes_;
  std::unordered_map<std::uint64_t, int>& index_;
  PlanResult& r_;
  Shot shot_{};
  int terminal_ = -1;
  bool reached_ = false;
  std::int64_t expansions_ = 0;
};

// A primitive is free if its check_num samples are, and (dense_check) every chord between samples at
// most half a voxel apart passes the exact voxel traversal.
bool KinoSearch::primitive_free(const Vec3& p, const Vec3& v, const Vec3& u, double tau) const {
  Vec3 q, w;
  for (int k = 1; k <= o_.check_num; ++k) {
    transit(p, v, u, tau * k / o_.check_num, q, w);
    if (!point_free(q)) return false;
  }
  if (!o_.dense_check) return true;
  const double speed_bound = std::max(v.norm(), (v + u * tau).norm()) + 1e-9;
  const int n = std::max(1, static_cast<int>(std::ceil(speed_bound * tau / (0.5 * geo_.resolution))));
  Vec3 prev = p;
  for (int k = 1; k <= n; ++k) {
    transit(p, v, u, tau * k / n, q, w);
    if (!maps::segment_free(map_, prev, q)) return false;
    prev = q;
  }
  return true;
}

// Exact limits: acceleration is linear in t (extremes at 0 and T); velocity is quadratic (extremes at 0, T
// and the vertex of each axis).
bool KinoSearch::shot_within_limits(const Shot& s) const {
  const double T = s.T;
  for (int k = 0; k < 3; ++k) {
    const double a0 = 2 * s.b[k], a1 = 6 * s.a[k] * T + 2 * s.b[k];
    if (std::max(std::abs(a0), std::abs(a1)) > o_.max_acc_mps2 + 1e-9) return false;
    double vmax = std::max(std::abs(s.c[k]), std::abs((3 * s.a[k] * T + 2 * s.b[k]) * T + s.c[k]));
    if (s.a[k] != 0) {
      const double tv = -s.b[k] / (3 * s.a[k]);
      if (tv > 0 && tv < T) vmax = std::max(vmax, std::abs((3 * s.a[k] * tv + 2 * s.b[k]) * tv + s.c[k]));
    }
    if (vmax > o_.max_vel_mps + 1e-9) return false;
  }
  return true;
}

// The one-shot segment from (p, v) to the goal over T, if it is free (and within the limits when they are
// enforced); it becomes shot_.
bool KinoSearch::try_shot(const Vec3& p, const Vec3& v, double T) {
  if (!(T > 0)) return false;
  const Vec3 dp = goal_ - p - v * T, dv = problem_.goal_velocity - v;
  Shot s;
  s.a = (1.0 / 6.0) * (-12.0 / (T * T * T) * dp + 6.0 / (T * T) * dv);
  s.b = 0.5 * (6.0 / (T * T) * dp - 2.0 / T * dv);
  s.c = v;
  s.d = p;
  s.T = T;
  if (o_.enforce_shot_limits && !shot_within_limits(s)) return false;
  const int n = std::max(
      o_.shot_checks,
      o_.dense_check ? static_cast<int>(std::ceil((goal_ - p).norm() / (0.25 * geo_.resolution))) : 0);
  Vec3 prev = p;
  for (int k = 1; k <= n; ++k) {
    const Vec3 pos = s.position(T * k / n);
    if (!point_free(pos)) return false;
    if (o_.dense_check && !maps::segment_free(map_, prev, pos)) return false;
    prev = pos;
  }
  shot_ = s;
  return true;
}

// Budget and deadline (checked every 64 expansions): true, with the status set, when the search must stop.
bool KinoSearch::stop_for(const Termination& termination) {
  if (expansions_ >= termination.budget()) {
    r_.status = PlanStatus::kBudgetExhausted;
    r_.message = "expansion budget exhausted after " + std::to_string(expansions_) + " expansions";
    return true;
  }
  if ((expansions_ & 63) == 0 && termination.check(expansions_) == StopReason::kDeadline) {
    r_.status = PlanStatus::kTimeout;
    r_.message = "deadline reached after " + std::to_string(expansions_) + " expansions";
    return true;
  }
  return false;
}

// Whether the search ends at the expanded node `id`: a one-shot segment connects it to the goal (within
// goal_tolerance of it), or it lies at the horizon.
bool KinoSearch::ends_search(int id) {
  const Vec3 cp = nodes_[id].p, cv = nodes_[id].v;
  if (((cp - goal_).array().abs() <= o_.goal_tolerance_m).all()) {
    double T;
    obvp_cost(cp, cv, goal_, problem_.goal_velocity, o_.w_time, o_.max_vel_mps, &T);
    // The reference tries the OBVP time only; with limits enforced, longer times often satisfy them.
    for (const double scale : {1.0, 1.25, 1.5, 2.0, 3.0}) {
      if (scale > 1.0 && !o_.enforce_shot_limits) break;
      if (try_shot(cp, cv, T * scale)) {
        terminal_ = id;
        reached_ = true;
        return true;
      }
    }
  }
  if (o_.horizon_m > 0 && (cp - start_).norm() >= o_.horizon_m) {
    terminal_ = id;
    return true;
  }
  return false;
}

// Inputs and durations: the first expansion keeps the start acceleration over init_durations durations.
std::vector<std::pair<Vec3, double>> KinoSearch::inputs(int id, bool init_search) const {
  std::vector<std::pair<Vec3, double>> out;
  const int steps = o_.acc_steps;
  if (id == 0 && init_search) {
    for (int k = 1; k <= o_.init_durations; ++k)
      out.emplace_back(problem_.start_acceleration, o_.init_max_tau_s * k / o_.init_durations);
  } else {
    for (int ix = -steps; ix <= steps; ++ix)
      for (int iy = -steps; iy <= steps; ++iy)
        for (int iz = -steps; iz <= steps; ++iz)
          out.emplace_back(Vec3(ix, iy, iz) * (o_.max_acc_mps2 / steps), o_.max_tau_s);
  }
  return out;
}

// The free, feasible successors of node `id` in other voxels than its own and not closed: the one of
// least f per voxel.
std::vector<Child> KinoSearch::children(int id, bool init_search) const {
  const KNode& cur = nodes_[id];
  const std::uint64_t cur_key = key_of(cur.p);
  std::unordered_map<std::uint64_t, std::pair<double, std::size_t>> best_child;  // voxel -> (f, slot)
  std::vector<Child> out;
  for (const auto& [u, tau] : inputs(id, init_search)) {
    Vec3 p2, v2;
    transit(cur.p, cur.v, u, tau, p2, v2);
    if (!geo_.contains(p2)) continue;
    const std::uint64_t k2 = key_of(p2);
    if (k2 == cur_key) continue;
    const auto it = index_.find(k2);
    if (it != index_.end() && nodes_[it->second].closed) continue;
    if (v2.cwiseAbs().maxCoeff() > o_.max_vel_mps + 1e-9) continue;
    if (!primitive_free(cur.p, cur.v, u, tau)) continue;
    const double g2 = cur.g + (u.squaredNorm() + o_.w_time) * tau;
    const double f2 = g2 + heuristic(p2, v2, nullptr);
    const auto b = best_child.find(k2);
    if (b == best_child.end()) {
      best_child[k2] = {f2, out.size()};
      out.push_back({p2, v2, u, tau, g2, f2, k2});
    } else if (f2 < b->second.first) {
      b->second.first = f2;
      out[b->second.second] = {p2, v2, u, tau, g2, f2, k2};
    }
  }
  return out;
}

// Opens or improves the children's nodes; false (status set) when the node pool is exhausted.
bool KinoSearch::push(const std::vector<Child>& children, int parent, std::priority_queue<KEntry>& open) {
  for (const Child& c : children) {
    const auto it = index_.find(c.key);
    int id;
    if (it == index_.end()) {
      if (static_cast<int>(nodes_.size()) >= o_.max_nodes) {
        r_.status = PlanStatus::kBudgetExhausted;
        r_.message = "node pool of " + std::to_string(o_.max_nodes) + " nodes exhausted (max_nodes)";
        return false;
      }
      id = static_cast<int>(nodes_.size());
      nodes_.push_back(KNode{});
      index_[c.key] = id;
    } else {
      id = it->second;
      if (c.g >= nodes_[id].g) continue;
    }
    KNode& n = nodes_[id];
    n.p = c.p;
    n.v = c.v;
    n.u = c.u;
    n.tau = c.tau;
    n.g = c.g;
    n.parent = parent;
    open.push({c.f, c.g, id});
    ++r_.counters.generated;
  }
  return true;
}

void KinoSearch::search(bool init_search, const Termination& termination) {
  nodes_.clear();
  index_.clear();
  std::priority_queue<KEntry> open;
  nodes_.push_back(KNode{start_, problem_.start_velocity});
  nodes_[0].g = 0.0;
  index_[key_of(start_)] = 0;
  double t_goal = 0;
  open.push({heuristic(start_, problem_.start_velocity, &t_goal), 0.0, 0});
  ++r_.counters.generated;
  while (!open.empty()) {
    if (stop_for(termination)) return;
    const KEntry e = open.top();
    open.pop();
    KNode& cur = nodes_[e.node];
    if (cur.closed || e.g > cur.g) continue;  // stale entry (lazy re-push)
    cur.closed = true;
    ++expansions_;
    if (ends_search(e.node)) return;
    const bool pushed = push(children(e.node, init_search), e.node, open);
    r_.counters.peak_open =
        std::max<std::int64_t>(r_.counters.peak_open, static_cast<std::int64_t>(open.size()));
    if (!pushed) return;
  }
}

// Trajectory: the primitives from the start to the terminal node, then the one-shot segment.
void KinoSearch::sample_trajectory() {
  std::vector<int> chain;
  for (int id = terminal_; id >= 0; id = nodes_[id].parent) chain.push_back(id);
  std::reverse(chain.begin(), chain.end());
  const double dt = o_.sample_dt_s;
  double t_total = 0;
  auto add = [&](double t, const Vec3& p, const Vec3& v, const Vec3& a) {
    r_.trajectory.push_back({t, p, v, a});
  };
  for (std::size_t k = 1; k < chain.size(); ++k) {
    const KNode& par = nodes_[chain[k - 1]];
    const KNode& n = nodes_[chain[k]];
    for (double t = 0; t < n.tau - 1e-12; t += dt) {
      Vec3 p, v;
      transit(par.p, par.v, n.u, t, p, v);
      add(t_total + t, p, v, n.u);
    }
    t_total += n.tau;
  }
  if (reached_) {
    for (double t = 0; t < shot_.T - 1e-12; t += dt)
      add(t_total + t, shot_.position(t), shot_.velocity(t), shot_.acceleration(t));
    t_total += shot_.T;
    add(t_total, goal_, problem_.goal_velocity, shot_.acceleration(shot_.T));
  } else {
    const KNode& last = nodes_[terminal_];
    add(t_total, last.p, last.v, last.u);
  }
  r_.trajectory_duration_s = t_total;
}

}  // namespace

struct KinodynamicAStarPlanner::Impl {
  std::vector<KNode> nodes;
  std::unordered_map<std::uint64_t, int> index;
};

KinodynamicAStarPlanner::KinodynamicAStarPlanner() : impl_(std::make_unique<Impl>()) {
  spec_.name = "kino_astar";
  spec_.description =
      "Fast-Planner's kinodynamic A* (hybrid (p, v) search, OBVP heuristic, one-shot goal connection)";
  spec_.optimal = false;
  spec_.kinodynamic = true;
  KinodynamicOptions& o = options_;
  params_.declare_double("max_tau", &o.max_tau_s, "primitive duration, s", 0.01, 10);
  params_.declare_double("init_max_tau", &o.init_max_tau_s, "first-expansion longest duration, s", 0.01, 10);
  params_.declare_int("init_durations", &o.init_durations, "first-expansion durations", 1, 200);
  params_.declare_double("max_vel", &o.max_vel_mps, "velocity limit per axis, m/s", 0.01, 100);
  params_.declare_double("max_acc", &o.max_acc_mps2, "acceleration limit per axis, m/s^2", 0.01, 100);
  params_.declare_int("acc_steps", &o.acc_steps, "inputs per axis = 2*acc_steps+1", 1, 10);
  params_.declare_double("w_time", &o.w_time, "time weight rho", 0, 1e6);
  params_.declare_double("lambda_heu", &o.lambda_heu, "heuristic weight", 0, 1e3);
  params_.declare_double("tie_breaker", &o.tie_breaker, "OBVP cost factor minus one", 0, 10);
  params_.declare_double("horizon", &o.horizon_m,
                         "stop with a partial path this far from the start, m (0: none)", 0, 1e6);
  params_.declare_double("goal_tolerance", &o.goal_tolerance_m,
                         "one-shot attempts within this box of the goal, m", 0, 100);
  params_.declare_double("resolution", &o.resolution_m, "node voxel size, m (0: the map's)", 0, 10);
  params_.declare_int("check_num", &o.check_num, "collision samples per primitive", 1, 1000);
  params_.declare_bool("dense_check", &o.dense_check, "also check chords between half-voxel samples exactly");
  params_.declare_int("max_nodes", &o.max_nodes, "node pool size", 1, 100000000);
  params_.declare_bool("enforce_shot_limits", &o.enforce_shot_limits,
                       "enforce max_vel/max_acc on the one-shot segment (false: the reference)");
  params_.declare_int("shot_checks", &o.shot_checks, "samples of the one-shot segment", 1, 10000);
  params_.declare_double("sample_dt", &o.sample_dt_s, "spacing of returned trajectory samples, s", 0.001, 1);
}

KinodynamicAStarPlanner::~KinodynamicAStarPlanner() = default;

PlanResult KinodynamicAStarPlanner::solve(const PlanningProblem& problem, const Termination& termination) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r;
  if (resolve_endpoints(problem, r)) {
    // The kinodynamic search starts and ends at the given points (snapped ones at voxel centres).
    r.start_used = r.start_snapped ? r.start_used : problem.start;
    r.goal_used = r.goal_snapped ? r.goal_used : problem.goal;
    KinoSearch search(options_, problem, r.start_used, r.goal_used, impl_->nodes, impl_->index, r);
    search.run(termination);
    search.finish();
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace sarbench::planners
