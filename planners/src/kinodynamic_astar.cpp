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
  Vec3 p, v;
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
  const KinodynamicOptions& o = options_;
  const maps::CollisionMap& map = *problem.map;
  const maps::GridGeometry& geo = map.geometry();
  PlanResult r;
  auto finish = [&]() {
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  if (!resolve_endpoints(problem, r)) return finish();
  // The kinodynamic search starts and ends at the given points (snapped ones at voxel centres).
  const Vec3 start = r.start_snapped ? r.start_used : problem.start;
  const Vec3 goal = r.goal_snapped ? r.goal_used : problem.goal;
  r.start_used = start;
  r.goal_used = goal;
  const double res = o.resolution_m > 0 ? o.resolution_m : geo.resolution;
  auto key_of = [&](const Vec3& p) {
    const Vec3 q = (p - geo.origin) / res;
    const auto ix = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(q.x())) + (1 << 20));
    const auto iy = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(q.y())) + (1 << 20));
    const auto iz = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(q.z())) + (1 << 20));
    return ix | (iy << 21) | (iz << 42);
  };
  auto point_free = [&](const Vec3& p) { return !map.blocked_at(p); };
  auto transit = [](const Vec3& p, const Vec3& v, const Vec3& u, double t, Vec3& po, Vec3& vo) {
    po = p + v * t + 0.5 * u * t * t;
    vo = v + u * t;
  };
  // A primitive is free if its check_num samples are, and (dense_check) every chord between samples at
  // most half a voxel apart passes the exact voxel traversal.
  auto primitive_free = [&](const Vec3& p, const Vec3& v, const Vec3& u, double tau) {
    Vec3 q, w;
    for (int k = 1; k <= o.check_num; ++k) {
      transit(p, v, u, tau * k / o.check_num, q, w);
      if (!point_free(q)) return false;
    }
    if (!o.dense_check) return true;
    const double speed_bound = std::max(v.norm(), (v + u * tau).norm()) + 1e-9;
    const int n = std::max(1, static_cast<int>(std::ceil(speed_bound * tau / (0.5 * geo.resolution))));
    Vec3 prev = p;
    for (int k = 1; k <= n; ++k) {
      transit(p, v, u, tau * k / n, q, w);
      if (!maps::segment_free(map, prev, q)) return false;
      prev = q;
    }
    return true;
  };
  const double heu_factor = o.lambda_heu * (1.0 + o.tie_breaker);
  auto heuristic = [&](const Vec3& p, const Vec3& v, double* t_goal) {
    return heu_factor * obvp_cost(p, v, goal, problem.goal_velocity, o.w_time, o.max_vel_mps, t_goal);
  };
  // One-shot: per-axis cubic from (p, v) to (goal, goal_v) over T (Fast-Planner's computeShotTraj).
  struct Shot {
    Vec3 a, b, c, d;
    double T;
  } shot{};
  auto try_shot = [&](const Vec3& p, const Vec3& v, double T) {
    if (!(T > 0)) return false;
    const Vec3 dp = goal - p - v * T, dv = problem.goal_velocity - v;
    Shot s;
    s.a = (1.0 / 6.0) * (-12.0 / (T * T * T) * dp + 6.0 / (T * T) * dv);
    s.b = 0.5 * (6.0 / (T * T) * dp - 2.0 / T * dv);
    s.c = v;
    s.d = p;
    s.T = T;
    if (o.enforce_shot_limits) {
      // Exact limits: acceleration is linear in t (extremes at 0 and T); velocity is quadratic (extremes
      // at 0, T and the vertex of each axis).
      for (int k = 0; k < 3; ++k) {
        const double a0 = 2 * s.b[k], a1 = 6 * s.a[k] * T + 2 * s.b[k];
        if (std::max(std::abs(a0), std::abs(a1)) > o.max_acc_mps2 + 1e-9) return false;
        double vmax = std::max(std::abs(s.c[k]), std::abs((3 * s.a[k] * T + 2 * s.b[k]) * T + s.c[k]));
        if (s.a[k] != 0) {
          const double tv = -s.b[k] / (3 * s.a[k]);
          if (tv > 0 && tv < T) vmax = std::max(vmax, std::abs((3 * s.a[k] * tv + 2 * s.b[k]) * tv + s.c[k]));
        }
        if (vmax > o.max_vel_mps + 1e-9) return false;
      }
    }
    const int n = std::max(
        o.shot_checks,
        o.dense_check ? static_cast<int>(std::ceil((goal - p).norm() / (0.25 * geo.resolution))) : 0);
    Vec3 prev = p;
    for (int k = 1; k <= n; ++k) {
      const double t = T * k / n;
      const Vec3 pos = ((s.a * t + s.b) * t + s.c) * t + s.d;
      if (!point_free(pos)) return false;
      if (o.dense_check && !maps::segment_free(map, prev, pos)) return false;
      prev = pos;
    }
    shot = s;
    return true;
  };

  std::vector<KNode>& nodes = impl_->nodes;
  auto& index = impl_->index;
  int terminal = -1;
  bool reached = false;
  std::int64_t expansions = 0;
  // As in Fast-Planner's replanning: first search keeping the start acceleration for the first
  // expansion; if that finds nothing, search again with the full input set from the start.
  for (int attempt = 0; attempt < 2 && terminal < 0 && r.message.empty(); ++attempt) {
    const bool init_search = attempt == 0;
    nodes.clear();
    index.clear();
    std::priority_queue<KEntry> open;
    nodes.push_back(KNode{start, problem.start_velocity});
    nodes[0].g = 0.0;
    index[key_of(start)] = 0;
    double t_goal = 0;
    open.push({heuristic(start, problem.start_velocity, &t_goal), 0.0, 0});
    ++r.counters.generated;
    const int steps = o.acc_steps;
    const double tol = o.goal_tolerance_m;

    while (!open.empty()) {
      if (expansions >= termination.budget()) {
        r.status = PlanStatus::kBudgetExhausted;
        r.message = "expansion budget exhausted after " + std::to_string(expansions) + " expansions";
        break;
      }
      if ((expansions & 63) == 0 && termination.check(expansions) == StopReason::kDeadline) {
        r.status = PlanStatus::kTimeout;
        r.message = "deadline reached after " + std::to_string(expansions) + " expansions";
        break;
      }
      const KEntry e = open.top();
      open.pop();
      KNode& cur = nodes[e.node];
      if (cur.closed || e.g > cur.g) continue;  // stale entry (lazy re-push)
      cur.closed = true;
      ++expansions;
      const Vec3 cp = cur.p, cv = cur.v;
      const double cg = cur.g;
      const int cid = e.node;
      if (((cp - goal).array().abs() <= tol).all()) {
        double T;
        obvp_cost(cp, cv, goal, problem.goal_velocity, o.w_time, o.max_vel_mps, &T);
        // The reference tries the OBVP time only; with limits enforced, longer times often satisfy them.
        bool ok = false;
        for (const double scale : {1.0, 1.25, 1.5, 2.0, 3.0}) {
          if (scale > 1.0 && !o.enforce_shot_limits) break;
          if ((ok = try_shot(cp, cv, T * scale))) break;
        }
        if (ok) {
          terminal = cid;
          reached = true;
          break;
        }
      }
      if (o.horizon_m > 0 && (cp - start).norm() >= o.horizon_m) {
        terminal = cid;
        break;
      }
      // Inputs and durations: the first expansion keeps the start acceleration over init_durations durations.
      std::vector<std::pair<Vec3, double>> inputs;
      if (cid == 0 && init_search) {
        for (int k = 1; k <= o.init_durations; ++k)
          inputs.emplace_back(problem.start_acceleration, o.init_max_tau_s * k / o.init_durations);
      } else {
        for (int ix = -steps; ix <= steps; ++ix)
          for (int iy = -steps; iy <= steps; ++iy)
            for (int iz = -steps; iz <= steps; ++iz)
              inputs.emplace_back(Vec3(ix, iy, iz) * (o.max_acc_mps2 / steps), o.max_tau_s);
      }
      const std::uint64_t cur_key = key_of(cp);
      std::unordered_map<std::uint64_t, std::pair<double, std::size_t>> best_child;  // voxel -> (f, slot)
      struct Child {
        Vec3 p, v, u;
        double tau, g, f;
        std::uint64_t key;
      };
      std::vector<Child> children;
      for (const auto& [u, tau] : inputs) {
        Vec3 p2, v2;
        transit(cp, cv, u, tau, p2, v2);
        if (!geo.contains(p2)) continue;
        const std::uint64_t k2 = key_of(p2);
        if (k2 == cur_key) continue;
        const auto it = index.find(k2);
        if (it != index.end() && nodes[it->second].closed) continue;
        if (v2.cwiseAbs().maxCoeff() > o.max_vel_mps + 1e-9) continue;
        if (!primitive_free(cp, cv, u, tau)) continue;
        const double g2 = cg + (u.squaredNorm() + o.w_time) * tau;
        const double f2 = g2 + heuristic(p2, v2, nullptr);
        const auto b = best_child.find(k2);
        if (b == best_child.end()) {
          best_child[k2] = {f2, children.size()};
          children.push_back({p2, v2, u, tau, g2, f2, k2});
        } else if (f2 < b->second.first) {
          b->second.first = f2;
          children[b->second.second] = {p2, v2, u, tau, g2, f2, k2};
        }
      }
      for (const Child& c : children) {
        const auto it = index.find(c.key);
        int id;
        if (it == index.end()) {
          if (static_cast<int>(nodes.size()) >= o.max_nodes) {
            r.status = PlanStatus::kBudgetExhausted;
            r.message = "node pool of " + std::to_string(o.max_nodes) + " nodes exhausted (max_nodes)";
            break;
          }
          id = static_cast<int>(nodes.size());
          nodes.push_back(KNode{});
          index[c.key] = id;
        } else {
          id = it->second;
          if (c.g >= nodes[id].g) continue;
        }
        KNode& n = nodes[id];
        n.p = c.p;
        n.v = c.v;
        n.u = c.u;
        n.tau = c.tau;
        n.g = c.g;
        n.parent = cid;
        open.push({c.f, c.g, id});
        ++r.counters.generated;
      }
      r.counters.peak_open =
          std::max<std::int64_t>(r.counters.peak_open, static_cast<std::int64_t>(open.size()));
      if (r.status == PlanStatus::kBudgetExhausted) break;
    }
  }
  r.counters.expansions = expansions;
  r.counters.peak_memory_bytes = static_cast<std::int64_t>(nodes.size() * sizeof(KNode) + index.size() * 32 +
                                                           r.counters.peak_open * sizeof(KEntry));
  if (terminal < 0) {
    if (r.message.empty()) {
      r.status = PlanStatus::kNoPath;
      r.message = "no kinodynamically feasible path found (" + std::to_string(expansions) + " expansions)";
    }
    return finish();
  }
  // Trajectory: the primitives from the start to the terminal node, then the one-shot segment.
  std::vector<int> chain;
  for (int id = terminal; id >= 0; id = nodes[id].parent) chain.push_back(id);
  std::reverse(chain.begin(), chain.end());
  const double dt = o.sample_dt_s;
  double t_total = 0;
  auto add = [&](double t, const Vec3& p, const Vec3& v, const Vec3& a) {
    r.trajectory.push_back({t, p, v, a});
  };
  for (std::size_t k = 1; k < chain.size(); ++k) {
    const KNode& par = nodes[chain[k - 1]];
    const KNode& n = nodes[chain[k]];
    for (double t = 0; t < n.tau - 1e-12; t += dt) {
      Vec3 p, v;
      transit(par.p, par.v, n.u, t, p, v);
      add(t_total + t, p, v, n.u);
    }
    t_total += n.tau;
  }
  if (reached) {
    for (double t = 0; t < shot.T - 1e-12; t += dt) {
      add(t_total + t, ((shot.a * t + shot.b) * t + shot.c) * t + shot.d,
          (3 * shot.a * t + 2 * shot.b) * t + shot.c, 6 * shot.a * t + 2 * shot.b);
    }
    t_total += shot.T;
    add(t_total, goal, problem.goal_velocity, 6 * shot.a * shot.T + 2 * shot.b);
  } else {
    const KNode& last = nodes[terminal];
    add(t_total, last.p, last.v, last.u);
  }
  for (const StateSample& s : r.trajectory) r.waypoints.push_back(s.p);
  r.trajectory_duration_s = t_total;
  r.length_m = polyline_length(r.waypoints);
  r.cost = nodes[terminal].g + (reached ? (o.w_time * shot.T) : 0.0);
  if (reached) {
    r.status = PlanStatus::kSolved;
  } else {
    r.status = PlanStatus::kApproximate;
    r.message = "reached the planning horizon of " + std::to_string(o.horizon_m) +
                " m before the goal (partial path)";
  }
  return finish();
}

}  // namespace sarbench::planners
