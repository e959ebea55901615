#include "stem/route/local_search.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stem::route {

bool improves(double candidate, double reference) {
  return candidate < reference - 1e-10 * std::max(1.0, std::abs(reference));
}

namespace {

enum class Neighbourhood { kTwoOpt, kOrOpt1, kOrOpt2, kOrOpt3, kSwap };

struct Move {
  double objective = std::numeric_limits<double>::infinity();
  int a = 0, b = 0, c = 0;
  bool reverse = false;
};

class Descent {
 public:
  Descent(RouteState& state, const LocalSearchOptions& options)
      : state_(state), options_(options) {}

  /// Refreshes the cached pieces after the route changed: head_[p] = forward(0, p) and
  /// tail_[p] = forward(p + 1, size - 1) (p < size - 1), exactly the values the scans would
  /// compute again and again.
  void updatePieces() {
    const int size = state_.size();
    head_.resize(static_cast<std::size_t>(size));
    tail_.resize(static_cast<std::size_t>(size));
    for (int p = 0; p < size; ++p) {
      head_[static_cast<std::size_t>(p)] = state_.forward(0, p);
      if (p + 1 < size) tail_[static_cast<std::size_t>(p)] = state_.forward(p + 1, size - 1);
    }
  }

  const Piece& head(int p) const { return head_[static_cast<std::size_t>(p)]; }
  const Piece& tail(int p) const { return tail_[static_cast<std::size_t>(p)]; }

  void updatePositions() {
    const auto& route = state_.route();
    // The route holds engine nodes 0..m-1; size the table by the largest node id.
    int max_node = 0;
    for (int v : route) max_node = std::max(max_node, v);
    position_.assign(static_cast<std::size_t>(max_node) + 1, -1);
    for (std::size_t k = 0; k < route.size(); ++k)
      position_[static_cast<std::size_t>(route[k])] = static_cast<int>(k);
  }

  int positionOf(int node) const {
    return node < static_cast<int>(position_.size()) ? position_[static_cast<std::size_t>(node)]
                                                     : -1;
  }

  void consider(Move& best, double objective, int a, int b, int c, bool reverse) const {
    if (objective < best.objective) best = Move{objective, a, b, c, reverse};
  }

  Move bestTwoOpt() const {
    Move best;
    const int last = state_.lastMovable();
    if (options_.neighbours == nullptr || options_.full_two_opt) {
      const int end = state_.size() - 1;
      for (int i = 1; i < last; ++i) {
        // evalTwoOpt(i, j) with the invariant head hoisted (the same arithmetic).
        const Piece& before = head(i - 1);
        for (int j = i + 1; j <= last; ++j) {
          Piece p = state_.join(before, state_.reversed(i, j));
          if (j < end) p = state_.join(p, tail(j));
          consider(best, state_.objectiveOf(p), i, j, 0, false);
        }
      }
      return best;
    }
    const auto& route = state_.route();
    for (int i = 1; i < last; ++i) {
      // New arc (route[i-1], route[j]).
      for (int u :
           (*options_
                 .neighbours)[static_cast<std::size_t>(route[static_cast<std::size_t>(i - 1)])]) {
        const int j = positionOf(u);
        if (j > i && j <= last) consider(best, state_.evalTwoOpt(i, j), i, j, 0, false);
      }
      // New arc (route[i], route[j+1]).
      for (int u :
           (*options_.neighbours)[static_cast<std::size_t>(route[static_cast<std::size_t>(i)])]) {
        const int j = positionOf(u) - 1;
        if (j > i && j <= last) consider(best, state_.evalTwoOpt(i, j), i, j, 0, false);
      }
    }
    return best;
  }

  /// The pieces of evalOrOpt that depend on the block only (hoisted out of the position loop).
  struct Block {
    int i = 0, len = 0, e = 0, last = 0;
    Piece forward, reversed;
    bool has_after = false;
  };

  Block makeBlock(int i, int len) const {
    Block b;
    b.i = i;
    b.len = len;
    b.e = i + len - 1;
    b.last = state_.lastMovable();
    b.forward = state_.forward(i, b.e);
    if (len > 1) b.reversed = state_.reversed(i, b.e);
    b.has_after = b.e + 1 < state_.size();
    return b;
  }

