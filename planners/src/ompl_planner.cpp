#include "sarbench/planners/ompl_planner.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateProjections.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/fmt/BFMT.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/geometric/planners/informedtrees/ABITstar.h>
#include <ompl/geometric/planners/informedtrees/AITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/pdst/PDST.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/LBTRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTsharp.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/geometric/planners/sst/SST.h>
#include <ompl/geometric/planners/stride/STRIDE.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>

#include "sarbench/core/error.hpp"
#include "sarbench/maps/raycast.hpp"
#include "sarbench/planners/registry.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace sarbench::planners {

const std::vector<std::string>& ompl_planner_names() {
  static const std::vector<std::string> names = {
      "RRT",      "RRTConnect", "RRTstar", "InformedRRTstar", "RRTsharp", "BITstar", "ABITstar",
      "AITstar",  "PRM",        "PRMstar", "LazyPRMstar",     "FMT",      "BFMT",    "KPIECE1",
      "BKPIECE1", "LBKPIECE1",  "EST",     "BiEST",           "SBL",      "SST",     "LBTRRT",
      "TRRT",     "STRIDE",     "PDST"};
  return names;
}

namespace {

bool is_optimizing(const std::string& n) {
  return n == "RRTstar" || n == "InformedRRTstar" || n == "RRTsharp" || n == "BITstar" || n == "ABITstar" ||
         n == "AITstar" || n == "PRMstar" || n == "LazyPRMstar" || n == "FMT" || n == "BFMT" || n == "SST" ||
         n == "LBTRRT";
}

ob::PlannerPtr make_ompl(const std::string& n, const ob::SpaceInformationPtr& si) {
  if (n == "RRT") return std::make_shared<og::RRT>(si);
  if (n == "RRTConnect") return std::make_shared<og::RRTConnect>(si);
  if (n == "RRTstar") return std::make_shared<og::RRTstar>(si);
  if (n == "InformedRRTstar") return std::make_shared<og::InformedRRTstar>(si);
  if (n == "RRTsharp") return std::make_shared<og::RRTsharp>(si);
  if (n == "BITstar") return std::make_shared<og::BITstar>(si);
  if (n == "ABITstar") return std::make_shared<og::ABITstar>(si);
  if (n == "AITstar") return std::make_shared<og::AITstar>(si);
  if (n == "PRM") return std::make_shared<og::PRM>(si);
  if (n == "PRMstar") return std::make_shared<og::PRMstar>(si);
  if (n == "LazyPRMstar") return std::make_shared<og::LazyPRMstar>(si);
  if (n == "FMT") return std::make_shared<og::FMT>(si);
  if (n == "BFMT") return std::make_shared<og::BFMT>(si);
  if (n == "KPIECE1") return std::make_shared<og::KPIECE1>(si);
  if (n == "BKPIECE1") return std::make_shared<og::BKPIECE1>(si);
  if (n == "LBKPIECE1") return std::make_shared<og::LBKPIECE1>(si);
  if (n == "EST") return std::make_shared<og::EST>(si);
  if (n == "BiEST") return std::make_shared<og::BiEST>(si);
  if (n == "SBL") return std::make_shared<og::SBL>(si);
  if (n == "SST") return std::make_shared<og::SST>(si);
  if (n == "LBTRRT") return std::make_shared<og::LBTRRT>(si);
  if (n == "TRRT") return std::make_shared<og::TRRT>(si);
  if (n == "STRIDE") return std::make_shared<og::STRIDE>(si);
  if (n == "PDST") return std::make_shared<og::PDST>(si);
  return nullptr;
}

// Motion validator: every voxel the segment touches must be free (exact traversal).
class DdaMotionValidator : public ob::MotionValidator {
 public:
  DdaMotionValidator(const ob::SpaceInformationPtr& si, const maps::CollisionMap& map)
      : ob::MotionValidator(si), map_(map) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = maps::segment_free(map_, point(s1), point(s2));
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const Vec3 a = point(s1), b = point(s2);
    if (maps::segment_free(map_, a, b)) {
      ++valid_;
      return true;
    }
    ++invalid_;
    double lo = 0, hi = 1;  // bisection for the last free fraction
    if (map_.blocked_at(a)) hi = 0;
    for (int i = 0; i < 30 && hi > 0; ++i) {
      const double mid = 0.5 * (lo + hi);
      (maps::segment_free(map_, a, a + mid * (b - a)) ? lo : hi) = mid;
    }
    last_valid.second = lo;
    if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, lo, last_valid.first);
    return false;
  }
  static Vec3 point(const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    return Vec3(v->values[0], v->values[1], v->values[2]);
  }

 private:
  const maps::CollisionMap& map_;
};

