#include "topdown_plot.h"

#include <plplot/plstream.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "stem/core/error.h"

namespace stem::app {

namespace {

// cmap0 slots used by the plot.
enum Colour : int {
  kBackground = 0,
  kInk = 1,
  kUnknown = 2,
  kFree = 3,
  kObstacle = 4,
  kFrontier = 5,
  kStart = 6,
  kTarget = 7,
  kPriorityFirst = 8,  // 8 ... 8 + p_max - 1
};

/// Yellow -> orange -> red -> dark red: a sequential map that survives grey-scale printing.
std::array<int, 3> priorityColour(double f) {
  const std::array<std::array<double, 3>, 4> stops{
      {{255, 220, 60}, {250, 140, 30}, {215, 40, 30}, {110, 0, 40}}};
  f = std::clamp(f, 0.0, 1.0) * 3.0;
  const int i = std::min(2, static_cast<int>(f));
  const double w = f - i;
  std::array<int, 3> out{};
  for (int c = 0; c < 3; ++c)
    out[c] = static_cast<int>(std::lround(stops[i][c] * (1 - w) + stops[i + 1][c] * w));
  return out;
}

void rectangle(plstream& pls, double x0, double y0, double x1, double y1) {
  const PLFLT x[4] = {x0, x1, x1, x0};
  const PLFLT y[4] = {y0, y0, y1, y1};
  pls.fill(4, x, y);
}

}  // namespace

void writeTopdownPng(const TopdownData& data, const std::string& path, int width_px) {
  {
    std::ofstream probe(path, std::ios::binary);
    if (!probe) fail(path, ": cannot write the top-down plot");
  }
  const double span_x = std::max(1e-3, data.x_max - data.x_min);
  const double span_y = std::max(1e-3, data.y_max - data.y_min);
  const int height_px =
      std::clamp(static_cast<int>(0.87 * width_px * span_y / span_x / 0.72), 450, 2400);

  auto pls = std::make_unique<plstream>();
  pls->sdev("pngcairo");
  pls->sfnam(path.c_str());
  pls->spage(0, 0, width_px, height_px, 0, 0);
  pls->scolbg(255, 255, 255);
  pls->init();
  pls->scol0(kInk, 30, 30, 30);
  pls->scol0(kUnknown, 228, 228, 228);
  pls->scol0(kFree, 255, 255, 255);
  pls->scol0(kObstacle, 70, 70, 80);
  pls->scol0(kFrontier, 0, 160, 160);
  pls->scol0(kStart, 20, 120, 20);
  pls->scol0(kTarget, 200, 0, 160);
  const int p_max = std::max(1, std::min(data.p_max, 7));
  for (int p = 1; p <= p_max; ++p) {
    const auto c = priorityColour(p_max == 1 ? 1.0 : (p - 1.0) / (p_max - 1.0));
    pls->scol0(kPriorityFirst + p - 1, c[0], c[1], c[2]);
  }
  // Trajectory colour map (cmap1): light blue at the start -> dark blue -> purple at the end.
  const PLFLT stops[3] = {0.0, 0.5, 1.0};
  const PLFLT red[3] = {0.45, 0.1, 0.45}, green[3] = {0.75, 0.25, 0.0}, blue[3] = {1.0, 0.75, 0.5};
  pls->scmap1l(true, 3, stops, red, green, blue, nullptr);

  pls->col0(kInk);
  pls->schr(0, 0.9);
  pls->adv(0);
  pls->vpor(0.12, 0.97, 0.22, 0.92);
  pls->wind(data.x_min, data.x_max, data.y_min, data.y_max);
  // Map cells, merged into horizontal runs of equal state.
  if (data.nx > 0 && data.ny > 0 &&
      data.cells.size() == static_cast<std::size_t>(data.nx) * data.ny) {
    const double dx = span_x / data.nx, dy = span_y / data.ny;
    pls->col0(kUnknown);
    rectangle(*pls, data.x_min, data.y_min, data.x_max, data.y_max);
    for (int y = 0; y < data.ny; ++y) {
      int x = 0;
      while (x < data.nx) {
        const unsigned char state = data.cells[static_cast<std::size_t>(y) * data.nx + x];
        int end = x + 1;
        while (end < data.nx && data.cells[static_cast<std::size_t>(y) * data.nx + end] == state)
          ++end;
        if (state != 0) {
          pls->col0(state == 2 ? kObstacle : kFree);
          rectangle(*pls, data.x_min + x * dx, data.y_min + y * dy, data.x_min + end * dx,
                    data.y_min + (y + 1) * dy);
        }
        x = end;
      }
    }
  }
  // Frontier cells.
  if (!data.frontiers.empty()) {
    std::vector<PLFLT> x, y;
    for (const auto& f : data.frontiers) {
      x.push_back(f.x);
      y.push_back(f.y);
    }
    pls->col0(kFrontier);
    pls->ssym(0, 0.45);
    pls->poin(static_cast<PLINT>(x.size()), x.data(), y.data(), 17);
  }
  // Semantic observations, low priorities first so the high ones stay on top.
  std::vector<TopdownData::PriorityPoint> sorted = data.priorities;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.priority < b.priority; });
  pls->ssym(0, 0.7);
  for (const auto& point : sorted) {
    const int p = std::clamp(point.priority, 1, p_max);
    pls->col0(kPriorityFirst + p - 1);
    const PLFLT x = point.x, y = point.y;
    pls->poin(1, &x, &y, 17);
  }
  // Trajectory coloured by time.
  if (data.trajectory.size() >= 2) {
    const double t0 = data.trajectory.front().t, t1 = std::max(t0 + 1e-9, data.trajectory.back().t);
    pls->width(2.5);
    for (std::size_t i = 1; i < data.trajectory.size(); ++i) {
      const auto& a = data.trajectory[i - 1];
      const auto& b = data.trajectory[i];
      pls->col1((a.t - t0) / (t1 - t0));
      const PLFLT x[2] = {a.x, b.x}, y[2] = {a.y, b.y};
      pls->line(2, x, y);
    }
    pls->width(1.0);
  }
  // Start (square) and targets (star).
  pls->ssym(0, 1.6);
  pls->col0(kStart);
  {
    const PLFLT x = data.start.x, y = data.start.y;
    pls->poin(1, &x, &y, 16);
  }
  pls->col0(kTarget);
  pls->ssym(0, 2.6);
  for (const auto& target : data.targets) {
    const PLFLT x = target.x, y = target.y;
    pls->poin(1, &x, &y, 18);
  }
  pls->ssym(0, 1.0);
  pls->col0(kInk);
  pls->box("bcnst", 0, 0, "bcnstv", 0, 0);
  pls->lab("x [m]", "y [m]", data.title.c_str());
  // In-figure key.
  pls->schr(0, 0.75);
  pls->mtex("b", 5.6, 0.0, 0.0,
            "map: grey = unknown, white = free, dark = obstacle;  teal dots = frontier cells");
  pls->mtex("b", 7.0, 0.0, 0.0, "semantic observations: yellow = low ... dark red = high priority");
  pls->mtex(
      "b", 8.4, 0.0, 0.0,
      (std::string("path: light blue (start) -> purple (end);  square = start;  star = target (") +
       (data.target_found ? "found" : "not found") + ")")
          .c_str());
  pls.reset();  // closes and flushes the PNG
  if (!std::filesystem::exists(path) || std::filesystem::file_size(path) == 0) {
    fail(path, ": PLplot produced no image");
  }
}

}  // namespace stem::app