  /// state_.evalOrOpt(b.i, b.len, p, reverse) with the same arithmetic.
  double evalOrOpt(const Block& b, int p, bool reverse) const {
    const Piece& block = reverse ? b.reversed : b.forward;
    Piece r;
    if (p < b.i) {
      r = state_.join(state_.join(head(p), block), state_.forward(p + 1, b.i - 1));
      if (b.has_after) r = state_.join(r, tail(b.e));
    } else {
      r = state_.join(state_.join(head(b.i - 1), state_.forward(b.e + 1, p)), block);
      if (p + 1 < state_.size()) r = state_.join(r, tail(p));
    }
    return state_.objectiveOf(r);
  }

  void considerOrOpt(Move& best, const Block& b, int p, bool reverse) const {
    if (p < 0 || p > b.last || (p >= b.i - 1 && p <= b.e)) return;
    if (reverse && b.len == 1) return;
    consider(best, evalOrOpt(b, p, reverse), b.i, b.len, p, reverse);
  }

  Move bestOrOpt(int len) const {
    Move best;
    const int last = state_.lastMovable();
    const auto& route = state_.route();
    for (int i = 1; i + len - 1 <= last; ++i) {
      const Block b = makeBlock(i, len);
      if (options_.neighbours == nullptr) {
        for (int p = 0; p <= last; ++p) {
          considerOrOpt(best, b, p, false);
          considerOrOpt(best, b, p, true);
        }
        continue;
      }
      // The moved block enters after route[p] and leaves before route[p+1]; one of these two new
      // arcs must join a block end to one of its candidate neighbours.
      const auto& near_first =
          (*options_.neighbours)[static_cast<std::size_t>(route[static_cast<std::size_t>(i)])];
      const auto& near_last = (*options_.neighbours)[static_cast<std::size_t>(
          route[static_cast<std::size_t>(i + len - 1)])];
      for (int u : near_first) {
        const int q = positionOf(u);
        if (q < 0) continue;
        considerOrOpt(best, b, q, false);     // u -> first ... last
        considerOrOpt(best, b, q - 1, true);  // last ... first -> u
      }
      for (int u : near_last) {
        const int q = positionOf(u);
        if (q < 0) continue;
        considerOrOpt(best, b, q - 1, false);  // first ... last -> u
        considerOrOpt(best, b, q, true);       // u -> last ... first
      }
    }
    return best;
  }

  Move bestSwap() const {
    Move best;
    const int last = state_.lastMovable();
    const int end = state_.size() - 1;
    const auto& route = state_.route();
    for (int i = 1; i < last; ++i) {
      // evalSwap(i, j) with the invariant pieces hoisted (the same arithmetic).
      const Piece& before = head(i - 1);
      const Piece at_i = state_.single(route[static_cast<std::size_t>(i)]);
      for (int j = i + 1; j <= last; ++j) {
        Piece r = state_.join(before, state_.single(route[static_cast<std::size_t>(j)]));
        if (j > i + 1) r = state_.join(r, state_.forward(i + 1, j - 1));
        r = state_.join(r, at_i);
        if (j < end) r = state_.join(r, tail(j));
        consider(best, state_.objectiveOf(r), i, j, 0, false);
      }
    }
    return best;
  }

  bool tryImprove(Neighbourhood n) {
    Move move;
    switch (n) {
      case Neighbourhood::kTwoOpt:
        move = bestTwoOpt();
        break;
      case Neighbourhood::kOrOpt1:
        move = bestOrOpt(1);
        break;
      case Neighbourhood::kOrOpt2:
        move = bestOrOpt(2);
        break;
      case Neighbourhood::kOrOpt3:
        move = bestOrOpt(3);
        break;
      case Neighbourhood::kSwap:
        move = bestSwap();
        break;
    }
    if (!improves(move.objective, state_.objective())) return false;
    switch (n) {
      case Neighbourhood::kTwoOpt:
        state_.applyTwoOpt(move.a, move.b);
        break;
      case Neighbourhood::kOrOpt1:
      case Neighbourhood::kOrOpt2:
      case Neighbourhood::kOrOpt3:
        state_.applyOrOpt(move.a, move.b, move.c, move.reverse);
        break;
      case Neighbourhood::kSwap:
        state_.applySwap(move.a, move.b);
        break;
    }
    if (options_.neighbours != nullptr) updatePositions();
    updatePieces();
    return true;
  }

