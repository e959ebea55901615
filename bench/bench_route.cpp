// bench_route: speed and quality of the route solvers.
//  * BM_Planner/<solver>/<N>: WMLP on random planner-like instances, N viewpoints + the start
//    (positions in a 30 x 30 x 4 m box with a yaw each; travel time = max(distance / 1 m/s,
//    |yaw change| / 1 rad/s), the paper's cost without obstacles; weights = gains in [1, 100)).
//    Wall time of one solve at the default budget (100 rounds); counters: objective, and gap_pct
//    to the best objective found by LNS in 1 s.
//  * BM_PlannerAnytime/<N>: time for LNS to come within 1% and 0.5% of the best value it finds in
//    1 s (median and max over 5 instances, seed 1), counters t1pct_ms, t05pct_ms (wall), r05pct
//    (rounds to 0.5%) and rounds_per_ms.
//  * BM_PlannerWarm/<N>: one planning iteration later (5 viewpoints gone, 5 new, poses and gains
//    jittered), LNS warm started from the previous tour (RouteProblem::initial_order) versus cold:
//    time to within 0.5% of the cold 1 s best, gap of the first tour, gap after 100 rounds.
//  * BM_LiteratureMlp/<instance>, BM_LiteratureTsp/<instance>: closed MLP by LNS in 2 s and TSP by
//    the TSP solver in 1 s on the 22 TSPLIB instances of ../shared/reference/mlp_tsp.md; counters
//    gap_pct to the literature value and t_best_ms (time of the last improvement).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "stem/core/random.h"
#include "stem/route/solver.h"
#include "stem/route/tsplib.h"

namespace {

using namespace stem::route;

/// A viewpoint: x, y, z in m and yaw in rad.
using Pose = std::array<double, 4>;

RouteProblem plannerProblem(const std::vector<Pose>& pose, std::vector<double> w) {
  const int n = static_cast<int>(pose.size());
  CostMatrix c(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const auto& a = pose[static_cast<std::size_t>(i)];
      const auto& b = pose[static_cast<std::size_t>(j)];
      const double distance =
          std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                    (a[2] - b[2]) * (a[2] - b[2]));
      const double yaw = std::abs(std::remainder(a[3] - b[3], 2.0 * M_PI));
      c(i, j) = std::max(distance / 1.0, yaw / 1.0);
    }
  }
  return RouteProblem{c, std::move(w), Objective::kWmlp};
}

Pose randomPose(stem::Random& rng) {
  return {rng.uniform(0, 30), rng.uniform(0, 30), rng.uniform(0.5, 4.5), rng.uniform(-M_PI, M_PI)};
}

RouteProblem plannerInstance(int viewpoints, std::uint64_t seed) {
  stem::Random rng(seed);
  const int n = viewpoints + 1;
  std::vector<Pose> pose(static_cast<std::size_t>(n));
  for (auto& p : pose) p = randomPose(rng);
  std::vector<double> w(static_cast<std::size_t>(n), 0.0);
  for (int i = 1; i < n; ++i) w[static_cast<std::size_t>(i)] = rng.uniform(1, 100);
  return plannerProblem(pose, std::move(w));
}

StopCondition timeLimit(double ms) {
  StopCondition stop;
  stop.max_rounds = std::numeric_limits<int>::max();
  stop.time_limit_ms = ms;
  return stop;
}

double referenceBest(int viewpoints, std::uint64_t seed) {
  static std::map<std::pair<int, std::uint64_t>, double> cache;
  const auto key = std::make_pair(viewpoints, seed);
  if (!cache.count(key)) {
    cache[key] = makeRouteSolver(SolverType::kLns)
                     ->solve(plannerInstance(viewpoints, seed), timeLimit(1000), 1)
                     .objective;
  }
  return cache[key];
}

void BM_Planner(benchmark::State& state, SolverType type) {
  const int n = static_cast<int>(state.range(0));
  const RouteProblem problem = plannerInstance(n, 100);
  const auto solver = makeRouteSolver(type);
  RouteResult result;
  for (auto _ : state) {
    result = solver->solve(problem, StopCondition{}, 1);
    benchmark::DoNotOptimize(result.objective);
  }
  state.counters["objective"] = result.objective;
  state.counters["gap_pct"] = 100.0 * (result.objective / referenceBest(n, 100) - 1.0);
}

