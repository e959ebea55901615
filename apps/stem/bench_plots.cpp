#include "bench_plots.h"

#include <plplot/plstream.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <memory>

#include "stem/core/error.h"

namespace stem::app::bench {

namespace {

enum Colour : int {
  kBackground = 0,
  kInk = 1,
  kUnknown = 2,
  kFree = 3,
  kObstacle = 4,
  kStart = 5,
  kTarget = 6,
  kGrid = 7,
  kMethodFirst = 8,
};

/// Okabe-Ito colours (colour-blind safe); the built-in methods keep a fixed colour in every plot.
std::array<int, 3> methodColour(const std::string& method, std::size_t index) {
  if (method == "stem") return {213, 94, 0};
  if (method == "fuel-original") return {0, 114, 178};
  if (method == "fuel-complete") return {86, 180, 233};
  if (method == "greedy") return {0, 158, 115};
  if (method == "tsp") return {230, 159, 0};
  static const std::array<std::array<int, 3>, 4> others{
      {{204, 121, 167}, {0, 0, 0}, {240, 228, 66}, {120, 120, 120}}};
  return others[index % others.size()];
}

std::unique_ptr<plstream> openPlot(const std::string& path, int width_px, int height_px, int nx,
                                   int ny, const std::vector<PlotScene>& scenes) {
  {
    std::ofstream probe(path, std::ios::binary);
    if (!probe) fail(path, ": cannot write the plot");
  }
  auto pls = std::make_unique<plstream>();
  pls->sdev("pngcairo");
  pls->sfnam(path.c_str());
  pls->spage(0, 0, width_px, height_px, 0, 0);
  pls->scolbg(255, 255, 255);
  pls->ssub(std::max(1, nx), std::max(1, ny));
  pls->init();
  pls->scol0(kInk, 30, 30, 30);
  pls->scol0(kUnknown, 228, 228, 228);
  pls->scol0(kFree, 255, 255, 255);
  pls->scol0(kObstacle, 70, 70, 80);
  pls->scol0(kStart, 20, 120, 20);
  pls->scol0(kTarget, 200, 0, 160);
  pls->scol0(kGrid, 200, 200, 200);
  std::size_t k = 0;
  if (!scenes.empty()) {
    for (const auto& m : scenes.front().methods) {
      const auto c = methodColour(m.method, k);
      pls->scol0(kMethodFirst + static_cast<int>(k), c[0], c[1], c[2]);
      ++k;
    }
  }
  // PLplot scales characters with the subpage layout; keep them readable for wide layouts.
  pls->schr(0, 0.85 * std::min(1.0, 2.0 * std::min(std::max(1, nx), std::max(1, ny)) /
                                        std::max({2, nx, ny})));
  return pls;
}

void rectangle(plstream& pls, double x0, double y0, double x1, double y1) {
  const PLFLT x[4] = {x0, x1, x1, x0};
  const PLFLT y[4] = {y0, y0, y1, y1};
  pls.fill(4, x, y);
}

/// A key in the upper left of the current window: a line sample and the method name per row.
void legend(plstream& pls, const PlotScene& scene, double x0, double x1, double y0, double y1) {
  const double dx = x1 - x0, dy = y1 - y0;
  for (std::size_t k = 0; k < scene.methods.size(); ++k) {
    const double y = y1 - dy * (0.06 + 0.065 * k);
    const PLFLT lx[2] = {x0 + 0.03 * dx, x0 + 0.11 * dx}, ly[2] = {y, y};
    pls.col0(kMethodFirst + static_cast<int>(k));
    pls.width(3.0);
    pls.line(2, lx, ly);
    pls.width(1.0);
    pls.col0(kInk);
    pls.ptex(x0 + 0.13 * dx, y, 1.0, 0.0, 0.0, scene.methods[k].method.c_str());
  }
}

void drawTopdown(plstream& pls, const TopdownData& d, const std::string& title) {
  pls.col0(kInk);
  pls.env(d.x_min, d.x_max, d.y_min, d.y_max, 1, 0);
  const double span_x = d.x_max - d.x_min, span_y = d.y_max - d.y_min;
  if (d.nx > 0 && d.ny > 0 && d.cells.size() == static_cast<std::size_t>(d.nx) * d.ny) {
    const double cx = span_x / d.nx, cy = span_y / d.ny;
    pls.col0(kUnknown);
    rectangle(pls, d.x_min, d.y_min, d.x_max, d.y_max);
    for (int y = 0; y < d.ny; ++y) {
      int x = 0;
      while (x < d.nx) {
        const unsigned char state = d.cells[static_cast<std::size_t>(y) * d.nx + x];
        int end = x + 1;
        while (end < d.nx && d.cells[static_cast<std::size_t>(y) * d.nx + end] == state) ++end;
        if (state != 0) {
          pls.col0(state == 2 ? kObstacle : kFree);
          rectangle(pls, d.x_min + x * cx, d.y_min + y * cy, d.x_min + end * cx,
                    d.y_min + (y + 1) * cy);
        }
        x = end;
      }
    }
  }
  if (d.trajectory.size() >= 2) {
    const double t0 = d.trajectory.front().t, t1 = std::max(t0 + 1e-9, d.trajectory.back().t);
    pls.width(2.0);
    for (std::size_t i = 1; i < d.trajectory.size(); ++i) {
      const auto& a = d.trajectory[i - 1];
      const auto& b = d.trajectory[i];
      pls.col1((a.t - t0) / (t1 - t0));
      const PLFLT x[2] = {a.x, b.x}, y[2] = {a.y, b.y};
      pls.line(2, x, y);
    }
    pls.width(1.0);
  }
  pls.ssym(0, 1.4);
  pls.col0(kStart);
  {
    const PLFLT x = d.start.x, y = d.start.y;
    pls.poin(1, &x, &y, 16);
  }
  pls.col0(kTarget);
  pls.ssym(0, 2.2);
  for (const auto& t : d.targets) {
    const PLFLT x = t.x, y = t.y;
    pls.poin(1, &x, &y, 18);
  }
  pls.ssym(0, 1.0);
  pls.col0(kInk);
  pls.box("bcnst", 0, 0, "bcnstv", 0, 0);
  pls.lab("x [m]", "y [m]", title.c_str());
}

}  // namespace

void writeTrajectoriesPng(const std::vector<PlotScene>& scenes, const std::string& path) {
  const int cols = scenes.empty() ? 1 : static_cast<int>(scenes.front().methods.size());
  const int rows = std::max<int>(1, static_cast<int>(scenes.size()));
  auto pls =
      openPlot(path, std::min(3600, 520 * cols), std::min(3600, 520 * rows), cols, rows, scenes);
  const PLFLT stops[3] = {0.0, 0.5, 1.0};
  const PLFLT red[3] = {0.45, 0.1, 0.45}, green[3] = {0.75, 0.25, 0.0}, blue[3] = {1.0, 0.75, 0.5};
  pls->scmap1l(true, 3, stops, red, green, blue, nullptr);
  for (const auto& scene : scenes) {
    for (const auto& m : scene.methods) {
      const std::string name = scene.scene + " / " + m.method;
      if (m.topdown) {
        std::string title = name + ": " + (m.topdown->target_found ? "found" : "not found");
        drawTopdown(*pls, *m.topdown, title);
      } else {
        pls->col0(kInk);
        pls->env(0, 1, 0, 1, 0, -2);
        pls->ptex(0.5, 0.5, 1, 0, 0.5, (name + ": trial 0 not run").c_str());
      }
    }
  }
}

void writeTimeToTargetPng(const std::vector<PlotScene>& scenes, const std::string& path) {
  const int n = std::max<int>(1, static_cast<int>(scenes.size()));
  auto pls = openPlot(path, std::min(3600, 700 * n), 520, n, 1, scenes);
  for (const auto& scene : scenes) {
    const double t_max = scene.time_limit_s;
    pls->col0(kInk);
    pls->env(0, t_max, 0, 105, 0, 0);
    pls->col0(kGrid);
    pls->box("g", 0, 0, "g", 0, 0);
    for (std::size_t k = 0; k < scene.methods.size(); ++k) {
      const auto& m = scene.methods[k];
      if (m.episodes == 0) continue;
      std::vector<double> t = m.time_to_target_s;
      std::sort(t.begin(), t.end());
      std::vector<PLFLT> x{0.0}, y{0.0};
      for (std::size_t i = 0; i < t.size(); ++i) {
        x.push_back(t[i]);
        y.push_back(y.back());
        x.push_back(t[i]);
        y.push_back(100.0 * static_cast<double>(i + 1) / m.episodes);
      }
      x.push_back(t_max);
      y.push_back(y.back());
      pls->col0(kMethodFirst + static_cast<int>(k));
      pls->width(2.5);
      pls->line(static_cast<PLINT>(x.size()), x.data(), y.data());
      pls->width(1.0);
    }
    pls->col0(kInk);
    pls->box("bcnst", 0, 0, "bcnstv", 0, 0);
    pls->lab("time t [s]", "target found by t [% of trials]",
             (scene.scene + ": time to target").c_str());
    legend(*pls, scene, 0, t_max, 0, 105);
  }
}

void writeExploredVolumePng(const std::vector<PlotScene>& scenes, const std::string& path) {
  const int n = std::max<int>(1, static_cast<int>(scenes.size()));
  auto pls = openPlot(path, std::min(3600, 700 * n), 520, n, 1, scenes);
  for (const auto& scene : scenes) {
    const double t_max = scene.time_limit_s;
    // Mean over episodes on a 1 s grid; an episode that ended keeps its last value.
    const int steps = static_cast<int>(std::ceil(t_max)) + 1;
    std::vector<std::vector<PLFLT>> means;
    double v_max = 1.0;
    for (const auto& m : scene.methods) {
      std::vector<PLFLT> sum(steps, 0.0);
      for (const auto& series : m.explored_m3) {
        std::size_t j = 0;
        double value = 0.0;
        for (int s = 0; s < steps; ++s) {
          while (j < series.size() && series[j].first <= s + 1e-9) value = series[j++].second;
          sum[s] += value;
        }
      }
      if (!m.explored_m3.empty()) {
        for (auto& v : sum) v /= static_cast<double>(m.explored_m3.size());
      }
      for (const double v : sum) v_max = std::max(v_max, v);
      means.push_back(std::move(sum));
    }
    pls->col0(kInk);
    pls->env(0, t_max, 0, 1.08 * v_max, 0, 0);
    pls->col0(kGrid);
    pls->box("g", 0, 0, "g", 0, 0);
    std::vector<PLFLT> x(steps);
    for (int s = 0; s < steps; ++s) x[s] = s;
    for (std::size_t k = 0; k < scene.methods.size(); ++k) {
      if (scene.methods[k].explored_m3.empty()) continue;
      pls->col0(kMethodFirst + static_cast<int>(k));
      pls->width(2.5);
      pls->line(steps, x.data(), means[k].data());
      pls->width(1.0);
    }
    pls->col0(kInk);
    pls->box("bcnst", 0, 0, "bcnstv", 0, 0);
    pls->lab("time t [s]", "known volume [m#u3#d] (mean over trials)",
             (scene.scene + ": explored volume").c_str());
    legend(*pls, scene, 0, t_max, 0, 1.08 * v_max);
  }
}

}  // namespace stem::app::bench
