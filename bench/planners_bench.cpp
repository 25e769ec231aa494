// Micro-benchmarks of the grid searches (Google Benchmark; not part of ctest). Expansions per second
// are reported as a counter, next to a straightforward dense-array A* with std::priority_queue measured
// in the same run, so the two can be compared as a ratio on a noisy shared machine. Also: EGO replans
// (ego/..., the median replan time of fixed queries) and closed-loop missions (mission/...).
//
//   build/bench/planners_bench --benchmark_counters_tabular=true [--benchmark_filter=...]
// Needs SARBENCH_DATA (the shared data folder) for the MovingAI maps; the forest world is generated.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <queue>

#include "sarbench/eval/queries.hpp"
#include "sarbench/maps/generators.hpp"
#include "sarbench/maps_io/io.hpp"
#include "sarbench/planners/registry.hpp"
#include "sarbench/sim/mission.hpp"

namespace {

using namespace sarbench;

struct World {
  maps::VoxelGrid grid;
  maps::CollisionMap map;
  std::vector<eval::Query> queries;
};

const World* world(const std::string& name) {
  static std::map<std::string, std::unique_ptr<World>> cache;
  auto& w = cache[name];
  if (w) return w.get();
  auto nw = std::make_unique<World>();
  if (name == "forest") {
    nw->grid = maps::generate_forest(maps::ForestOptions{});
    nw->map = maps::CollisionMap(nw->grid, {0.099, maps::InflationKernel::kCube}, maps::UnknownPolicy::kFree);
    nw->queries = eval::random_queries(nw->map, 100, 1, 10.0);
  } else {
    const char* data = std::getenv("SARBENCH_DATA");
    if (!data) return nullptr;
    const std::string path = std::string(data) + "/worlds/movingai3d/" + name + ".3dmap";
    nw->grid = maps::load_world(path).grid;
    nw->map = maps::CollisionMap(nw->grid, {}, maps::UnknownPolicy::kFree);
    auto all = eval::load_3dscen(path + ".3dscen", nw->grid.geometry());
    for (std::size_t i = 0; i < all.size(); i += 50) nw->queries.push_back(all[i]);  // 200 queries
  }
  w = std::move(nw);
  return w.get();
}

void run_planner(benchmark::State& state, const std::string& map, const std::string& planner) {
  const World* w = world(map);
  if (!w) {
    state.SkipWithError("SARBENCH_DATA not set");
    return;
  }
  auto p = planners::default_registry().create(planner);
  // One untimed pass first, so that the planner's buffers have grown to their steady-state sizes (as in
  // any long run; the dense baseline's arrays are also allocated before its timed loop). Without it perf put
  // 5 % of DA1 A*'s samples in the page-fault handler, nearly all in the first iteration.
  for (const auto& q : w->queries) {
    planners::PlanningProblem prob{&w->map, q.start, q.goal};
    benchmark::DoNotOptimize(p->solve(prob, planners::Termination::after_seconds(10)).cost);
  }
  std::int64_t expansions = 0, queries = 0;
  for (auto _ : state) {
    for (const auto& q : w->queries) {
      planners::PlanningProblem prob{&w->map, q.start, q.goal};
      const auto r = p->solve(prob, planners::Termination::after_seconds(10));
      expansions += r.counters.expansions;
      ++queries;
      benchmark::DoNotOptimize(r.cost);
    }
  }
  state.counters["expansions_per_s"] =
      benchmark::Counter(static_cast<double>(expansions), benchmark::Counter::kIsRate);
  state.counters["queries_per_s"] =
      benchmark::Counter(static_cast<double>(queries), benchmark::Counter::kIsRate);
}

// The baseline the issue quotes: dense per-voxel arrays, std::priority_queue, same cost model.
void run_dense_baseline(benchmark::State& state, const std::string& map) {
  const World* w = world(map);
  if (!w) {
    state.SkipWithError("SARBENCH_DATA not set");
    return;
  }
  const maps::GridGeometry& g = w->map.geometry();
  const std::size_t n = static_cast<std::size_t>(g.num_voxels());
  // Per-voxel arrays stamped with a query number, so that no query pays for clearing the whole map.
  std::vector<double> dist_raw(n);
  std::vector<std::uint32_t> seen(n, 0), closed(n, 0);
  std::uint32_t stamp = 0;
  std::int64_t expansions = 0;
  for (auto _ : state) {
    for (const auto& q : w->queries) {
      ++stamp;
      auto dist_at = [&](std::int64_t l) -> double& {
        if (seen[l] != stamp) {
          seen[l] = stamp;
          dist_raw[l] = INFINITY;
        }
        return dist_raw[l];
      };
      const maps::Index3 s = g.index_of(q.start), t = g.index_of(q.goal);
      auto h = [&](const maps::Index3& a) {
        const double d0 = std::abs(a.x() - t.x()), d1 = std::abs(a.y() - t.y()), d2 = std::abs(a.z() - t.z());
        const double lo = std::min({d0, d1, d2}), hi = std::max({d0, d1, d2}), mid = d0 + d1 + d2 - lo - hi;
        return (std::sqrt(3.0) * lo + std::sqrt(2.0) * (mid - lo) + (hi - mid)) * g.resolution;
      };
      using E = std::pair<double, std::int64_t>;
      std::priority_queue<E, std::vector<E>, std::greater<E>> pq;
      dist_at(g.linear(s)) = 0;
      pq.push({h(s), g.linear(s)});
      while (!pq.empty()) {
        const auto [f, l] = pq.top();
        pq.pop();
        if (closed[l] == stamp) continue;
        closed[l] = stamp;
        ++expansions;
        const maps::Index3 a = g.unlinear(l);
        if (a == t) break;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              if (!dx && !dy && !dz) continue;
              bool ok = true;
              for (int bz = std::min(0, dz); bz <= std::max(0, dz) && ok; ++bz)
                for (int by = std::min(0, dy); by <= std::max(0, dy) && ok; ++by)
                  for (int bx = std::min(0, dx); bx <= std::max(0, dx) && ok; ++bx)
                    if ((bx || by || bz) && w->map.blocked(a.x() + bx, a.y() + by, a.z() + bz)) ok = false;
              if (!ok) continue;
              const maps::Index3 b = a + maps::Index3(dx, dy, dz);
              const std::int64_t lb = g.linear(b);
              const double nd = dist_at(l) + std::sqrt(double(dx * dx + dy * dy + dz * dz)) * g.resolution;
              if (nd < dist_at(lb)) {
                dist_at(lb) = nd;
                pq.push({nd + h(b), lb});
              }
            }
      }
    }
  }
  state.counters["expansions_per_s"] =
      benchmark::Counter(static_cast<double>(expansions), benchmark::Counter::kIsRate);
}