/// Time (ms) and round of the first improvement within `fraction` of `reference`; the run's end
/// when none is.
std::pair<double, int> timeToWithin(const RouteResult& result, double reference, double fraction) {
  for (const auto& improvement : result.history) {
    if (improvement.objective <= (1.0 + fraction) * reference)
      return {improvement.time_ms, improvement.round};
  }
  return {result.time_ms, result.rounds};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void BM_PlannerAnytime(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<double> t1, t05, r05, rounds_per_ms;
  for (auto _ : state) {
    t1.clear();
    t05.clear();
    r05.clear();
    rounds_per_ms.clear();
    for (std::uint64_t instance = 0; instance < 5; ++instance) {
      const RouteProblem problem = plannerInstance(n, 200 + instance);
      const RouteResult result =
          makeRouteSolver(SolverType::kLns)->solve(problem, timeLimit(1000), 1);
      t1.push_back(timeToWithin(result, result.objective, 0.01).first);
      const auto [t, round] = timeToWithin(result, result.objective, 0.005);
      t05.push_back(t);
      r05.push_back(round);
      rounds_per_ms.push_back(result.rounds / result.time_ms);
    }
  }
  state.counters["t1pct_ms"] = median(t1);
  state.counters["t1pct_max_ms"] = *std::max_element(t1.begin(), t1.end());
  state.counters["t05pct_ms"] = median(t05);
  state.counters["t05pct_max_ms"] = *std::max_element(t05.begin(), t05.end());
  state.counters["r05pct"] = median(r05);
  state.counters["rounds_per_ms"] = median(rounds_per_ms);
}

/// One planning iteration's change of the route problem: the previous instance, the next one
/// (5 viewpoints gone, 5 new, the others and the start moved by ~0.3 m / 0.1 rad, gains +-10%)
/// and the map previous node -> next node (-1 = gone).
struct Iteration {
  RouteProblem previous, next;
  std::vector<int> next_of;
};

Iteration plannerIteration(int viewpoints, std::uint64_t seed) {
  stem::Random rng(seed);
  const RouteProblem previous = plannerInstance(viewpoints, seed);
  Iteration it{previous, {}, std::vector<int>(static_cast<std::size_t>(viewpoints) + 1, 0)};
  std::vector<int> gone(static_cast<std::size_t>(viewpoints));
  std::iota(gone.begin(), gone.end(), 1);
  std::shuffle(gone.begin(), gone.end(), rng.engine());
  gone.resize(5);
  // Re-draw the previous poses (plannerInstance's sequence) and perturb them.
  stem::Random again(seed);
  std::vector<Pose> pose(static_cast<std::size_t>(viewpoints) + 1);
  for (auto& p : pose) p = randomPose(again);
  std::vector<Pose> next_pose;
  std::vector<double> next_w;
  for (int v = 0; v <= viewpoints; ++v) {
    if (std::find(gone.begin(), gone.end(), v) != gone.end()) {
      it.next_of[static_cast<std::size_t>(v)] = -1;
      continue;
    }
    Pose p = pose[static_cast<std::size_t>(v)];
    for (int k = 0; k < 3; ++k) p[static_cast<std::size_t>(k)] += rng.normal(0.0, 0.3);
    p[3] += rng.normal(0.0, 0.1);
    it.next_of[static_cast<std::size_t>(v)] = static_cast<int>(next_pose.size());
    next_pose.push_back(p);
    next_w.push_back(
        v == 0 ? 0.0 : previous.weights[static_cast<std::size_t>(v)] * rng.uniform(0.9, 1.1));
  }
  for (int k = 0; k < 5; ++k) {
    next_pose.push_back(randomPose(rng));
    next_w.push_back(rng.uniform(1, 100));
  }
  it.next = plannerProblem(next_pose, std::move(next_w));
  return it;
}

/// Warm versus cold start on the next planning iteration: time to within 0.5% of the best of 1 s
/// (cold, seed 1), gap of the first tour and gap after the default 100 rounds (5 instances).
void BM_PlannerWarm(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto lns = makeRouteSolver(SolverType::kLns);
  std::map<std::string, std::vector<double>> v;
  for (auto _ : state) {
    v.clear();
    for (std::uint64_t instance = 0; instance < 5; ++instance) {
      Iteration it = plannerIteration(n, 400 + instance);
      const RouteResult previous = lns->solve(it.previous, StopCondition{}, 1);
      const double reference = lns->solve(it.next, timeLimit(1000), 1).objective;
      RouteProblem warm_problem = it.next;
      warm_problem.initial_order = warmStartOrder(previous.order, it.next_of);
      for (const auto& [name, problem] :
           {std::pair<std::string, const RouteProblem*>{"cold", &it.next},
            std::pair<std::string, const RouteProblem*>{"warm", &warm_problem}}) {
        const RouteResult timed = lns->solve(*problem, timeLimit(1000), 2);
        v[name + "_t05pct_ms"].push_back(timeToWithin(timed, reference, 0.005).first);
        v[name + "_start_gap_pct"].push_back(100.0 *
                                             (timed.history.front().objective / reference - 1.0));
        const RouteResult rounds = lns->solve(*problem, StopCondition{}, 2);
        v[name + "_100r_gap_pct"].push_back(100.0 * (rounds.objective / reference - 1.0));
        v[name + "_100r_ms"].push_back(rounds.time_ms);
      }
    }
  }
  for (const auto& [name, values] : v) {
    state.counters[name] = median(values);
    if (name.find("t05pct") != std::string::npos)
      state.counters[name.substr(0, 4) + "_t05pct_max_ms"] =
          *std::max_element(values.begin(), values.end());
  }
}

struct Literature {
  const char* name;
  double closed_mlp;
  double tsp;
};

constexpr Literature kLiterature[] = {
    {"dantzig42", 12528, 699},  {"swiss42", 22327, 1273},    {"att48", 209320, 10628},
    {"gr48", 102378, 5046},     {"hk48", 247926, 11461},     {"eil51", 10178, 426},
    {"berlin52", 143721, 7542}, {"brazil58", 512361, 25395}, {"st70", 20557, 675},
    {"eil76", 17976, 538},      {"pr76", 3455242, 108159},   {"gr96", 2097170, 55209},
    {"rat99", 57986, 1211},     {"kroA100", 983128, 21282},  {"kroB100", 986008, 22141},
    {"kroC100", 961324, 20749}, {"kroD100", 976965, 21294},  {"kroE100", 971266, 22068},
    {"rd100", 340047, 7910},    {"eil101", 27513, 629},      {"lin105", 603910, 14379},
    {"pr107", 2026626, 44303}};

void BM_Literature(benchmark::State& state, Literature instance, bool mlp) {
  const TsplibInstance file =
      readTsplib(std::string(STEM_SOURCE_DIR) + "/tests/data/tsplib/" + instance.name + ".tsp");
  const RouteProblem problem{file.costs, {}, mlp ? Objective::kMlpClosed : Objective::kTspClosed};
  const auto solver = makeRouteSolver(mlp ? SolverType::kLns : SolverType::kTsp);
  // A different seed per repetition (--benchmark_repetitions), the same sequence on every run.
  static std::map<std::string, std::uint64_t> runs;
  const std::uint64_t seed = 1 + runs[std::string(instance.name) + (mlp ? "/mlp" : "/tsp")]++;
  RouteResult result;
  for (auto _ : state) {
    result = solver->solve(problem, timeLimit(mlp ? 2000 : 1000), seed);
  }
  const double reference = mlp ? instance.closed_mlp : instance.tsp;
  state.counters["objective"] = result.objective;
  state.counters["gap_pct"] = 100.0 * (result.objective / reference - 1.0);
  state.counters["t_best_ms"] = result.history.back().time_ms;
}

const int kRegistered = [] {
  for (SolverType type : {SolverType::kLns, SolverType::kTsp, SolverType::kGreedyWeight}) {
    benchmark::RegisterBenchmark(("BM_Planner/" + std::string(toString(type))).c_str(), BM_Planner,
                                 type)
        ->Arg(10)
        ->Arg(20)
        ->Arg(50)
        ->Arg(100)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("BM_PlannerAnytime", BM_PlannerAnytime)
      ->Arg(10)
      ->Arg(20)
      ->Arg(50)
      ->Arg(100)
      ->Arg(200)
      ->Iterations(1)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_PlannerWarm", BM_PlannerWarm)
      ->Arg(50)
      ->Arg(100)
      ->Arg(200)
      ->Iterations(1)
      ->Unit(benchmark::kMillisecond);
  for (const Literature& instance : kLiterature) {
    benchmark::RegisterBenchmark(("BM_LiteratureMlp/" + std::string(instance.name)).c_str(),
                                 BM_Literature, instance, true)
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_LiteratureTsp/" + std::string(instance.name)).c_str(),
                                 BM_Literature, instance, false)
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
  }
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
