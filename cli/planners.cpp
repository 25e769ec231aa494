// sarbench planners: names, capabilities and parameters with defaults.
#include <iostream>

#include "common.hpp"
#include "sarbench/planners/registry.hpp"
#include "sarbench/planners/trajopt/ego_optimizer.hpp"

namespace sarbench::cli {

void register_planners_command(CLI::App& app) {
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd =
      app.add_subcommand("planners", "List the planners, their capabilities and parameters (with defaults)");
  cmd->add_flag("--json", *json, "Print JSON instead of text");
  cmd->callback([json] {
    const auto& reg = planners::default_registry();
    nlohmann::json out = nlohmann::json::array();
    for (const std::string& name : reg.names()) {
      const auto p = reg.create(name);
      const planners::PlannerSpec& s = p->spec();
      nlohmann::json params = nlohmann::json::array();
      for (const auto& info : p->params().all())
        params.push_back(
            {{"name", name + "." + info.name}, {"default", info.default_value}, {"doc", info.doc}});
      out.push_back({{"name", name},
                     {"kind", "front_end"},
                     {"description", s.description},
                     {"optimal", s.optimal},
                     {"grid", s.grid},
                     {"bidirectional", s.bidirectional},
                     {"kinodynamic", s.kinodynamic},
                     {"anytime", s.anytime},
                     {"sampling", s.sampling},
                     {"params", params}});
    }
    // The optimizer's parameters too (--optimizer ego, --param ego.NAME=VALUE).
    const planners::trajopt::EgoOptimizer ego;
    nlohmann::json ego_params = nlohmann::json::array();
    for (const auto& info : ego.params().all())
      ego_params.push_back(
          {{"name", "ego." + info.name}, {"default", info.default_value}, {"doc", info.doc}});
    out.push_back({{"name", "ego"},
                   {"kind", "optimizer"},
                   {"description",
                    "EGO-Planner's B-spline optimizer after a front end (--optimizer ego; the seed paper's "
                    "terms by default)"},
                   {"params", ego_params}});
    if (*json) {
      write_json("-", out);
      return;
    }
    for (const auto& p : out) {
      std::cout << p["name"].get<std::string>() << ": " << p["description"].get<std::string>() << "\n";
      if (p["kind"] == "front_end") {
        std::cout << "  capabilities:";
        for (const char* cap : {"optimal", "grid", "bidirectional", "kinodynamic", "anytime", "sampling"})
          if (p[cap].get<bool>()) std::cout << " " << cap;
        std::cout << "\n";
      }
      for (const auto& q : p["params"])
        std::cout << "  --param " << q["name"].get<std::string>() << "=" << q["default"].get<std::string>()
                  << "    " << q["doc"].get<std::string>() << "\n";
    }
  });
}

}  // namespace sarbench::cli
