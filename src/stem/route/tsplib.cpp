#include "stem/route/tsplib.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>

#include "stem/core/error.h"

namespace stem::route {
namespace {

constexpr int kMaxDimension = 20000;  // dense matrix: 20000^2 doubles = 3.2 GB is the hard ceiling

std::string_view trim(std::string_view s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string_view::npos) return {};
  const auto end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

/// Line-by-line reader that hands out numeric tokens across lines.
class Reader {
 public:
  Reader(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  /// Next raw line; false at the end of the text.
  bool nextLine(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const auto end = text_.find('\n', pos_);
    const auto stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    pos_ = stop + 1;
    ++line_number_;
    return true;
  }

  /// Next number of a data section; throws at the end of the text or on a non-number.
  double nextNumber(std::string_view section) {
    while (true) {
      while (token_pos_ < current_.size() &&
             std::isspace(static_cast<unsigned char>(current_[token_pos_]))) {
        ++token_pos_;
      }
      if (token_pos_ < current_.size()) break;
      std::string_view line;
      if (!nextLine(line)) fail(source_, ": ", section, " ends early at the end of the file");
      current_ = std::string(line);
      token_pos_ = 0;
    }
    std::size_t end = token_pos_;
    while (end < current_.size() && !std::isspace(static_cast<unsigned char>(current_[end]))) ++end;
    const std::string token = current_.substr(token_pos_, end - token_pos_);
    token_pos_ = end;
    char* parsed_end = nullptr;
    errno = 0;
    const double value = std::strtod(token.c_str(), &parsed_end);
    if (parsed_end != token.c_str() + token.size() || token.empty() || errno == ERANGE ||
        !std::isfinite(value)) {
      fail(source_, ":", line_number_, ": ", section, ": '", token, "' is not a finite number");
    }
    return value;
  }

  /// True when the rest of the current data line holds only blanks.
  bool restOfLineEmpty() const {
    return trim(std::string_view(current_).substr(token_pos_)).empty();
  }
  void dropRestOfLine() { current_.clear(), token_pos_ = 0; }
  int lineNumber() const { return line_number_; }
  std::string_view source() const { return source_; }

 private:
  std::string_view text_;
  std::string_view source_;
  std::size_t pos_ = 0;
  int line_number_ = 0;
  std::string current_;
  std::size_t token_pos_ = 0;
};

// TSPLIB's (int) casts, done in double: equal within the int range, defined beyond it.
double nint(double x) { return std::trunc(x + 0.5); }

double geoRadians(double x) {
  constexpr double kPiTsplib = 3.141592;  // TSPLIB's GEO distance defines PI = 3.141592 (not M_PI)
  const double deg = std::trunc(x);
  const double min = x - deg;
  return kPiTsplib * (deg + 5.0 * min / 3.0) / 180.0;
}

}  // namespace

double tsplibEuc2d(double x1, double y1, double x2, double y2) {
  const double dx = x1 - x2, dy = y1 - y2;
  return nint(std::sqrt(dx * dx + dy * dy));
}

double tsplibAtt(double x1, double y1, double x2, double y2) {
  const double dx = x1 - x2, dy = y1 - y2;
  const double r = std::sqrt((dx * dx + dy * dy) / 10.0);
  const double t = nint(r);
  return t < r ? t + 1 : t;
}

double tsplibGeo(double x1, double y1, double x2, double y2) {
  constexpr double kRadius = 6378.388;
  const double lat1 = geoRadians(x1), lon1 = geoRadians(y1);
  const double lat2 = geoRadians(x2), lon2 = geoRadians(y2);
  const double q1 = std::cos(lon1 - lon2);
  const double q2 = std::cos(lat1 - lat2);
  const double q3 = std::cos(lat1 + lat2);
  const double arg = std::clamp(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3), -1.0, 1.0);
  return std::trunc(kRadius * std::acos(arg) + 1.0);
}

TsplibInstance parseTsplib(std::string_view text, std::string_view source) {
  TsplibInstance instance;
  Reader reader(text, source);
  std::optional<int> dimension;
  std::string weight_format;
  bool have_matrix = false;
  bool have_eof = false;
  std::vector<double> explicit_values;
  auto requireDimension = [&](std::string_view section) {
    if (!dimension) fail(source, ":", reader.lineNumber(), ": ", section, " before DIMENSION");
    return *dimension;
  };

  std::string_view raw;
  while (reader.nextLine(raw)) {
    const std::string_view line = trim(raw);
    if (line.empty()) continue;
    const auto colon = line.find(':');
    const std::string key = upper(trim(line.substr(0, colon)));
    const std::string value =
        colon == std::string_view::npos ? std::string() : std::string(trim(line.substr(colon + 1)));
    const int at = reader.lineNumber();
    if (key == "EOF") {
      have_eof = true;
      break;
    } else if (key == "NAME") {
      instance.name = value;
    } else if (key == "COMMENT") {
      instance.comment += (instance.comment.empty() ? "" : "\n") + value;
    } else if (key == "TYPE") {
      instance.type = upper(value);
      if (instance.type != "TSP" && instance.type != "ATSP") {
        fail(source, ":", at, ": TYPE = '", value, "': must be TSP or ATSP");
      }
    } else if (key == "DIMENSION") {
      // Sections already read were sized by the first DIMENSION.
      if (dimension) fail(source, ":", at, ": DIMENSION given twice");
      char* end = nullptr;
      const long d = std::strtol(value.c_str(), &end, 10);
      if (value.empty() || end != value.c_str() + value.size() || d < 1 || d > kMaxDimension) {
        fail(source, ":", at, ": DIMENSION = '", value, "': must be an integer in [1, ",
             kMaxDimension, "]");
      }
      dimension = static_cast<int>(d);
    } else if (key == "EDGE_WEIGHT_TYPE") {
      if (!instance.edge_weight_type.empty())
        fail(source, ":", at, ": EDGE_WEIGHT_TYPE given twice");
      instance.edge_weight_type = upper(value);
      const auto& t = instance.edge_weight_type;
      if (t != "EUC_2D" && t != "CEIL_2D" && t != "ATT" && t != "GEO" && t != "EXPLICIT") {
        fail(source, ":", at, ": EDGE_WEIGHT_TYPE = '", value,
             "': must be one of EUC_2D, CEIL_2D, ATT, GEO, EXPLICIT");
      }
    } else if (key == "EDGE_WEIGHT_FORMAT") {
      // A section already read was sized by the first format (a fuzzer finding: a second format
      // after the section made the matrix loop read past the values).
      if (!weight_format.empty()) fail(source, ":", at, ": EDGE_WEIGHT_FORMAT given twice");
      weight_format = upper(value);
      if (weight_format != "FULL_MATRIX" && weight_format != "UPPER_ROW" &&
          weight_format != "LOWER_ROW" && weight_format != "UPPER_DIAG_ROW" &&
          weight_format != "LOWER_DIAG_ROW" && weight_format != "FUNCTION") {
        fail(source, ":", at, ": EDGE_WEIGHT_FORMAT = '", value,
             "': must be one of FULL_MATRIX, UPPER_ROW, LOWER_ROW, UPPER_DIAG_ROW, LOWER_DIAG_ROW");
      }
    } else if (key == "DISPLAY_DATA_TYPE" || key == "NODE_COORD_TYPE" || key == "CAPACITY") {
      // Informational only.
    } else if (key == "NODE_COORD_SECTION") {
      const int n = requireDimension(key);
      instance.coordinates.resize(static_cast<std::size_t>(n));
      for (int k = 0; k < n; ++k) {
        const double index = reader.nextNumber(key);
        if (index != k + 1) {
          fail(source, ":", reader.lineNumber(), ": NODE_COORD_SECTION: node number ", index,
               ": expected ", k + 1, " (nodes must be listed in order)");
        }
        instance.coordinates[static_cast<std::size_t>(k)] = {reader.nextNumber(key),
                                                             reader.nextNumber(key)};
        if (!reader.restOfLineEmpty()) {
          fail(source, ":", reader.lineNumber(),
               ": NODE_COORD_SECTION: expected 'index x y' per line (2D coordinates only)");
        }
      }
    } else if (key == "DISPLAY_DATA_SECTION") {
      const int n = requireDimension(key);
      for (int k = 0; k < 3 * n; ++k) reader.nextNumber(key);
    } else if (key == "EDGE_WEIGHT_SECTION") {
      const int n = requireDimension(key);
      std::size_t count = 0;
      const auto nn = static_cast<std::size_t>(n);
      if (weight_format == "FULL_MATRIX")
        count = nn * nn;
      else if (weight_format == "UPPER_ROW" || weight_format == "LOWER_ROW")
        count = nn * (nn - 1) / 2;
      else if (weight_format == "UPPER_DIAG_ROW" || weight_format == "LOWER_DIAG_ROW")
        count = nn * (nn + 1) / 2;
      else
        fail(source, ":", at,
             ": EDGE_WEIGHT_SECTION needs an explicit EDGE_WEIGHT_FORMAT before it");
      // Grown as values are read, so a large DIMENSION alone allocates nothing.
      explicit_values.clear();
      explicit_values.reserve(std::min<std::size_t>(count, 1u << 16));
      for (std::size_t k = 0; k < count; ++k) explicit_values.push_back(reader.nextNumber(key));
      have_matrix = true;
    } else if (key == "NODE_WEIGHT_SECTION") {
      const int n = requireDimension(key);
      instance.weights.resize(static_cast<std::size_t>(n));
      for (int k = 0; k < n; ++k) {
        const double w = reader.nextNumber(key);
        if (w < 0.0) {
          fail(source, ":", reader.lineNumber(), ": NODE_WEIGHT_SECTION: weight of node ", k + 1,
               " = ", w, ": must be >= 0");
        }
        instance.weights[static_cast<std::size_t>(k)] = w;
      }
    } else {
      fail(source, ":", at, ": unknown keyword '", trim(line.substr(0, colon)), "'");
    }
  }
  (void)have_eof;  // EOF is optional, as in most TSPLIB readers.

  if (!dimension) fail(source, ": missing DIMENSION");
  if (instance.type.empty()) fail(source, ": missing TYPE (TSP or ATSP)");
  if (instance.edge_weight_type.empty()) fail(source, ": missing EDGE_WEIGHT_TYPE");
  const int n = *dimension;
  // Allocated only once the sections that fill it are known to be complete (a fuzzer finding:
  // DIMENSION 20000 without any section allocated 3.2 GB before failing).
  CostMatrix& c = instance.costs;
  if (instance.edge_weight_type == "EXPLICIT") {
    if (!have_matrix) fail(source, ": EDGE_WEIGHT_TYPE EXPLICIT without EDGE_WEIGHT_SECTION");
    if (instance.type == "ATSP" && weight_format != "FULL_MATRIX") {
      fail(source, ": TYPE ATSP needs EDGE_WEIGHT_FORMAT FULL_MATRIX, got ", weight_format);
    }
    std::size_t k = 0;
    const auto nn = static_cast<std::size_t>(n);
    const std::size_t expected = weight_format == "FULL_MATRIX" ? nn * nn
                                 : weight_format == "UPPER_ROW" || weight_format == "LOWER_ROW"
                                     ? nn * (nn - 1) / 2
                                     : nn * (nn + 1) / 2;
    if (explicit_values.size() != expected) {
      fail(source, ": EDGE_WEIGHT_SECTION has ", explicit_values.size(), " values, ", weight_format,
           " of DIMENSION ", n, " needs ", expected);
    }
    c = CostMatrix(n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const bool take = weight_format == "FULL_MATRIX" ||
                          (weight_format == "UPPER_ROW" && j > i) ||
                          (weight_format == "UPPER_DIAG_ROW" && j >= i) ||
                          (weight_format == "LOWER_ROW" && j < i) ||
                          (weight_format == "LOWER_DIAG_ROW" && j <= i);
        if (!take) continue;
        const double v = explicit_values[k++];
        if (v < 0.0 && i != j) {
          fail(source, ": EDGE_WEIGHT_SECTION: cost(", i + 1, ", ", j + 1, ") = ", v,
               ": must be >= 0");
        }
        c(i, j) = v;
        if (weight_format != "FULL_MATRIX") c(j, i) = v;
      }
    }
  } else {
    if (instance.coordinates.empty()) {
      fail(source, ": EDGE_WEIGHT_TYPE ", instance.edge_weight_type, " without NODE_COORD_SECTION");
    }
    c = CostMatrix(n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        if (i == j) continue;
        const auto& a = instance.coordinates[static_cast<std::size_t>(i)];
        const auto& b = instance.coordinates[static_cast<std::size_t>(j)];
        const auto& t = instance.edge_weight_type;
        double d = 0.0;
        if (t == "EUC_2D")
          d = tsplibEuc2d(a[0], a[1], b[0], b[1]);
        else if (t == "CEIL_2D")
          d = std::ceil(std::hypot(a[0] - b[0], a[1] - b[1]));
        else if (t == "ATT")
          d = tsplibAtt(a[0], a[1], b[0], b[1]);
        else
          d = tsplibGeo(a[0], a[1], b[0], b[1]);
        if (!std::isfinite(d)) {
          fail(source, ": NODE_COORD_SECTION: distance of nodes ", i + 1, " and ", j + 1,
               " overflows (coordinates too large)");
        }
        c(i, j) = d;
      }
    }
  }
  for (int i = 0; i < n; ++i) c(i, i) = 0.0;
  return instance;
}