void register_all() {
  for (const std::string map : {"DA1", "Complex", "forest"}) {
    for (const std::string planner : {"astar", "bidir_astar", "dijkstra"}) {
      if (planner == "dijkstra" && map != "Complex") continue;  // seconds per query elsewhere
      benchmark::RegisterBenchmark(("search/" + map + "/" + planner).c_str(),
                                   [=](benchmark::State& s) { run_planner(s, map, planner); })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(planner == "dijkstra" ? 1 : 3);
    }
    benchmark::RegisterBenchmark(("search/" + map + "/dense_pq_astar_baseline").c_str(),
                                 [=](benchmark::State& s) { run_dense_baseline(s, map); })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(3);
  }
}

// EGO local replanning as in scripts/bench_ego (forest world, inflated 0.099 m, 7.5 m local goals at 1 m,
// polynomial initialisation, the reference's cost terms): 60 fixed queries per iteration, each replan timed.
// Counters: the median replan in microseconds over all iterations, and the cost evaluations and successes
// per pass (identical between builds unless the optimizer's arithmetic changed).
void bm_ego(benchmark::State& state, int pillars, const std::string& search) {
  maps::ForestOptions fo;
  fo.pillars = pillars;
  static std::map<int, std::unique_ptr<World>> cache;
  auto& w = cache[pillars];
  if (!w) {
    w = std::make_unique<World>();
    w->grid = maps::generate_forest(fo);
    w->map = maps::CollisionMap(w->grid, {0.099, maps::InflationKernel::kCube}, maps::UnknownPolicy::kFree);
    w->queries = eval::random_local_queries(w->map, 60, 7, 7.5, 1.0);
  }
  planners::trajopt::EgoOptimizer ego;
  for (const auto& [k, v] : std::map<std::string, std::string>{{"smoothness", "reference"},
                                                               {"feasibility", "reference"},
                                                               {"time_ratio_jerk", "false"},
                                                               {"segment_search", search}})
    ego.params().set(k, v, "planners_bench");
  // More parameters for experiments: SARBENCH_EGO_PARAMS="name=value,name=value".
  if (const char* extra = std::getenv("SARBENCH_EGO_PARAMS")) {
    std::string s = extra;
    for (std::size_t at = 0; at < s.size();) {
      const std::size_t end = std::min(s.find(',', at), s.size()), eq = s.find('=', at);
      if (eq < end)
        ego.params().set(s.substr(at, eq - at), s.substr(eq + 1, end - eq - 1), "SARBENCH_EGO_PARAMS");
      at = end + 1;
    }
  }
  std::vector<double> us;
  std::int64_t evaluations = 0, successes = 0, passes = 0;
  for (auto _ : state) {
    for (const auto& q : w->queries) {
      planners::trajopt::EgoProblem prob;
      prob.map = &w->map;
      prob.start = q.start;
      prob.goal = q.goal;
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = ego.optimize(prob, planners::Termination::after_seconds(0.2));
      us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      evaluations += r.stats.evaluations;
      successes += r.ok();
    }
    ++passes;
  }
  std::nth_element(us.begin(), us.begin() + us.size() / 2, us.end());
  state.counters["median_replan_us"] = us[us.size() / 2];
  state.counters["evaluations"] = static_cast<double>(evaluations) / passes;
  state.counters["ok"] = static_cast<double>(successes) / passes;
}