// ---- Running a function in a forked child and reading its bytes back.
struct ChildResult {
  bool ok = false;
  std::string bytes;
  std::string error;
};

ChildResult run_in_child(const std::function<std::string()>& fn, double timeout_s) {
  ChildResult out;
  int fds[2];
  if (::pipe(fds) != 0) {
    out.error = "pipe() failed";
    return out;
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    out.error = "fork() failed";
    return out;
  }
  if (pid == 0) {
    ::close(fds[0]);
    std::string bytes;
    try {
      bytes = "K" + fn();
    } catch (const std::exception& e) {
      bytes = std::string("E") + e.what();
    } catch (...) {
      bytes = "Eunknown exception";
    }
    std::size_t off = 0;
    while (off < bytes.size()) {
      const ssize_t w = ::write(fds[1], bytes.data() + off, bytes.size() - off);
      if (w <= 0) break;
      off += static_cast<std::size_t>(w);
    }
    ::close(fds[1]);
    ::_exit(0);
  }
  ::close(fds[1]);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  char buf[65536];
  bool killed = false;
  for (;;) {
    const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      ::kill(pid, SIGKILL);
      killed = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min(left, 1.0) * 1000) + 1);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    const ssize_t n = ::read(fds[0], buf, sizeof(buf));
    if (n <= 0) break;
    out.bytes.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (killed) {
    out.error = "the planner did not return within the time limit plus its margin (killed)";
  } else if (WIFSIGNALED(status)) {
    out.error = std::string("the OMPL planner crashed (signal ") + std::to_string(WTERMSIG(status)) + ", " +
                strsignal(WTERMSIG(status)) + ")";
  } else if (out.bytes.empty()) {
    out.error = "the planning process returned nothing";
  } else if (out.bytes[0] == 'E') {
    out.error = out.bytes.substr(1);
  } else {
    out.bytes.erase(0, 1);
    out.ok = true;
  }
  return out;
}

// Builds the OMPL set-up for a map (shared by solving and parameter listing).
struct Setup {
  std::shared_ptr<ob::RealVectorStateSpace> space;
  ob::SpaceInformationPtr si;
  std::shared_ptr<std::int64_t> state_checks = std::make_shared<std::int64_t>(0);  ///< validity checks
};

Setup make_setup(const maps::CollisionMap& map) {
  Setup s;
  s.space = std::make_shared<ob::RealVectorStateSpace>(3);
  const maps::GridGeometry& g = map.geometry();
  ob::RealVectorBounds b(3);
  for (int k = 0; k < 3; ++k) {
    b.setLow(k, g.origin[k]);
    b.setHigh(k, g.origin[k] + g.size[k] * g.resolution - 1e-9);
  }
  s.space->setBounds(b);
  // KPIECE, STRIDE and PDST need a projection; the identity projection crashes in OMPL 1.5.
  s.space->registerDefaultProjection(std::make_shared<ob::RealVectorOrthogonalProjectionEvaluator>(
      s.space, std::vector<unsigned int>{0, 1, 2}));
  s.si = std::make_shared<ob::SpaceInformation>(s.space);
  s.si->setStateValidityChecker([&map, n = s.state_checks](const ob::State* st) {
    ++*n;
    return !map.blocked_at(DdaMotionValidator::point(st));
  });
  s.si->setMotionValidator(std::make_shared<DdaMotionValidator>(s.si, map));
  s.si->setup();
  return s;
}

