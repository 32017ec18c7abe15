#pragma once
/// \file
/// PNG figures drawn with gnuplot (through gnuplot-iostream) in the layout of the
/// dissertation's figures: stacked time-series panels, and x-y trajectories.

#include <array>
#include <filesystem>
#include <tuple>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tfc/io/gnuplot_process.hpp"
#include "tfc/sim/recorder.hpp"

namespace tfc::io {

inline std::string quoted(const std::string& text) { return gnuplot_string(text); }

struct Curve {
  std::string column, title;
};
struct Panel {
  std::string ylabel;
  std::vector<Curve> curves;
};

/// Stacked panels sharing the time axis; the file is complete when this returns.
inline void plot_panels(const sim::Recorder& table, const std::vector<Panel>& panels, const std::string& title,
                        const std::filesystem::path& png) {
  const auto t = table.column("t");
  GnuplotProcess plot(png);
  auto& gp = plot.script();
  gp << "size 1000," << 260 * panels.size() + 60 << " font 'Sans,10'\n";
  plot.set_output();
  gp << "set multiplot layout " << panels.size() << ",1 title " << quoted(title) << "\n"
     << "set grid\nset key outside right\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    gp << "set ylabel " << quoted(panels[p].ylabel) << "\n";
    gp << (p + 1 == panels.size() ? "set xlabel 'time [s]'\n" : "unset xlabel\n");
    gp << "plot ";
    for (std::size_t c = 0; c < panels[p].curves.size(); ++c)
      gp << (c ? ", " : "") << "'-' with lines lw 1.5 title " << quoted(panels[p].curves[c].title);
    gp << "\n";
    for (const auto& curve : panels[p].curves) {
      const auto y = table.column(curve.column);
      std::vector<std::pair<double, double>> points;
      points.reserve(t.size());
      for (std::size_t i = 0; i < t.size(); ++i) points.emplace_back(t[i], y[i]);
      gp.send1d(points);
    }
  }
  gp << "unset multiplot\n";
  plot.finish();
}

/// A titled polyline drawn over trajectories (a safe area, an obstacle); no title: none in
/// the key.
struct Outline {
  std::string title;
  std::vector<std::pair<double, double>> points;
  bool dashed = false;
};

/// x-y trajectories (one per (x column, y column) pair) with optional marked points and
/// outlines (titled polylines: a safe area, obstacles); equal axes by default (a map), or
/// not (a side view); the whole of them, or a window [x0, x1, y0, y1].
inline void plot_trajectories(const sim::Recorder& table,
                              const std::vector<std::pair<std::string, std::string>>& xy,
                              const std::vector<std::string>& titles,
                              const std::vector<std::pair<double, double>>& marks, const std::string& title,
                              const std::filesystem::path& png, const std::string& xlabel = "x [m]",
                              const std::string& ylabel = "y [m]", bool equal_axes = true,
                              const std::vector<Outline>& outlines = {},
                              const std::optional<std::array<double, 4>>& window = std::nullopt) {
  if (titles.size() != xy.size())
    throw InputError(ErrorCode::dimension_mismatch,
                     detail::concat("plot: ", xy.size(), " trajectories but ", titles.size(), " titles"));
  GnuplotProcess plot(png);
  auto& gp = plot.script();
  gp << "size 900," << (equal_axes ? 800 : 500) << " font 'Sans,10'\n";
  plot.set_output();
  gp << "set title " << quoted(title) << "\nset grid\n" << (equal_axes ? "set size ratio -1\n" : "")
     << "set xlabel " << quoted(xlabel) << "\nset ylabel " << quoted(ylabel) << "\n";
  if (window)
    gp << "set xrange [" << (*window)[0] << ":" << (*window)[1] << "]\nset yrange [" << (*window)[2] << ":"
       << (*window)[3] << "]\n";
  gp << "plot ";
  for (std::size_t k = 0; k < xy.size(); ++k) gp << (k ? ", " : "") << "'-' with lines lw 1.5 title " << quoted(titles[k]);
  if (!marks.empty()) gp << ", '-' with points pt 7 ps 1.5 title 'waypoints'";
  for (const auto& o : outlines)
    gp << ", '-' with lines lw 2 " << (o.dashed ? "dt 2 " : "") << "lc rgb 'black' "
       << (o.title.empty() ? "notitle" : "title " + quoted(o.title));
  gp << "\n";
  for (const auto& [xc, yc] : xy) {
    const auto x = table.column(xc), y = table.column(yc);
    std::vector<std::pair<double, double>> points;
    for (std::size_t i = 0; i < x.size(); ++i) points.emplace_back(x[i], y[i]);
    gp.send1d(points);
  }
  if (!marks.empty()) gp.send1d(marks);
  for (const auto& o : outlines) gp.send1d(o.points);
  plot.finish();
}