 private:
  RouteState& state_;
  const LocalSearchOptions& options_;
  std::vector<int> position_;
  std::vector<Piece> head_, tail_;
};

}  // namespace

double localSearch(RouteState& state, Random& rng, const LocalSearchOptions& options) {
  if (state.lastMovable() < 2) return state.objective();
  std::vector<Neighbourhood> all{Neighbourhood::kTwoOpt};
  if (options.or_opt) {
    all.push_back(Neighbourhood::kOrOpt1);
    all.push_back(Neighbourhood::kOrOpt2);
    all.push_back(Neighbourhood::kOrOpt3);
  }
  if (options.swap) all.push_back(Neighbourhood::kSwap);
  Descent descent(state, options);
  if (options.neighbours != nullptr) descent.updatePositions();
  descent.updatePieces();
  std::vector<Neighbourhood> remaining = all;
  while (!remaining.empty()) {
    const auto k = static_cast<std::size_t>(
        rng.uniformInt(0, static_cast<std::int64_t>(remaining.size()) - 1));
    if (descent.tryImprove(remaining[k])) {
      remaining = all;
    } else {
      remaining.erase(remaining.begin() + static_cast<std::ptrdiff_t>(k));
    }
  }
  return state.objective();
}

void cheapestInsertion(RouteState& state, std::vector<int> nodes, Random* rng, double noise) {
  const bool noisy = rng != nullptr && noise > 0.0;
  // evalInsert(node, p) = objective of head(p) + node + tail(p), the pieces hoisted per step.
  std::vector<Piece> head, tail;
  while (!nodes.empty()) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_node = 0;
    int best_position = 0;
    const int last = state.lastMovable();
    const int end = state.size() - 1;
    const double base = state.objective();
    head.resize(static_cast<std::size_t>(last) + 1);
    tail.resize(static_cast<std::size_t>(last) + 1);
    for (int p = 0; p <= last; ++p) {
      head[static_cast<std::size_t>(p)] = state.forward(0, p);
      if (p < end) tail[static_cast<std::size_t>(p)] = state.forward(p + 1, end);
    }
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const Piece node = state.single(nodes[k]);
      for (int p = 0; p <= last; ++p) {
        Piece r = state.join(head[static_cast<std::size_t>(p)], node);
        if (p < end) r = state.join(r, tail[static_cast<std::size_t>(p)]);
        double objective = state.objectiveOf(r);
        if (noisy) objective = base + (objective - base) * rng->uniform(1.0 - noise, 1.0 + noise);
        if (objective < best) {
          best = objective;
          best_node = k;
          best_position = p;
        }
      }
    }
    state.applyInsert(nodes[best_node], best_position);
    nodes.erase(nodes.begin() + static_cast<std::ptrdiff_t>(best_node));
  }
}

void doubleBridge(RouteState& state, Random& rng, int max_segment) {
  const int last = state.lastMovable();
  if (last < 2) return;
  if (last < 3) {
    state.applySwap(1, 2);
    return;
  }
  const int max_length = std::max(1, std::min(max_segment, last / 3));
  const int a = static_cast<int>(rng.uniformInt(1, last - 1));
  const int len_y = static_cast<int>(rng.uniformInt(1, std::min(max_length, last - a)));
  const int b = a + len_y;  // <= last
  const int len_z = static_cast<int>(rng.uniformInt(1, std::min(max_length, last + 1 - b)));
  // Move the segment Y = [a, b-1] to just after Z = [b, b + len_z - 1]: an or-opt of a long block.
  state.applyOrOpt(a, len_y, b + len_z - 1, false);
}

}  // namespace stem::route