const maps::CollisionMap& tiny_map() {
  static const maps::VoxelGrid grid = [] {
    maps::GridGeometry g;
    g.size = maps::Index3(4, 4, 4);
    return maps::VoxelGrid(g, maps::VoxelState::kFree);
  }();
  static const maps::CollisionMap map(grid, {}, maps::UnknownPolicy::kFree);
  return map;
}

// Serialization of the parts of a PlanResult the child returns.
void put(std::string& s, const void* p, std::size_t n) {
  s.append(static_cast<const char*>(p), n);
}
template <class T>
void put(std::string& s, const T& v) {
  put(s, &v, sizeof(T));
}
template <class T>
T get(const std::string& s, std::size_t& off) {
  T v{};
  if (off + sizeof(T) <= s.size()) std::memcpy(&v, s.data() + off, sizeof(T));
  off += sizeof(T);
  return v;
}

std::string encode(const PlanResult& r) {
  std::string s;
  put(s, static_cast<int>(r.status));
  put(s, r.message.size());
  put(s, r.message.data(), r.message.size());
  put(s, r.waypoints.size());
  for (const Vec3& p : r.waypoints) put(s, p.data(), 3 * sizeof(double));
  put(s, r.cost);
  put(s, r.length_m);
  put(s, r.counters);
  put(s, r.wall_seconds);
  put(s, r.raw_length_m);
  put(s, r.simplify_seconds);
  return s;
}

PlanResult decode(const std::string& s) {
  PlanResult r;
  std::size_t off = 0;
  r.status = static_cast<PlanStatus>(get<int>(s, off));
  const auto ml = get<std::size_t>(s, off);
  r.message = s.substr(off, ml);
  off += ml;
  const auto n = get<std::size_t>(s, off);
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 p;
    p.x() = get<double>(s, off);
    p.y() = get<double>(s, off);
    p.z() = get<double>(s, off);
    r.waypoints.push_back(p);
  }
  r.cost = get<double>(s, off);
  r.length_m = get<double>(s, off);
  r.counters = get<SearchCounters>(s, off);
  r.wall_seconds = get<double>(s, off);
  r.raw_length_m = get<double>(s, off);
  r.simplify_seconds = get<double>(s, off);
  return r;
}

