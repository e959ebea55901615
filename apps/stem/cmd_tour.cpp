// `stem tour`: solve a routing problem read from a TSPLIB file or a stem route file (TSPLIB with
// real-valued EXPLICIT costs and a NODE_WEIGHT_SECTION, see src/stem/route/tsplib.h) and print
// the objective and the visiting order (0-based: node k is node k + 1 of the file).

#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.h"
#include "stem/core/error.h"
#include "stem/route/solver.h"
#include "stem/route/tsplib.h"

namespace stem::app {
namespace {

struct TourOptions {
  std::string file;
  std::string objective;
  std::string solver = "lns";
  double time_limit_ms = 0.0;
  int rounds = -1;
  int stall_rounds = 0;
  std::uint64_t seed = 1;
  bool json = false;
};

int runTour(const TourOptions& o) {
  const route::TsplibInstance instance = route::readTsplib(o.file);
  route::RouteProblem problem;
  problem.costs = instance.costs;
  problem.weights = instance.weights;
  const std::string objective_name =
      !o.objective.empty() ? o.objective : (instance.weights.empty() ? "tsp" : "wmlp");
  problem.objective = route::parseObjective(objective_name);
  if (problem.objective == route::Objective::kWmlp && instance.weights.empty()) {
    fail(o.file,
         ": --objective wmlp needs node weights (a NODE_WEIGHT_SECTION); use mlp for unit "
         "weights");
  }
  route::StopCondition stop;
  stop.time_limit_ms = o.time_limit_ms;
  stop.max_rounds =
      o.rounds >= 0 ? o.rounds : (o.time_limit_ms > 0.0 ? std::numeric_limits<int>::max() : 100);
  stop.max_rounds_without_improvement = o.stall_rounds;
  const auto solver = route::makeRouteSolver(route::parseSolverType(o.solver));
  const route::RouteResult result = solver->solve(problem, stop, o.seed);

  if (o.json) {
    nlohmann::json j;
    j["file"] = o.file;
    j["name"] = instance.name;
    j["nodes"] = problem.numNodes();
    j["objective_kind"] = std::string(route::toString(problem.objective));
    j["solver"] = std::string(route::toString(result.solver));
    j["objective"] = result.objective;
    j["order"] = result.order;
    j["status"] = std::string(route::toString(result.status));
    j["rounds"] = result.rounds;
    j["time_ms"] = result.time_ms;
    j["seed"] = result.seed;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::ostringstream order;
  for (std::size_t k = 0; k < result.order.size(); ++k) order << (k ? " " : "") << result.order[k];
  std::cout << "instance:  " << (instance.name.empty() ? o.file : instance.name) << " ("
            << problem.numNodes() << " nodes)\n"
            << "objective: " << route::toString(problem.objective) << " = " << result.objective
            << "\n"
            << "solver:    " << route::toString(result.solver) << ", "
            << route::toString(result.status) << " after " << result.rounds << " rounds, "
            << result.time_ms << " ms, seed " << result.seed << "\n"
            << "order:     " << order.str() << "\n";
  return 0;
}

const CommandRegistration kRegistration{Command{
    "tour", "Solve a routing problem (WMLP / MLP / TSP) from a TSPLIB or stem route file",
    [](CLI::App& sub) {
      auto options = std::make_shared<TourOptions>();
      sub.add_option("file", options->file,
                     "TSPLIB file (TSP/ATSP; EUC_2D, CEIL_2D, ATT, GEO, EXPLICIT) or stem route "
                     "file with NODE_WEIGHT_SECTION; its first node is the start")
          ->required();
      sub.add_option("--objective", options->objective,
                     "wmlp | mlp | mlp-closed | tsp-open | tsp (default: wmlp with node weights, "
                     "else tsp)");
      sub.add_option("--solver", options->solver, "lns | tsp | greedy | greedy-nearest | exact")
          ->capture_default_str();
      sub.add_option("--time-limit-ms", options->time_limit_ms,
                     "wall-clock budget in ms (0 = none; results then depend on machine speed)")
          ->capture_default_str();
      sub.add_option("--rounds", options->rounds,
                     "improvement rounds (default: 100 without a time limit, unlimited with one)");
      sub.add_option("--stall-rounds", options->stall_rounds,
                     "stop after this many rounds without improvement (0 = never)")
          ->capture_default_str();
      sub.add_option("--seed", options->seed, "random seed")->capture_default_str();
      sub.add_flag("--json", options->json, "print a JSON result (objective, order, time, seed)");
      return [options] { return runTour(*options); };
    }}};

}  // namespace
}  // namespace stem::app
