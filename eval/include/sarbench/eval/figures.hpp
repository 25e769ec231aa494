#pragma once
// The data behind `sarbench plot`: tidy JSON per figure, extracted from sarbench reports, which the
// shipped plotting script (results/plots/sarbench_plots.py, matplotlib) turns into PDF/PNG/SVG. A user can
// edit the script and rerun it on the same data to restyle a figure.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sarbench::eval {

/// The figure kinds and the report kind each reads.
struct FigureKind {
  const char* name;
  const char* report_kind;
  const char* description;
};
const std::vector<FigureKind>& figure_kinds();

/// The data of the figures of `kind` from `report` (one entry per figure, each {"figure": kind, "name":
/// file stem, ...}). `stem` names the figures (the report's file name without extension).
/// Throws InputError when the report is of the wrong kind or lacks what the figure needs.
std::vector<nlohmann::json> figure_data(const std::string& kind, const nlohmann::json& report,
                                        const std::string& stem, const std::string& where);

}  // namespace sarbench::eval
