#include "sarbench/core/suggest.hpp"

#include <algorithm>
#include <cctype>
#include <numeric>
#include <tuple>

namespace sarbench {

int edit_distance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  std::iota(prev.begin(), prev.end(), 0);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (same ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::vector<std::string> nearest_names(const std::string& word, const std::vector<std::string>& known,
                                       std::size_t max_names) {
  if (word.empty()) return {};
  const int limit = std::max(2, static_cast<int>(word.size()) / 3);
  std::vector<std::tuple<int, int, std::string>> scored;  // (score, distance, name)
  for (const std::string& k : known) {
    int d = edit_distance(word, k);
    if (const auto colon = k.find(':'); colon != std::string::npos)  // "rrt" is near "ompl:RRT"
      d = std::min(d, edit_distance(word, k.substr(colon + 1)));
    const bool prefix = k.size() > word.size() && k.compare(0, word.size(), word) == 0;
    if (d <= limit || prefix) scored.emplace_back(prefix ? std::min(d, 1) : d, d, k);
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& x, const auto& y) {
    return std::tie(std::get<0>(x), std::get<1>(x)) < std::tie(std::get<0>(y), std::get<1>(y));
  });
  std::vector<std::string> out;
  for (const auto& s : scored) {
    if (out.size() == max_names) break;
    out.push_back(std::get<2>(s));
  }
  return out;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& known) {
  const std::vector<std::string> n = nearest_names(word, known);
  if (n.empty()) return "";
  std::string s = " (did you mean ";
  for (std::size_t i = 0; i < n.size(); ++i) s += (i == 0 ? "" : i + 1 == n.size() ? " or " : ", ") + n[i];
  return s + "?)";
}

}  // namespace sarbench
