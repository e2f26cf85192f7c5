// The search tree: nodes in an arena, children as contiguous index ranges, the statistics of
// method.md and the formulas (1) to (4).
#pragma once

#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "engine/push_sampler.h"
#include "nets/evaluator.h"
#include "sim/observation.h"
#include "sim/state.h"

namespace engine {

// ---- The formulas of method.md, as plain functions (tested against hand-computed values).

/// (1): Q + C sqrt(ln N(s) / N(s,a)); +infinity for an unvisited edge.
double uctScore(double q, double n_s, double n_sa, double c);
/// (2): mean of the best m of `results` (sorted best first); 0 when empty.
double meanBestM(const std::vector<float>& sorted_desc, int m);
/// (3): (q_p + sum of the best m results) / N(s,a).
double moreScore(double prior, const std::vector<float>& sorted_desc, int m, double n_sa);
/// (4): q_p + max r (q_p alone when there are no results).
double moreFinal(double prior, const std::vector<float>& sorted_desc);
/// The terminal reward: 1[max R > R_g*] + delta * clip(max R, 0, 1).
double terminalReward(double max_r, double threshold, double delta);

/// One node: the edge from its parent (the push, its prior and statistics) and the state it
/// leads to.
struct Node {
  enum class Status : uint8_t { Unexpanded, Expanding, Expanded, Invalid };

  // The edge (parent, push) -> this node.
  int parent = -1;
  PushCandidate push;
  float prior = 0;              ///< q_p (MORE)
  int visits = 0;               ///< N(s, a) (MORE starts it at 1)
  int in_flight = 0;            ///< pending visits: the virtual loss
  std::vector<float> results;   ///< the best rewards seen through the edge, best first
  int results_seen = 0;         ///< rewards backed up (results keeps the best few)

  // The node.
  int depth = 0;
  Status status = Status::Unexpanded;
  enum class Reject : uint8_t { None, NoMotion, Invalid } reject = Reject::None;  ///< why Invalid
  bool terminal = false;        ///< graspable, dead end, or at max depth
  bool graspable = false;       ///< max R > R_g*
  float reward = 0;             ///< terminal reward of this state (when terminal)
  nets::GraspResult grasp;      ///< GPN's best grasp of the state (value = max R)
  sim::State state;
  std::shared_ptr<const sim::Observation> obs;
  int first_child = -1;         ///< children: [first_child, first_child + num_children)
  int num_children = 0;
  int node_visits = 0;          ///< N(s): backups through the node
  int node_in_flight = 0;
};

/// An arena of nodes. Not synchronised: the search guards it with its own mutex.
class Tree {
 public:
  Tree() = default;
  /// Clears the tree and creates the root for `state`.
  int reset(const sim::State& state);
  Node& node(int i) { return nodes_[i]; }
  const Node& node(int i) const { return nodes_[i]; }
  int size() const { return static_cast<int>(nodes_.size()); }
  /// Appends one child per candidate, contiguously; returns the first index.
  int addChildren(int parent, const std::vector<PushCandidate>& pushes,
                  const std::vector<float>& priors, int initial_visits);
  /// Adds a reward to an edge's results, keeping the best `keep` sorted.
  static void addResult(Node& n, float reward, int keep);

  /// Graphviz dot of the tree (nodes with visits, Q and prior), like the paper's Fig. 4.
  /// Only nodes with visits are drawn, at most `max_nodes`.
  std::string toDot(int q_m, int max_nodes = 400) const;

 private:
  std::deque<Node> nodes_;  // a deque: references stay valid while children are appended
};

}  // namespace engine
