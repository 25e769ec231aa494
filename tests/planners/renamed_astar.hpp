#pragma once
// A planner as an embedding program registers one: A* under another name, counting its calls, for the
// tests that show every consumer of a registry runs what the registry holds.

#include <string>
#include <utility>

#include "sarbench/planners/grid_search.hpp"

namespace sarbench::planners::testing {

class RenamedAStar : public Planner {
 public:
  explicit RenamedAStar(std::string name, int* calls = nullptr) : calls_(calls) {
    spec_ = inner_.spec();
    spec_.name = std::move(name);
    spec_.description = "A* under another name (test)";
  }
  const PlannerSpec& spec() const override { return spec_; }
  PlanResult solve(const PlanningProblem& p, const Termination& t) override {
    if (calls_) ++*calls_;
    return inner_.solve(p, t);
  }

 private:
  AStarPlanner inner_{true};
  PlannerSpec spec_;
  int* calls_;
};

}  // namespace sarbench::planners::testing