// The planner's OMPL parameters with their defaults, listed in a child so that the parent never creates an
// OMPL random number generator (which would spoil the children's seeding).
// What OMPL's planner parameters mean (from OMPL's planner documentation), with units in sarbench's state
// space: positions in metres, R^3. The same name means the same thing in every planner that has it.
const std::map<std::string, std::string>& ompl_param_meanings() {
  static const std::map<std::string, std::string> m = {
      {"range", "longest motion added to a tree in one step, metres (0: OMPL picks a fraction of the space)"},
      {"goal_bias", "probability of sampling the goal instead of a random state [0, 1]"},
      {"intermediate_states", "also add the states along each motion to the tree (0|1)"},
      {"use_k_nearest", "rewire among the k nearest neighbours instead of those within a radius (0|1)"},
      {"rewire_factor", "scale of the rewiring radius or k over its asymptotic-optimality minimum (>= 1)"},
      {"delay_collision_checking",
       "sort neighbours by cost and check their edges in that order until a parent is valid (0|1)"},
      {"informed_sampling", "sample only the ellipsoid that can improve the current solution (0|1)"},
      {"sample_rejection", "reject samples that cannot improve the current solution (0|1)"},
      {"new_state_rejection", "reject new states that cannot improve the current solution (0|1)"},
      {"use_admissible_heuristic",
       "judge states by cost-to-come plus an admissible cost-to-go, not by current cost (0|1)"},
      {"tree_pruning", "remove tree states that cannot improve the current solution (0|1)"},
      {"prune_threshold", "relative cost improvement that triggers pruning [0, 1]"},
      {"pruned_measure",
       "size the rewiring radius by the informed subset's measure, not the whole space's (0|1)"},
      {"ordered_sampling", "draw samples in batches ordered by their heuristic cost (0|1)"},
      {"ordering_batch_size", "samples per ordered batch"},
      {"focus_search", "informed sampling and pruning together (0|1)"},
      {"number_sampling_attempts", "attempts to draw an informed sample before giving up"},
      {"min_valid_path_fraction", "shortest valid prefix of a motion that is still added [0, 1]"},
      {"border_fraction", "share of expansions spent on the border of the explored region [0, 1]"},
      {"failed_expansion_score_factor", "factor a cell's score is multiplied by after a failed expansion"},
      {"samples_per_batch", "states sampled per batch"},
      {"use_graph_pruning", "remove samples and edges that cannot improve the solution (0|1)"},
      {"prune_threshold_as_fractional_cost_change",
       "cost change, as a fraction, that triggers pruning [0, 1]"},
      {"delay_rewiring_to_first_solution", "rewire only once a first solution exists (0|1)"},
      {"use_just_in_time_sampling", "sample only as far as the current search needs (0|1)"},
      {"drop_unconnected_samples_on_prune", "drop samples not yet in the tree when pruning (0|1)"},
      {"stop_on_each_solution_improvement", "return after every improved solution (0|1)"},
      {"use_strict_queue_ordering", "re-sort the edge queue after every rewiring (0|1)"},
      {"find_approximate_solutions", "return the closest path found when none reaches the goal (0|1)"},
      {"num_samples", "states sampled up front"},
      {"radius_multiplier", "scale of the connection radius over its theoretical minimum (>= 1)"},
      {"nearest_k", "connect to the k nearest neighbours instead of those within a radius (0|1)"},
      {"cache_cc", "cache collision checks of edges (0|1)"},
      {"heuristics", "order the search by a cost-to-go heuristic (0|1)"},
      {"extended_fmt", "sample more states when the first batch finds no path (0|1)"},
      {"balanced", "expand the two trees in turn (0: the tree with the lower cost to go) (0|1)"},
      {"optimality", "keep searching for the optimal path once the trees meet (0|1)"},
      {"max_nearest_neighbors", "neighbours each roadmap state tries to connect to"},
      {"epsilon", "allowed suboptimality: the path costs at most (1 + epsilon) times the optimum"},
      {"selection_radius", "radius within which the best-cost node is selected for expansion, metres"},
      {"pruning_radius", "radius within which dominated nodes are pruned, metres"},
      {"temp_change_factor", "factor the temperature rises by after a failed transition test"},
      {"init_temperature", "initial temperature of the transition test"},
      {"frontier_threshold", "distance beyond which a new state counts as frontier, metres"},
      {"frontier_node_ratio", "allowed ratio of non-frontier to frontier states"},
      {"cost_threshold", "states costlier than this are rejected (inf: none)"},
      {"degree", "target degree of the geometric near-neighbour tree"},
      {"max_degree", "largest degree of a tree node"},
      {"min_degree", "smallest degree of a tree node"},
      {"max_pts_per_leaf", "states per leaf of the near-neighbour tree"},
      {"estimated_dimension", "estimated dimension of the free space, for density estimates"},
      {"use_projected_distance", "measure density in a projection rather than the full space (0|1)"},
      {"update_children", "propagate cost changes to the children after a rewiring (0|1)"},
      {"rejection_variant",
       "which states are rejected: 0 none, 1-3 increasingly aggressive (OMPL's variants)"},
      {"rejection_variant_alpha", "weight of the rejection variant's cost bound [0, 1]"},
      {"initial_inflation_factor", "initial inflation of the heuristic (anytime search, >= 1)"},
      {"inflation_scaling_parameter", "how fast the inflation falls to 1 with more samples"},
      {"truncation_scaling_parameter", "how fast the search's truncation falls to 1 with more samples"},
  };
  return m;
}

std::string ompl_meaning(const std::string& key) {
  const auto& m = ompl_param_meanings();
  const auto it = m.find(key);
  return it == m.end() ? "OMPL parameter (see OMPL's documentation of the planner)" : it->second;
}

