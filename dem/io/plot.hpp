#pragma once
// PNG plots through gnuplot (Debian gnuplot-nox). Where gnuplot is missing, plot() says so and
// returns false; callers still write their CSV files.
#include <string>
#include <vector>

namespace densa::io {

struct PlotSeries {
  std::string title;
  std::vector<double> x, y;
  std::string style = "lines lw 2";  // gnuplot 'with' clause
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  bool log_y = false;
  std::vector<PlotSeries> series;
};

bool gnuplot_available();
// Writes `png`; returns false (with a message on stderr) when gnuplot is missing or fails.
bool plot(const std::string& png, const PlotSpec& spec);

}  // namespace densa::io
