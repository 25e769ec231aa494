// Loads a world, plans with bidirectional A*, optimises the path into an EGO trajectory and checks it.
//   plan_forest [WORLD]   (default: the generated forest "forest:seed=1"; any .bt, .pcd, .ply, .3dmap works)
#include <cstdio>
#include <exception>

#include <sarbench/maps/collision_map.hpp>
#include <sarbench/maps_io/io.hpp>
#include <sarbench/planners/registry.hpp>
#include <sarbench/planners/trajopt/ego_optimizer.hpp>

int main(int argc, char** argv) try {
  namespace sm = sarbench::maps;
  namespace sp = sarbench::planners;
  const sm::LoadedWorld world = sm::load_world(argc > 1 ? argv[1] : "forest:seed=1");
  const sm::CollisionMap map(world.grid, sm::InflationOptions{0.099}, sm::UnknownPolicy::kFree);

  sp::PlanningProblem problem;
  problem.map = &map;
  problem.start = {-18, 0, 1};
  problem.goal = {19, 0, 1};
  const auto front = sp::default_registry().create("bidir_astar");
  const sp::PlanResult path = front->solve(problem, sp::Termination::after_seconds(10));
  std::printf("bidir_astar: %s, %.2f m, %lld expansions\n", sp::to_string(path.status), path.length_m,
              static_cast<long long>(path.counters.expansions));
  if (path.status != sp::PlanStatus::kSolved) return 1;

  sp::trajopt::EgoOptimizer ego;
  sp::trajopt::EgoProblem smooth;
  smooth.map = &map;
  smooth.start = problem.start;
  smooth.goal = problem.goal;
  smooth.guide = path.waypoints;
  const sp::trajopt::EgoResult traj = ego.optimize(smooth, sp::Termination::after_seconds(10));
  if (!traj.ok()) {
    std::printf("ego: %s\n", sp::trajopt::to_string(traj.status));
    return 1;
  }
  const auto m = sp::trajopt::evaluate_trajectory(traj.trajectory, map, world.grid.occupied_bits(),
                                                  ego.options(), 0.01, smooth.start, smooth.goal);
  std::printf("ego: %.2f s, %.2f m, max speed %.2f m/s, free over the full length: %s\n", m.duration_s,
              m.length_m, m.max_speed, m.collision_free_full ? "yes" : "no");
  return m.collision_free_full ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "plan_forest: %s\n", e.what());
  return 3;
}