std::vector<std::pair<std::string, std::string>> list_params(const std::string& name) {
  const ChildResult c = run_in_child(
      [&] {
        ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
        Setup s = make_setup(tiny_map());
        ob::PlannerPtr p = make_ompl(name, s.si);
        std::ostringstream os;
        std::map<std::string, std::string> params;
        p->params().getParams(params);
        for (const auto& [k, v] : params) os << k << '\t' << v << '\n';
        return os.str();
      },
      30.0);
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream is(c.bytes);
  std::string line;
  while (std::getline(is, line)) {
    const auto tab = line.find('\t');
    if (tab != std::string::npos) out.emplace_back(line.substr(0, tab), line.substr(tab + 1));
  }
  return out;
}

// Whether OMPL's planner accepts value `v` for parameter `k` (checked in a child, as list_params, and
// remembered): a bad value is a usage error when it is set, not a failed run.
bool ompl_accepts(const std::string& name, const std::string& k, const std::string& v) {
  static std::map<std::string, bool> cache;
  static std::mutex cache_mutex;
  const std::string key = name + '\n' + k + '\n' + v;
  {
    std::lock_guard<std::mutex> lock(cache_mutex);
    if (const auto it = cache.find(key); it != cache.end()) return it->second;
  }
  const ChildResult c = run_in_child(
      [&] {
        ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
        Setup s = make_setup(tiny_map());
        ob::PlannerPtr p = make_ompl(name, s.si);
        return std::string(p->params().setParam(k, v) ? "1" : "0");
      },
      30.0);
  const bool ok = c.ok && c.bytes == "1";
  std::lock_guard<std::mutex> lock(cache_mutex);
  cache[key] = ok;
  return ok;
}

}  // namespace

OmplPlanner::OmplPlanner(const std::string& ompl_name) : ompl_name_(ompl_name) {
  spec_.name = "ompl:" + ompl_name;
  spec_.description =
      "OMPL 1.5 " + ompl_name + " in R^3 over the collision map (exact segment checks)" +
      std::string(ompl_name == "SST" ? "; selection/pruning radius default to auto: 5/2 voxels" : "");
  spec_.sampling = true;
  spec_.anytime = is_optimizing(ompl_name);
  spec_.bidirectional = ompl_name == "RRTConnect" || ompl_name == "BiEST" || ompl_name == "BFMT" ||
                        ompl_name == "BKPIECE1" || ompl_name == "LBKPIECE1" || ompl_name == "SBL";
  params_.declare_choice(
      "mode", &options_.mode,
      "first_solution: optimizing planners stop at their first exact solution; anytime: run the "
      "whole time budget",
      kOmplModes);
  params_.declare_bool("simplify", &options_.simplify,
                       "OMPL path simplification (raw and simplified length reported)");
  params_.declare_bool("isolate", &options_.isolate,
                       "plan in a forked child (per-run seeding, crash isolation)");
  params_.declare_int64("max_iterations", &options_.max_iterations,
                        "stop as budget_exhausted after this many iterations (OMPL's termination checks; -1: "
                        "none): a work bound independent of the machine's load",
                        -1, std::numeric_limits<std::int64_t>::max());
  params_.declare_int64("max_states", &options_.max_states,
                        "stop as budget_exhausted after this many state validity checks (-1: none): a work "
                        "bound independent of the machine's load",
                        -1, std::numeric_limits<std::int64_t>::max());
  static std::map<std::string, std::vector<std::pair<std::string, std::string>>> cache;
  static std::mutex cache_mutex;
  std::vector<std::pair<std::string, std::string>> listed;
  {
    std::lock_guard<std::mutex> lock(cache_mutex);
    auto it = cache.find(ompl_name);
    if (it == cache.end()) it = cache.emplace(ompl_name, list_params(ompl_name)).first;
    listed = it->second;
  }
  for (const auto& [key, listed_default] : listed) {
    const std::string k = key;  // captured below: clang 14 cannot capture a structured binding
    if (params_.has(k)) continue;
    // SST's radii default to "auto", 5 and 2 voxels of the map (OMPL's 5 m and 3 m prune every route to the
    // goal in maps of a few metres): what is recorded is what runs.
    const bool sst_radius = ompl_name == "SST" && (k == "selection_radius" || k == "pruning_radius");
    const std::string v = sst_radius ? "auto" : listed_default;
    const std::string doc = sst_radius
                                ? ompl_meaning(k) + "; auto = " + (k == "selection_radius" ? "5" : "2") +
                                      " voxels of the map (OMPL's default: " + listed_default + ")"
                                : ompl_meaning(k) + " (OMPL's default " + listed_default + ")";
    params_.declare_string(k, v, doc, [this, k, sst_radius](const std::string& text) {
      if (!(sst_radius && text == "auto") && !ompl_accepts(ompl_name_, k, text)) return false;
      for (auto& [name, val] : ompl_params_)
        if (name == k) {
          val = text;
          return true;
        }
      ompl_params_.emplace_back(k, text);
      return true;
    });
  }
}