/// Trajectories in space (one per (x, y, z) column triple), drawn by splot with the
/// waypoints marked.
inline void plot_trajectories_3d(const sim::Recorder& table, const std::vector<std::array<std::string, 3>>& xyz,
                                 const std::vector<std::string>& titles,
                                 const std::vector<std::array<double, 3>>& marks, const std::string& title,
                                 const std::filesystem::path& png) {
  if (titles.size() != xyz.size())
    throw InputError(ErrorCode::dimension_mismatch,
                     detail::concat("plot: ", xyz.size(), " trajectories but ", titles.size(), " titles"));
  GnuplotProcess plot(png);
  auto& gp = plot.script();
  gp << "size 1000,800 font 'Sans,10'\n";
  plot.set_output();
  gp << "set title " << quoted(title) << "\nset grid\nset view 60, 30\nset ticslevel 0\n"
     << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset zlabel 'altitude [m]' rotate\nsplot ";
  for (std::size_t k = 0; k < xyz.size(); ++k) gp << (k ? ", " : "") << "'-' with lines lw 1.5 title " << quoted(titles[k]);
  if (!marks.empty()) gp << ", '-' with points pt 7 ps 1.5 title 'waypoints'";
  gp << "\n";
  for (const auto& c : xyz) {
    const auto x = table.column(c[0]), y = table.column(c[1]), z = table.column(c[2]);
    std::vector<std::tuple<double, double, double>> points;
    for (std::size_t i = 0; i < x.size(); ++i) points.emplace_back(x[i], y[i], z[i]);
    gp.send1d(points);
  }
  if (!marks.empty()) {
    std::vector<std::tuple<double, double, double>> points;
    for (const auto& m : marks) points.emplace_back(m[0], m[1], m[2]);
    gp.send1d(points);
  }
  plot.finish();
}

/// One y-series per title over the same x values (a parameter sweep), as points joined by
/// lines; vertical marks (x, title) as dashed lines; a logarithmic y axis if `log_y`.
inline void plot_series(const std::vector<double>& x, const std::vector<std::pair<std::string, std::vector<double>>>& series,
                        const std::vector<std::pair<double, std::string>>& marks, const std::string& xlabel,
                        const std::string& ylabel, bool log_y, const std::string& title, const std::filesystem::path& png) {
  GnuplotProcess plot(png);
  auto& gp = plot.script();
  gp << "size 900,500 font 'Sans,10'\n";
  plot.set_output();
  gp << "set title " << quoted(title) << "\nset grid\nset key outside right\n" << (log_y ? "set logscale y\n" : "")
     << "set xlabel " << quoted(xlabel) << "\nset ylabel " << quoted(ylabel) << "\n";
  for (const auto& [at, name] : marks)
    gp << "set arrow from " << at << ", graph 0 to " << at << ", graph 1 nohead dt 2 lw 1.5\n"
       << "set label " << quoted(name) << " at " << at << ", graph 0.95 offset 0.5,0\n";
  gp << "plot ";
  for (std::size_t k = 0; k < series.size(); ++k)
    gp << (k ? ", " : "") << "'-' with linespoints pt 7 lw 1.5 title " << quoted(series[k].first);
  gp << "\n";
  for (const auto& [name, y] : series) {
    std::vector<std::pair<double, double>> points;
    for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) points.emplace_back(x[i], y[i]);
    gp.send1d(points);
  }
  plot.finish();
}

}  // namespace tfc::io
