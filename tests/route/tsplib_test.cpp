// TSPLIB parsing and distance functions against the values of ../shared/reference/mlp_tsp.md.

#include "stem/route/tsplib.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "route_test_util.h"
#include "stem/core/error.h"
#include "stem/route/solver.h"

namespace stem::route {
namespace {

using test::dataPath;

std::string errorOf(std::string_view text) {
  try {
    parseTsplib(text, "bad.tsp");
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

/// High-water mark of this process's resident memory, kB (getrusage).
long peakResidentKb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

TEST(Tsplib, Berlin52OptimalTourLengthIs7542) {
  const TsplibInstance berlin = readTsplib(dataPath("berlin52.tsp"));
  EXPECT_EQ(berlin.name, "berlin52");
  EXPECT_EQ(berlin.type, "TSP");
  EXPECT_EQ(berlin.edge_weight_type, "EUC_2D");
  ASSERT_EQ(berlin.costs.size(), 52);
  // TSPLIB berlin52.opt.tour (1-based).
  const std::vector<int> tour1 = {1,  49, 32, 45, 19, 41, 8,  9,  10, 43, 33, 51, 11,
                                  52, 14, 13, 47, 26, 27, 28, 12, 25, 4,  6,  15, 5,
                                  24, 48, 38, 37, 40, 39, 36, 35, 34, 44, 46, 16, 29,
                                  50, 20, 23, 30, 2,  7,  42, 21, 17, 3,  18, 31, 22};
  std::vector<int> order;
  for (int v : tour1) order.push_back(v - 1);
  const RouteProblem problem{berlin.costs, {}, Objective::kTspClosed};
  EXPECT_EQ(evaluateTour(problem, order), 7542.0);
  EXPECT_TRUE(berlin.costs.isSymmetric());
}

TEST(Tsplib, DistanceFunctions) {
  EXPECT_EQ(tsplibEuc2d(0, 0, 3, 4), 5.0);
  EXPECT_EQ(tsplibEuc2d(0, 0, 1, 1), 1.0);    // nint(1.414)
  EXPECT_EQ(tsplibEuc2d(0, 0, 1.5, 0), 2.0);  // nint(1.5)
  // ATT: r = sqrt(100 / 10) = 3.162..., t = 3 < r -> 4.
  EXPECT_EQ(tsplibAtt(0, 0, 10, 0), 4.0);
  // r = sqrt((900 + 100) / 10) = 10 exactly -> 10.
  EXPECT_EQ(tsplibAtt(0, 0, 30, 10), 10.0);
  // GEO is integer and symmetric; burma14 nodes 1 and 2 (16.47 96.10 / 16.47 94.44): 153 km.
  EXPECT_EQ(tsplibGeo(16.47, 96.10, 16.47, 94.44), 153.0);
  EXPECT_EQ(tsplibGeo(16.47, 94.44, 16.47, 96.10), 153.0);
}

TEST(Tsplib, SmallClosedMlpAndTspOptimaByDynamicProgramming) {
  // mlp_tsp.md: closed MLP burma14 20315 (GEO), gr17 12994 (EXPLICIT LOWER_DIAG_ROW);
  // TSPLIB optima burma14 3323, gr17 2085.
  const auto exact = makeRouteSolver(SolverType::kExact);
  struct Case {
    const char* file;
    double closed_mlp;
    double tsp;
  };
  for (const Case& c : {Case{"burma14.tsp", 20315, 3323}, Case{"gr17.tsp", 12994, 2085}}) {
    const TsplibInstance instance = readTsplib(dataPath(c.file));
    EXPECT_EQ(exact->solve({instance.costs, {}, Objective::kMlpClosed}, {}, 0).objective,
              c.closed_mlp)
        << c.file;
    EXPECT_EQ(exact->solve({instance.costs, {}, Objective::kTspClosed}, {}, 0).objective, c.tsp)
        << c.file;
  }
}

TEST(Tsplib, EveryFormatOfTheLiteratureSetParses) {
  // One instance per edge-weight type / format; checks a few distances by hand from the files.
  const TsplibInstance swiss = readTsplib(dataPath("swiss42.tsp"));  // FULL_MATRIX
  EXPECT_EQ(swiss.costs(0, 1), 15.0);
  EXPECT_EQ(swiss.costs(2, 3), 11.0);
  const TsplibInstance brazil = readTsplib(dataPath("brazil58.tsp"));  // UPPER_ROW
  EXPECT_EQ(brazil.costs(0, 1), 2635.0);
  EXPECT_EQ(brazil.costs(1, 0), 2635.0);
  EXPECT_EQ(brazil.costs(1, 2), 314.0);
  EXPECT_EQ(brazil.costs(0, 57), 739.0);
  const TsplibInstance gr17 = readTsplib(dataPath("gr17.tsp"));  // LOWER_DIAG_ROW
  EXPECT_EQ(gr17.costs(1, 0), 633.0);
  EXPECT_EQ(gr17.costs(0, 2), 257.0);
  EXPECT_EQ(gr17.costs(2, 1), 390.0);
  const TsplibInstance att = readTsplib(dataPath("att48.tsp"));  // ATT
  EXPECT_EQ(att.costs.size(), 48);
  const TsplibInstance gr96 = readTsplib(dataPath("gr96.tsp"));  // GEO, negative coordinates
  EXPECT_EQ(gr96.costs.size(), 96);
  EXPECT_TRUE(gr96.costs.isSymmetric());
  for (const char* file :
       {"dantzig42.tsp", "gr48.tsp",   "hk48.tsp",    "eil51.tsp",   "st70.tsp",    "eil76.tsp",
        "pr76.tsp",      "rat99.tsp",  "kroA100.tsp", "kroB100.tsp", "kroC100.tsp", "kroD100.tsp",
        "kroE100.tsp",   "rd100.tsp",  "eil101.tsp",  "lin105.tsp",  "pr107.tsp",   "gr21.tsp",
        "gr24.tsp",      "bayg29.tsp", "bays29.tsp",  "fri26.tsp"}) {
    const TsplibInstance instance = readTsplib(dataPath(file));
    EXPECT_NO_THROW(instance.costs.validate()) << file;
  }
}

TEST(Tsplib, RouteFileRoundTripWithWeights) {
  Random rng(4);
  const RouteProblem problem = test::randomProblem(rng, 7, Objective::kWmlp, true);
  const std::string text = formatRouteFile("roundtrip", problem.costs, problem.weights);
  const TsplibInstance back = parseTsplib(text, "roundtrip");
  EXPECT_EQ(back.type, "ATSP");
  EXPECT_EQ(back.costs.data(), problem.costs.data());
  EXPECT_EQ(back.weights, problem.weights);
  const std::string path = ::testing::TempDir() + "/stem_route_roundtrip.tsp";
  writeRouteFile(path, "roundtrip", problem.costs, problem.weights);
  EXPECT_EQ(readTsplib(path).costs.data(), problem.costs.data());
  std::remove(path.c_str());
}

TEST(Tsplib, MalformedFilesGiveClearErrors) {
  const std::string header = "NAME: x\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EUC_2D\n";
  EXPECT_NE(errorOf(header + "NODE_COORD_SECTION\n1 0 0\n2 1 1\nEOF\n").find("not a finite number"),
            std::string::npos);
  EXPECT_NE(errorOf(header + "NODE_COORD_SECTION\n1 0 0\n2 1 1\n").find("ends early"),
            std::string::npos);
  EXPECT_NE(errorOf(header + "NODE_COORD_SECTION\n1 0 0\n3 1 1\n2 2 2\n").find("node number"),
            std::string::npos);
  EXPECT_NE(errorOf(header + "NODE_COORD_SECTION\n1 0 0\n2 1 x\n3 2 2\n")
                .find("bad.tsp:7: NODE_COORD_SECTION"),
            std::string::npos);
  EXPECT_NE(errorOf(header).find("without NODE_COORD_SECTION"), std::string::npos);
  EXPECT_NE(errorOf("NAME: x\nTYPE: CVRP\n").find("TYPE = 'CVRP'"), std::string::npos);
  EXPECT_NE(errorOf("TYPE: TSP\nDIMENSION: -4\n").find("DIMENSION = '-4'"), std::string::npos);
  EXPECT_NE(errorOf("TYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EUC_3D\n").find("EDGE_WEIGHT_TYPE"),
            std::string::npos);
  EXPECT_NE(errorOf("TYPE: TSP\nNODE_COORD_SECTION\n").find("before DIMENSION"), std::string::npos);
  EXPECT_NE(
      errorOf("TYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_SECTION\n0 1\n")
          .find("EDGE_WEIGHT_FORMAT"),
      std::string::npos);
  EXPECT_NE(errorOf("TYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                    "EDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 -1\n1 0\n")
                .find("cost(1, 2) = -1"),
            std::string::npos);
  EXPECT_NE(errorOf("TYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                    "EDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 nan\n1 0\n")
                .find("not a finite number"),
            std::string::npos);
  EXPECT_NE(errorOf("TYPE: ATSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                    "EDGE_WEIGHT_FORMAT: UPPER_ROW\nEDGE_WEIGHT_SECTION\n1\n")
                .find("FULL_MATRIX"),
            std::string::npos);
  EXPECT_NE(errorOf("TYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                    "EDGE_WEIGHT_FORMAT: UPPER_ROW\nEDGE_WEIGHT_SECTION\n1\n"
                    "NODE_WEIGHT_SECTION\n0 -2\n")
                .find("weight of node 2"),
            std::string::npos);
  EXPECT_NE(errorOf("TYPE: TSP\nDIMENSION: 2\nFOO: 1\n").find("unknown keyword 'FOO'"),
            std::string::npos);
  EXPECT_NE(errorOf("NAME: x\n").find("missing DIMENSION"), std::string::npos);
  EXPECT_THROW(readTsplib("/nonexistent/file.tsp"), Error);
  EXPECT_EQ(errorOf(""), "bad.tsp: missing DIMENSION");
}

// Fuzzing findings (docs/robustness.md): each was a crash or sanitizer report before.
TEST(Tsplib, FuzzFindingsAreErrors) {
  // Sections sized by one DIMENSION, the matrix by another: heap overflow before.
  EXPECT_NE(errorOf("TYPE: TSP\nEDGE_WEIGHT_TYPE: EUC_2D\nDIMENSION: 2\nNODE_COORD_SECTION\n"
                    "1 0 0\n2 1 1\nDIMENSION: 3\n")
                .find("bad.tsp:7: DIMENSION given twice"),
            std::string::npos);
  // A large DIMENSION alone allocates nothing (3.2 GB before).
  EXPECT_NE(errorOf("TYPE: TSP\nDIMENSION: 20000\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                    "EDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n1\n")
                .find("ends early"),
            std::string::npos);
  // A large DIMENSION with its data section missing fails before the matrix is allocated (the
  // 3.2 GB dense matrix was allocated first before, an out-of-memory finding). The high-water mark
  // of this process's resident memory must not grow by anything near that.
  const long peak_before_kb = peakResidentKb();
  EXPECT_NE(errorOf("TYPE: TSP\nDIMENSION: 20000\nEDGE_WEIGHT_TYPE: EUC_2D\n")
                .find("without NODE_COORD_SECTION"),
            std::string::npos);
  EXPECT_NE(errorOf("TYPE: TSP\nDIMENSION: 20000\nEDGE_WEIGHT_TYPE: EXPLICIT\n")
                .find("without EDGE_WEIGHT_SECTION"),
            std::string::npos);
  EXPECT_LT(peakResidentKb() - peak_before_kb, 256 * 1024);
  // Distances beyond the int range: UB of TSPLIB's (int) rounding before.
  EXPECT_NE(errorOf("TYPE: TSP\nEDGE_WEIGHT_TYPE: EUC_2D\nDIMENSION: 2\nNODE_COORD_SECTION\n"
                    "1 1e200 0\n2 -1e200 0\n")
                .find("overflows"),
            std::string::npos);
  const TsplibInstance att = parseTsplib(
      "TYPE: TSP\nEDGE_WEIGHT_TYPE: ATT\nDIMENSION: 2\nNODE_COORD_SECTION\n1 1e15 0\n2 -1e15 0\n",
      "att.tsp");
  EXPECT_EQ(att.costs(0, 1), std::ceil(std::sqrt(4e30 / 10.0)));
}

}  // namespace
}  // namespace stem::route