OmplPlanner::~OmplPlanner() = default;

bool OmplPlanner::forks_per_run() const {
  return options_.isolate;
}

PlanResult OmplPlanner::solve(const PlanningProblem& problem, const Termination& termination) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult pre;
  if (!resolve_endpoints(problem, pre)) return pre;
  if (!options_.isolate) return solve_here(problem, termination);
  const double limit = std::min(termination.seconds_left(), 3600.0);
  const ChildResult c = run_in_child(
      [&] {
        ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(problem.seed % 4294967291ULL) + 1);
        return encode(solve_here(problem, termination));
      },
      limit + 5.0);
  if (!c.ok) {
    PlanResult r = pre;
    r.status = PlanStatus::kError;
    r.message = c.error;
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  PlanResult r = decode(c.bytes);
  r.start_used = pre.start_used;
  r.goal_used = pre.goal_used;
  r.start_snapped = pre.start_snapped;
  r.goal_snapped = pre.goal_snapped;
  return r;
}

namespace {

// Start and goal (snapped ones where the front end moved them), a goal region of half a voxel (the exact
// goal is appended when that last segment is free), and the path-length objective. first_solution: any
// exact solution satisfies the objective, so optimizing planners stop at the first one (otherwise OMPL
// 1.5's optimizing planners always run to the limit).
ob::ProblemDefinitionPtr problem_definition(const Setup& s, const PlanningProblem& problem,
                                            const PlanResult& r, OmplMode mode, Vec3& exact_goal) {
  ob::ScopedState<> start(s.space), goal(s.space);
  const Vec3 from = r.start_snapped ? r.start_used : problem.start;
  const Vec3 to = r.goal_snapped ? r.goal_used : problem.goal;
  for (int k = 0; k < 3; ++k) {
    start[k] = from[k];
    goal[k] = to[k];
  }
  exact_goal = Vec3(goal[0], goal[1], goal[2]);
  auto pdef = std::make_shared<ob::ProblemDefinition>(s.si);
  pdef->setStartAndGoalStates(start, goal, 0.5 * problem.map->geometry().resolution);
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(s.si);
  objective->setCostThreshold(mode == OmplMode::kFirstSolution ? objective->infiniteCost() : ob::Cost(0.0));
  pdef->setOptimizationObjective(objective);
  return pdef;
}

// The OMPL planner `name` with its parameters set by name (SST's radii "auto": 5 and 2 voxels).
ob::PlannerPtr configured_planner(const std::string& name,
                                  const std::vector<std::pair<std::string, std::string>>& params,
                                  const Setup& s, double resolution) {
  ob::PlannerPtr planner = make_ompl(name, s.si);
  if (name == "SST") {  // the radii's "auto" (see the constructor), unless set by name below
    planner->params().setParam("selection_radius", format_double(5 * resolution));
    planner->params().setParam("pruning_radius", format_double(2 * resolution));
  }
  for (const auto& [k, v] : params) {
    if (v == "auto" && name == "SST") continue;
    if (!planner->params().setParam(k, v)) throw std::runtime_error("OMPL rejected parameter " + k + "=" + v);
  }
  return planner;
}

// The exact solution's waypoints into r (simplified when asked; the exact goal appended when reachable).
void take_solution(const Setup& s, const ob::ProblemDefinitionPtr& pdef, bool simplify,
                   const Vec3& exact_goal, const maps::CollisionMap& map, PlanResult& r) {
  auto path = std::static_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  r.raw_length_m = path->length();
  if (simplify) {
    const auto ts = std::chrono::steady_clock::now();
    og::PathSimplifier(s.si).simplifyMax(*path);
    r.simplify_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
  }
  for (std::size_t i = 0; i < path->getStateCount(); ++i)
    r.waypoints.push_back(DdaMotionValidator::point(path->getState(i)));
  if ((r.waypoints.back() - exact_goal).norm() > 1e-12 &&
      maps::segment_free(map, r.waypoints.back(), exact_goal))
    r.waypoints.push_back(exact_goal);
  r.length_m = polyline_length(r.waypoints);
  r.cost = r.length_m;
  r.status = PlanStatus::kSolved;
}

}  // namespace

