#include "engine/tree.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace engine {

double uctScore(double q, double n_s, double n_sa, double c) {
  if (n_sa <= 0) return std::numeric_limits<double>::infinity();
  return q + c * std::sqrt(std::log(std::max(n_s, 1.0)) / n_sa);
}

double meanBestM(const std::vector<float>& r, int m) {
  const int k = std::min<int>(m, static_cast<int>(r.size()));
  if (k <= 0) return 0.0;
  double s = 0;
  for (int i = 0; i < k; ++i) s += r[i];
  return s / k;
}

double moreScore(double prior, const std::vector<float>& r, int m, double n_sa) {
  const int k = std::min<int>(m, static_cast<int>(r.size()));
  double s = prior;
  for (int i = 0; i < k; ++i) s += r[i];
  return s / std::max(n_sa, 1e-9);
}

double moreFinal(double prior, const std::vector<float>& r) {
  return r.empty() ? prior : prior + r.front();
}

double terminalReward(double max_r, double threshold, double delta) {
  return (max_r > threshold ? 1.0 : 0.0) + delta * std::clamp(max_r, 0.0, 1.0);
}

int Tree::reset(const sim::State& state) {
  nodes_.clear();
  nodes_.emplace_back();
  nodes_.back().state = state;
  return 0;
}

int Tree::addChildren(int parent, const std::vector<PushCandidate>& pushes,
                      const std::vector<float>& priors, int initial_visits) {
  const int first = size();
  const int depth = nodes_[parent].depth + 1;
  for (size_t i = 0; i < pushes.size(); ++i) {
    nodes_.emplace_back();
    Node& c = nodes_.back();
    c.parent = parent;
    c.push = pushes[i];
    c.prior = i < priors.size() ? priors[i] : 0.0f;
    c.visits = initial_visits;
    c.depth = depth;
  }
  Node& p = nodes_[parent];
  p.first_child = first;
  p.num_children = static_cast<int>(pushes.size());
  return first;
}

void Tree::addResult(Node& n, float reward, int keep) {
  auto it = std::upper_bound(n.results.begin(), n.results.end(), reward, std::greater<float>());
  n.results.insert(it, reward);
  if (static_cast<int>(n.results.size()) > keep) n.results.resize(keep);
  ++n.results_seen;
}

std::string Tree::toDot(int q_m, int max_nodes) const {
  std::ostringstream o;
  o << "digraph tree {\n  node [shape=box, fontname=\"Helvetica\", fontsize=10];\n";
  int drawn = 0;
  std::vector<int> stack = {0};
  char buf[256];
  while (!stack.empty() && drawn < max_nodes) {
    const int i = stack.back();
    stack.pop_back();
    const Node& n = nodes_[i];
    ++drawn;
    const char* colour = n.graspable ? "palegreen" : (n.terminal ? "lightgrey" : "white");
    if (i == 0)
      std::snprintf(buf, sizeof buf, "root\\nN=%d  max R=%.2f", n.node_visits, n.grasp.value);
    else
      std::snprintf(buf, sizeof buf, "#%d push obj %d\\nN=%d Q=%.3f prior=%.3f\\nmax R=%.2f", i,
                    n.push.object, n.visits, meanBestM(n.results, q_m), n.prior, n.grasp.value);
    o << "  n" << i << " [label=\"" << buf << "\", style=filled, fillcolor=" << colour << "];\n";
    if (i != 0) o << "  n" << n.parent << " -> n" << i << ";\n";
    for (int c = n.first_child + n.num_children - 1; n.first_child >= 0 && c >= n.first_child; --c)
      if (nodes_[c].results_seen > 0) stack.push_back(c);
  }
  o << "}\n";
  return o.str();
}

}  // namespace engine
