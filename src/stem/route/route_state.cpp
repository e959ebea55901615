#include "stem/route/route_state.h"

#include <algorithm>
#include <numeric>

#include "stem/core/error.h"

namespace stem::route {

SearchInstance::SearchInstance(const RouteProblem& problem) {
  n_ = problem.numNodes();
  closed_ =
      problem.objective == Objective::kMlpClosed || problem.objective == Objective::kTspClosed;
  m_ = n_ + (closed_ ? 1 : 0);
  beta_ = problem.pathLengthWeight();
  cost_.assign(static_cast<std::size_t>(m_) * static_cast<std::size_t>(m_), 0.0);
  weight_.assign(static_cast<std::size_t>(m_), 0.0);
  auto original = [this](int v) { return v == n_ ? 0 : v; };
  for (int i = 0; i < m_; ++i) {
    for (int j = 0; j < m_; ++j) {
      cost_[static_cast<std::size_t>(i) * static_cast<std::size_t>(m_) +
            static_cast<std::size_t>(j)] = problem.costs(original(i), original(j));
    }
  }
  for (int v = 0; v < n_; ++v) weight_[static_cast<std::size_t>(v)] = problem.weightOf(v);
  if (closed_)
    weight_[static_cast<std::size_t>(n_)] = problem.objective == Objective::kMlpClosed ? 1.0 : 0.0;
}

std::vector<std::vector<int>> SearchInstance::nearestNeighbours(int k) const {
  std::vector<std::vector<int>> lists(static_cast<std::size_t>(m_));
  std::vector<int> customers;
  for (int v = 1; v < n_; ++v) customers.push_back(v);
  for (int v = 0; v < m_; ++v) {
    std::vector<int> others;
    for (int u : customers) {
      if (u != v) others.push_back(u);
    }
    const int keep = std::min<int>(k, static_cast<int>(others.size()));
    std::partial_sort(others.begin(), others.begin() + keep, others.end(), [&](int a, int b) {
      const double ca = cost(v, a), cb = cost(v, b);
      return ca < cb || (ca == cb && a < b);
    });
    others.resize(static_cast<std::size_t>(keep));
    lists[static_cast<std::size_t>(v)] = std::move(others);
  }
  return lists;
}

RouteState::RouteState(const SearchInstance& instance) : instance_(&instance) { resetToStart(); }

void RouteState::assign(std::vector<int> route) {
  STEM_ASSERT(!route.empty() && route.front() == 0, "route must start at node 0");
  STEM_ASSERT(!instance_->closed() || route.back() == instance_->numProblemNodes(),
              "closed route must end with the end copy");
  route_ = std::move(route);
  rebuild();
}

void RouteState::resetToStart() {
  std::vector<int> route{0};
  if (instance_->closed()) route.push_back(instance_->numProblemNodes());
  assign(std::move(route));
}

void RouteState::rebuild() {
  const std::size_t s = route_.size();
  fwd_.assign(s, 0.0);
  bwd_.assign(s, 0.0);
  mass_.assign(s + 1, 0.0);
  wfwd_.assign(s + 1, 0.0);
  wbwd_.assign(s + 1, 0.0);
  for (std::size_t k = 1; k < s; ++k) {
    fwd_[k] = fwd_[k - 1] + instance_->cost(route_[k - 1], route_[k]);
    bwd_[k] = bwd_[k - 1] + instance_->cost(route_[k], route_[k - 1]);
  }
  for (std::size_t k = 0; k < s; ++k) {
    const double w = instance_->weight(route_[k]);
    mass_[k + 1] = mass_[k] + w;
    wfwd_[k + 1] = wfwd_[k] + w * fwd_[k];
    wbwd_[k + 1] = wbwd_[k] + w * bwd_[k];
  }
}

double RouteState::evalTwoOpt(int i, int j) const {
  Piece p = join(forward(0, i - 1), reversed(i, j));
  if (j + 1 < size()) p = join(p, forward(j + 1, size() - 1));
  return objectiveOf(p);
}

void RouteState::applyTwoOpt(int i, int j) {
  std::reverse(route_.begin() + i, route_.begin() + j + 1);
  rebuild();
}

double RouteState::evalOrOpt(int i, int len, int p, bool reverse) const {
  const int e = i + len - 1;
  const Piece block = reverse ? reversed(i, e) : forward(i, e);
  Piece r;
  int tail;
  if (p < i) {
    r = join(join(forward(0, p), block), forward(p + 1, i - 1));
    tail = e + 1;
  } else {
    r = join(join(forward(0, i - 1), forward(e + 1, p)), block);
    tail = p + 1;
  }
  if (tail < size()) r = join(r, forward(tail, size() - 1));
  return objectiveOf(r);
}

void RouteState::applyOrOpt(int i, int len, int p, bool reverse) {
  std::vector<int> block(route_.begin() + i, route_.begin() + i + len);
  if (reverse) std::reverse(block.begin(), block.end());
  if (p < i) {
    route_.erase(route_.begin() + i, route_.begin() + i + len);
    route_.insert(route_.begin() + p + 1, block.begin(), block.end());
  } else {
    route_.insert(route_.begin() + p + 1, block.begin(), block.end());
    route_.erase(route_.begin() + i, route_.begin() + i + len);
  }
  rebuild();
}

double RouteState::evalSwap(int i, int j) const {
  Piece r = join(forward(0, i - 1), single(route_[static_cast<std::size_t>(j)]));
  if (j > i + 1) r = join(r, forward(i + 1, j - 1));
  r = join(r, single(route_[static_cast<std::size_t>(i)]));
  if (j + 1 < size()) r = join(r, forward(j + 1, size() - 1));
  return objectiveOf(r);
}

void RouteState::applySwap(int i, int j) {
  std::swap(route_[static_cast<std::size_t>(i)], route_[static_cast<std::size_t>(j)]);
  rebuild();
}

double RouteState::evalInsert(int node, int p) const {
  Piece r = join(forward(0, p), single(node));
  if (p + 1 < size()) r = join(r, forward(p + 1, size() - 1));
  return objectiveOf(r);
}

void RouteState::applyInsert(int node, int p) {
  route_.insert(route_.begin() + p + 1, node);
  rebuild();
}

void RouteState::removePositions(std::vector<int> positions) {
  std::sort(positions.begin(), positions.end(), std::greater<>());
  for (int p : positions) {
    STEM_ASSERT(p >= 1 && p <= lastMovable(), "only movable positions can be removed");
    route_.erase(route_.begin() + p);
  }
  rebuild();
}

}  // namespace stem::route