TsplibInstance readTsplib(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) fail(path, ": cannot open TSPLIB file");
  std::ostringstream text;
  text << file.rdbuf();
  return parseTsplib(text.str(), path);
}

std::string formatRouteFile(std::string_view name, const CostMatrix& costs,
                            const std::vector<double>& weights) {
  const int n = costs.size();
  if (!weights.empty() && static_cast<int>(weights.size()) != n) {
    fail("formatRouteFile: ", weights.size(), " weights for ", n, " nodes: must be equal");
  }
  std::string out;
  char buffer[64];
  out += "NAME : " + std::string(name) + "\n";
  out += std::string("TYPE : ") + (costs.isSymmetric() ? "TSP" : "ATSP") + "\n";
  out += "DIMENSION : " + std::to_string(n) + "\n";
  out += "EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n";
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      std::snprintf(buffer, sizeof(buffer), "%s%.17g", j == 0 ? "" : " ", costs(i, j));
      out += buffer;
    }
    out += "\n";
  }
  if (!weights.empty()) {
    out += "NODE_WEIGHT_SECTION\n";
    for (int i = 0; i < n; ++i) {
      std::snprintf(buffer, sizeof(buffer), "%s%.17g", i == 0 ? "" : " ",
                    weights[static_cast<std::size_t>(i)]);
      out += buffer;
    }
    out += "\n";
  }
  out += "EOF\n";
  return out;
}

void writeRouteFile(const std::string& path, std::string_view name, const CostMatrix& costs,
                    const std::vector<double>& weights) {
  const std::string text = formatRouteFile(name, costs, weights);
  std::ofstream file(path, std::ios::binary);
  if (!file) fail(path, ": cannot open for writing");
  file << text;
  if (!file) fail(path, ": write failed");
}

}  // namespace stem::route
