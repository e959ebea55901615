#pragma once
// TSPLIB reader (TYPE TSP / ATSP; EDGE_WEIGHT_TYPE EUC_2D, CEIL_2D, ATT, GEO, EXPLICIT with
// EDGE_WEIGHT_FORMAT FULL_MATRIX, UPPER_ROW, LOWER_ROW, UPPER_DIAG_ROW, LOWER_DIAG_ROW) and the
// stem route file, which is TSPLIB with two relaxations:
//
//   NAME : planner_iteration_12
//   TYPE : ATSP                      (or TSP when the matrix is symmetric)
//   DIMENSION : 4                    (node 1 of the file = node 0 = the start)
//   EDGE_WEIGHT_TYPE : EXPLICIT
//   EDGE_WEIGHT_FORMAT : FULL_MATRIX
//   EDGE_WEIGHT_SECTION              (real-valued entries allowed, e.g. travel times in seconds)
//   0 1.5 2.25 3
//   ...
//   NODE_WEIGHT_SECTION              (stem extension: DIMENSION weights >= 0, the first ignored)
//   0 4.5 1 0.25
//   EOF
//
// Distances of coordinate types follow the TSPLIB definitions (integers); the diagonal is set to 0.
// Node k of the file (1-based) is node k - 1 of the returned matrix.

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "stem/route/cost_matrix.h"

namespace stem::route {

struct TsplibInstance {
  std::string name;
  std::string type;  ///< "TSP" or "ATSP"
  std::string comment;
  std::string edge_weight_type;  ///< e.g. "EUC_2D", "EXPLICIT"
  CostMatrix costs;              ///< DIMENSION x DIMENSION, row = from
  /// NODE_WEIGHT_SECTION when present (size DIMENSION), else empty.
  std::vector<double> weights;
  /// NODE_COORD_SECTION when present (x, y per node), else empty.
  std::vector<std::array<double, 2>> coordinates;
};

/// Reads a file; throws stem::Error naming the file, the line and the problem.
TsplibInstance readTsplib(const std::string& path);
/// Parses TSPLIB text; `source` names it in error messages.
TsplibInstance parseTsplib(std::string_view text, std::string_view source);

/// The stem route file text of a matrix and optional weights (EXPLICIT FULL_MATRIX, %.17g values,
/// NODE_WEIGHT_SECTION when weights is not empty). parseTsplib reads it back exactly.
std::string formatRouteFile(std::string_view name, const CostMatrix& costs,
                            const std::vector<double>& weights);
/// Writes formatRouteFile to `path`; throws stem::Error when the file cannot be written.
void writeRouteFile(const std::string& path, std::string_view name, const CostMatrix& costs,
                    const std::vector<double>& weights);

/// TSPLIB distance functions (exposed for tests).
double tsplibEuc2d(double x1, double y1, double x2, double y2);
double tsplibAtt(double x1, double y1, double x2, double y2);
/// x = latitude, y = longitude in TSPLIB's DDD.MM format.
double tsplibGeo(double x1, double y1, double x2, double y2);

}  // namespace stem::route
