#pragma once
// Internal engine shared by the route solvers (exposed for the solvers' tests): a route held with
// prefix sums so that any move written as a chain of route pieces is evaluated in O(1)
// (subsequence concatenation, see ../shared/reference/mlp_tsp.md), for weighted latency and path
// length, symmetric or asymmetric costs.
//
// Every objective of problem.h is written as  f = L + beta * D  over an open path that starts at
// node 0: L = sum_v w_v a_v, D = arrival at the last node (beta: 1 for TSP, end_weight for WMLP). A
// closed objective appends a fixed copy of node 0 ("end copy", index n) that always stays last:
// weight 1 for kMlpClosed (the return is one more latency), weight 0 for kTspClosed.

#include <cstdint>
#include <vector>

#include "stem/route/problem.h"

namespace stem::route {

/// The problem in the form the engine uses (node n = end copy when closed). Holds copies.
class SearchInstance {
 public:
  /// `problem` must be valid (RouteProblem::validate()).
  explicit SearchInstance(const RouteProblem& problem);

  /// Number of engine nodes: n, plus one when closed.
  int numNodes() const { return m_; }
  /// Nodes of the original problem.
  int numProblemNodes() const { return n_; }
  bool closed() const { return closed_; }
  double cost(int from, int to) const {
    return cost_[static_cast<std::size_t>(from) * static_cast<std::size_t>(m_) +
                 static_cast<std::size_t>(to)];
  }
  double weight(int node) const { return weight_[static_cast<std::size_t>(node)]; }
  /// Weight of the path length D in the objective (RouteProblem::pathLengthWeight).
  double beta() const { return beta_; }
  /// The k nearest other customers of every node (by c(v, u)), k = min(k, customers - 1).
  std::vector<std::vector<int>> nearestNeighbours(int k) const;

 private:
  int n_ = 0;
  int m_ = 0;
  bool closed_ = false;
  double beta_ = 0.0;
  std::vector<double> cost_;
  std::vector<double> weight_;
};

/// Summary of a contiguous piece of route visited in one direction from time 0:
/// d duration, l weighted latency offset from its first node, m weight mass.
struct Piece {
  double d = 0.0;
  double l = 0.0;
  double m = 0.0;
  int first = -1;
  int last = -1;
};

/// A (partial) route: route[0] == 0, and the end copy last when the instance is closed. Holds a
/// reference to the instance, which must outlive it.
class RouteState {
 public:
  explicit RouteState(const SearchInstance& instance);

  /// Replaces the route (node 0 first, end copy last when closed; other nodes any subset).
  void assign(std::vector<int> route);
  /// The start alone (plus the end copy when closed): the seed of insertion heuristics.
  void resetToStart();

  const std::vector<int>& route() const { return route_; }
  int size() const { return static_cast<int>(route_.size()); }
  /// Positions that may move: [1, lastMovable()] (empty when lastMovable() < 1).
  int lastMovable() const { return size() - (instance_->closed() ? 2 : 1); }
  double objective() const { return objectiveOf(forward(0, size() - 1)); }
  double objectiveOf(const Piece& p) const { return p.l + instance_->beta() * p.d; }

  /// Pieces by position, i <= j: forward route[i..j], reversed route[j], route[j-1], ..., route[i].
  Piece forward(int i, int j) const;
  Piece reversed(int i, int j) const;
  Piece single(int node) const;
  Piece join(const Piece& a, const Piece& b) const;

  // Moves. eval* returns the objective after the move without changing the route; apply* performs
  // it.
  /// Reverse route[i..j], 1 <= i < j <= lastMovable().
  double evalTwoOpt(int i, int j) const;
  void applyTwoOpt(int i, int j);
  /// Move the block route[i..i+len-1] (inside the movable range) to between positions p and p+1
  /// (p < i - 1 or p >= i + len, 0 <= p <= lastMovable()), reversed if `reverse`.
  double evalOrOpt(int i, int len, int p, bool reverse) const;
  void applyOrOpt(int i, int len, int p, bool reverse);
  /// Exchange the nodes at positions i < j (both movable).
  double evalSwap(int i, int j) const;
  void applySwap(int i, int j);
  /// Insert `node` (not in the route) between positions p and p+1, 0 <= p <= lastMovable().
  double evalInsert(int node, int p) const;
  void applyInsert(int node, int p);
  /// Remove the nodes at the given movable positions (any order, distinct).
  void removePositions(std::vector<int> positions);

 private:
  void rebuild();

  const SearchInstance* instance_;
  std::vector<int> route_;
  // Prefix sums by position k (size = route size, or + 1 for the mass sums):
  // fwd_[k] = sum_{q<k} c(r_q, r_q+1), bwd_[k] = sum_{q<k} c(r_q+1, r_q),
  // mass_[k] = sum_{q<k} w(r_q), wfwd_[k] = sum_{q<k} w(r_q) fwd_[q], wbwd_[k] likewise with bwd_.
  std::vector<double> fwd_, bwd_, mass_, wfwd_, wbwd_;
};

// ---- inline hot paths ----

inline Piece RouteState::forward(int i, int j) const {
  const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
  Piece p;
  p.d = fwd_[b] - fwd_[a];
  p.m = mass_[b + 1] - mass_[a];
  p.l = (wfwd_[b + 1] - wfwd_[a]) - fwd_[a] * p.m;
  p.first = route_[a];
  p.last = route_[b];
  return p;
}

inline Piece RouteState::reversed(int i, int j) const {
  const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
  Piece p;
  p.d = bwd_[b] - bwd_[a];
  p.m = mass_[b + 1] - mass_[a];
  p.l = bwd_[b] * p.m - (wbwd_[b + 1] - wbwd_[a]);
  p.first = route_[b];
  p.last = route_[a];
  return p;
}

inline Piece RouteState::single(int node) const {
  Piece p;
  p.m = instance_->weight(node);
  p.first = node;
  p.last = node;
  return p;
}

inline Piece RouteState::join(const Piece& a, const Piece& b) const {
  const double t = instance_->cost(a.last, b.first);
  Piece p;
  p.d = a.d + t + b.d;
  p.l = a.l + b.m * (a.d + t) + b.l;
  p.m = a.m + b.m;
  p.first = a.first;
  p.last = b.last;
  return p;
}

}  // namespace stem::route
