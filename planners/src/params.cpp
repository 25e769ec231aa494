#include "sarbench/planners/params.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <memory>
#include <sstream>

#include "sarbench/core/error.hpp"

namespace sarbench::planners {

std::string format_double(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

void ParamSet::declare_double(const std::string& name, double* field, const std::string& doc, double lo,
                              double hi) {
  params_.push_back(
      {name, doc + " [" + format_double(lo) + ", " + format_double(hi) + "]", format_double(*field),
       [field, lo, hi](const std::string& s) {
         double v;
         const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
         if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v) || v < lo || v > hi)
           return false;
         *field = v;
         return true;
       },
       [field] { return format_double(*field); }});
}

namespace {
template <class Int>
ParamInfo integer_param(const std::string& name, Int* field, const std::string& doc, Int lo, Int hi) {
  return {name, doc + " [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", std::to_string(*field),
          [field, lo, hi](const std::string& s) {
            Int v;
            const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
            if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v < lo || v > hi) return false;
            *field = v;
            return true;
          },
          [field] { return std::to_string(*field); }};
}
}  // namespace

void ParamSet::declare_int(const std::string& name, int* field, const std::string& doc, int lo, int hi) {
  params_.push_back(integer_param(name, field, doc, lo, hi));
}

void ParamSet::declare_int64(const std::string& name, std::int64_t* field, const std::string& doc,
                             std::int64_t lo, std::int64_t hi) {
  params_.push_back(integer_param(name, field, doc, lo, hi));
}

void ParamSet::declare_bool(const std::string& name, bool* field, const std::string& doc) {
  params_.push_back({name, doc + " (true|false)", *field ? "true" : "false",
                     [field](const std::string& s) {
                       if (s == "true" || s == "1")
                         *field = true;
                       else if (s == "false" || s == "0")
                         *field = false;
                       else
                         return false;
                       return true;
                     },
                     [field] { return std::string(*field ? "true" : "false"); }});
}

void ParamSet::declare_choice(const std::string& name, std::string* field, const std::string& doc,
                              const std::vector<std::string>& choices) {
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : "|") + c;
  params_.push_back({name, doc + " (" + list + ")", *field,
                     [field, choices](const std::string& s) {
                       if (std::find(choices.begin(), choices.end(), s) == choices.end()) return false;
                       *field = s;
                       return true;
                     },
                     [field] { return *field; }});
}

void ParamSet::declare_checked(const std::string& name, std::string* field, const std::string& doc,
                               std::function<bool(const std::string&)> accept) {
  params_.push_back({name, doc, *field,
                     [field, accept](const std::string& s) {
                       if (!accept(s)) return false;
                       *field = s;
                       return true;
                     },
                     [field] { return *field; }});
}

void ParamSet::declare_string(const std::string& name, const std::string& default_value,
                              const std::string& doc, std::function<bool(const std::string&)> on_set) {
  auto value = std::make_shared<std::string>(default_value);
  params_.push_back({name, doc, default_value,
                     [value, on_set](const std::string& s) {
                       if (!on_set(s)) return false;
                       *value = s;
                       return true;
                     },
                     [value] { return *value; }});
}

bool ParamSet::has(const std::string& name) const {
  return std::any_of(params_.begin(), params_.end(), [&](const ParamInfo& p) { return p.name == name; });
}

void ParamSet::set(const std::string& name, const std::string& value, const std::string& where) {
  for (ParamInfo& p : params_) {
    if (p.name != name) continue;
    if (!p.set(value)) throw UsageError(where, "bad value '" + value + "': expected " + p.doc);
    return;
  }
  std::string known;
  for (const ParamInfo& p : params_) known += (known.empty() ? "" : ", ") + p.name;
  throw UsageError(where,
                   "unknown parameter '" + name + "' (known: " + (known.empty() ? "none" : known) + ")");
}

std::map<std::string, std::string> ParamSet::values() const {
  std::map<std::string, std::string> out;
  for (const ParamInfo& p : params_) out[p.name] = p.get();
  return out;
}

}  // namespace sarbench::planners