PlanResult OmplPlanner::solve_here(const PlanningProblem& problem, const Termination& termination) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r;
  if (!resolve_endpoints(problem, r)) return r;
  // No OMPL console output, in the child or here without isolation.
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  Setup s = make_setup(*problem.map);
  Vec3 exact_goal;
  const ob::ProblemDefinitionPtr pdef = problem_definition(s, problem, r, options_.mode, exact_goal);
  ob::PlannerPtr planner =
      configured_planner(ompl_name_, ompl_params_, s, problem.map->geometry().resolution);
  planner->setProblemDefinition(pdef);
  planner->setup();
  const double limit = std::min(termination.seconds_left(), 3600.0);
  const auto* mv = static_cast<const DdaMotionValidator*>(s.si->getMotionValidator().get());
  const auto motion_checks = [mv] {
    return static_cast<std::int64_t>(mv->getValidMotionCount() + mv->getInvalidMotionCount());
  };
  // The work budget counts motion checks (the unit reported as expansions): a run bounded by it ends the
  // same way on an idle and on a loaded machine; the deadline stays as a safety net.
  bool out_of_budget = false;
  std::int64_t iterations = 0;
  const std::int64_t max_iterations =
      options_.max_iterations < 0 ? std::numeric_limits<std::int64_t>::max() : options_.max_iterations;
  const std::int64_t max_states =
      options_.max_states < 0 ? std::numeric_limits<std::int64_t>::max() : options_.max_states;
  const ob::PlannerTerminationCondition budget_ptc([&] {
    ++iterations;
    out_of_budget = out_of_budget || motion_checks() >= termination.budget() || iterations > max_iterations ||
                    *s.state_checks > max_states;
    return out_of_budget;
  });
  const ob::PlannerStatus st = planner->solve(
      ob::plannerOrTerminationCondition(ob::timedPlannerTerminationCondition(limit), budget_ptc));
  r.counters.generated = *s.state_checks;   // states checked: the samples drawn and tested
  r.counters.expansions = motion_checks();  // motion checks: the sampling planners' unit of work
  r.counters.iterations = iterations;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (st == ob::PlannerStatus::EXACT_SOLUTION && pdef->hasExactSolution()) {
    take_solution(s, pdef, options_.simplify, exact_goal, *problem.map, r);
  } else if (out_of_budget) {  // before an approximate solution: the budget is what ended the run
    r.status = PlanStatus::kBudgetExhausted;
    r.message = "work budget exhausted after " + std::to_string(r.counters.expansions) + " motion checks, " +
                std::to_string(r.counters.generated) + " state checks, " + std::to_string(iterations) +
                " iterations";
  } else if (st == ob::PlannerStatus::APPROXIMATE_SOLUTION) {
    r.status = PlanStatus::kApproximate;
    r.message = "only an approximate solution (distance to goal " +
                std::to_string(pdef->getSolutionDifference()) + " m)";
  } else if (st == ob::PlannerStatus::TIMEOUT) {
    r.status = PlanStatus::kTimeout;
    r.message = "no solution within " + std::to_string(limit) + " s";
  } else {
    r.status = PlanStatus::kNoPath;
    r.message = std::string("OMPL: ") + st.asString();
  }
  return r;
}

void register_ompl_planners(PlannerRegistry& registry) {
  for (const std::string& n : ompl_planner_names())
    registry.add("ompl:" + n, [n] { return std::make_unique<OmplPlanner>(n); });
}

}  // namespace sarbench::planners