// A 36 m crossing of the seeded forest as a closed-loop mission (issue target: at most 2 s of wall time with
// the D435i model, 10 x faster than real time). Counter: simulated seconds per wall second.
void bm_mission(benchmark::State& state, sim::SensorPreset sensor, double ray_step_deg) {
  const maps::LoadedWorld w = maps::load_world("forest:seed=1");
  sim::MissionOptions o;
  o.sensor = sim::sensor_preset(sensor);
  o.sensor.ray_step_deg = ray_step_deg;
  double simulated = 0;
  for (auto _ : state) {
    auto front = planners::default_registry().create("bidir_astar");
    planners::trajopt::EgoOptimizer ego;
    const sim::MissionResult r =
        sim::run_mission(w.grid, maps::Vec3(-18, 0, 1), maps::Vec3(18, 0, 1), front.get(), ego, o);
    if (r.status != sim::MissionStatus::kReached)
      state.SkipWithError((std::string("mission ") + to_string(r.status)).c_str());
    simulated += r.metrics["mission_duration_s"].get<double>();
  }
  state.counters["simulated_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  for (const int pillars : {200, 400})
    for (const std::string search : {"astar", "bidir_astar"})
      benchmark::RegisterBenchmark(("ego/forest" + std::to_string(pillars) + "/" + search).c_str(), bm_ego,
                                   pillars, search)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(5);
  benchmark::RegisterBenchmark("mission/forest_crossing/d435i_0.5deg", bm_mission, sim::SensorPreset::kD435i,
                               0.5)
      ->Unit(benchmark::kSecond)
      ->Iterations(1);
  benchmark::RegisterBenchmark("mission/forest_crossing/d435i_1deg", bm_mission, sim::SensorPreset::kD435i,
                               1.0)
      ->Unit(benchmark::kSecond)
      ->Iterations(1);
  benchmark::RegisterBenchmark("mission/forest_crossing/ego_cone", bm_mission, sim::SensorPreset::kEgo, 0.5)
      ->Unit(benchmark::kSecond)
      ->Iterations(1);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
