#include "stem/route/problem.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "stem/core/error.h"

namespace stem::route {

std::string_view toString(Objective objective) {
  switch (objective) {
    case Objective::kWmlp:
      return "wmlp";
    case Objective::kMlp:
      return "mlp";
    case Objective::kMlpClosed:
      return "mlp-closed";
    case Objective::kTspOpen:
      return "tsp-open";
    case Objective::kTspClosed:
      return "tsp";
  }
  return "unknown";
}

Objective parseObjective(std::string_view name) {
  for (Objective o : {Objective::kWmlp, Objective::kMlp, Objective::kMlpClosed, Objective::kTspOpen,
                      Objective::kTspClosed}) {
    if (name == toString(o)) return o;
  }
  fail("objective = '", name, "': must be one of wmlp, mlp, mlp-closed, tsp-open, tsp");
}

void RouteProblem::validate() const {
  if (costs.size() == 0) fail("RouteProblem.costs: empty matrix: needs at least the start node 0");
  costs.validate("RouteProblem.costs");
  const int n = costs.size();
  if (objective == Objective::kWmlp || !weights.empty()) {
    if (static_cast<int>(weights.size()) != n) {
      fail("RouteProblem.weights: size = ", weights.size(), ": must equal the number of nodes (", n,
           ")");
    }
    for (int i = 0; i < n; ++i) {
      const double w = weights[static_cast<std::size_t>(i)];
      if (!std::isfinite(w) || w < 0.0) {
        fail("RouteProblem.weights[", i, "] = ", w, ": must be finite and >= 0");
      }
    }
  }
  if (!std::isfinite(end_weight) || end_weight < 0.0) {
    fail("RouteProblem.end_weight = ", end_weight, ": must be finite and >= 0");
  }
  std::vector<char> listed(static_cast<std::size_t>(n), 0);
  for (std::size_t k = 0; k < initial_order.size(); ++k) {
    const int v = initial_order[k];
    if (v < 0 || v >= n) {
      fail("RouteProblem.initial_order[", k, "] = ", v, ": must be a node in [0, ", n - 1, "]");
    }
    if (v == 0 && k != 0) {
      fail("RouteProblem.initial_order[", k, "] = 0: the start node 0 may only come first");
    }
    if (listed[static_cast<std::size_t>(v)] != 0) {
      fail("RouteProblem.initial_order[", k, "] = ", v, ": node listed twice");
    }
    listed[static_cast<std::size_t>(v)] = 1;
  }
}

std::vector<int> warmStartOrder(std::span<const int> previous_order,
                                std::span<const int> current_of) {
  std::vector<int> order{0};
  int largest = 0;
  for (int current : current_of) largest = std::max(largest, current);
  std::vector<char> seen(static_cast<std::size_t>(largest) + 1, 0);
  for (std::size_t k = 0; k < previous_order.size(); ++k) {
    const int previous = previous_order[k];
    if (previous < 0 || previous >= static_cast<int>(current_of.size())) {
      fail("warmStartOrder: previous_order[", k, "] = ", previous, ": must be in [0, ",
           static_cast<int>(current_of.size()) - 1, "] (the size of current_of)");
    }
    const int current = current_of[static_cast<std::size_t>(previous)];
    if (current <= 0) continue;  // gone, or the start (always first)
    if (seen[static_cast<std::size_t>(current)] != 0) {
      fail("warmStartOrder: current node ", current, " is the image of two previous nodes");
    }
    seen[static_cast<std::size_t>(current)] = 1;
    order.push_back(current);
  }
  return order;
}

double RouteProblem::pathLengthWeight() const {
  switch (objective) {
    case Objective::kWmlp:
      return end_weight;
    case Objective::kMlp:
    case Objective::kMlpClosed:
      return 0.0;
    case Objective::kTspOpen:
    case Objective::kTspClosed:
      return 1.0;
  }
  return 0.0;
}

double RouteProblem::weightOf(int node) const {
  if (node == 0) return 0.0;
  switch (objective) {
    case Objective::kWmlp:
      return weights[static_cast<std::size_t>(node)];
    case Objective::kMlp:
    case Objective::kMlpClosed:
      return 1.0;
    case Objective::kTspOpen:
    case Objective::kTspClosed:
      return 0.0;
  }
  return 0.0;
}

void checkTour(const RouteProblem& problem, std::span<const int> order) {
  const int n = problem.numNodes();
  if (static_cast<int>(order.size()) != n) {
    fail("tour: ", order.size(), " nodes: must visit all ", n, " nodes once");
  }
  if (n > 0 && order[0] != 0) fail("tour: starts at node ", order[0], ": must start at node 0");
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const int v = order[k];
    if (v < 0 || v >= n) fail("tour[", k, "] = ", v, ": must be in [0, ", n - 1, "]");
    if (seen[static_cast<std::size_t>(v)]) fail("tour[", k, "] = ", v, ": node visited twice");
    seen[static_cast<std::size_t>(v)] = 1;
  }
}

double evaluateTour(const RouteProblem& problem, std::span<const int> order) {
  checkTour(problem, order);
  const int n = problem.numNodes();
  double time = 0.0;
  double latency = 0.0;
  for (int k = 1; k < n; ++k) {
    time +=
        problem.costs(order[static_cast<std::size_t>(k - 1)], order[static_cast<std::size_t>(k)]);
    latency += problem.weightOf(order[static_cast<std::size_t>(k)]) * time;
  }
  const double back = problem.costs(order[static_cast<std::size_t>(n - 1)], 0);
  switch (problem.objective) {
    case Objective::kWmlp:
      return latency + problem.end_weight * time;
    case Objective::kMlp:
      return latency;
    case Objective::kMlpClosed:
      return latency + time + back;
    case Objective::kTspOpen:
      return time;
    case Objective::kTspClosed:
      return time + back;
  }
  return latency;
}

std::vector<double> arrivalTimes(const CostMatrix& costs, std::span<const int> order) {
  std::vector<double> arrival(static_cast<std::size_t>(costs.size()), 0.0);
  double time = 0.0;
  for (std::size_t k = 1; k < order.size(); ++k) {
    time += costs(order[k - 1], order[k]);
    arrival[static_cast<std::size_t>(order[k])] = time;
  }
  return arrival;
}

}  // namespace stem::route
