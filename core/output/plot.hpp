// Plots of logged signals through gnuplot: one panel per signal against time, one line
// per element, legends with MATLAB-style indices.
#pragma once

#include <string>

namespace terminus {

struct PlotOptions {
  bool log_y = false;  // |value| on a logarithmic scale
  int width = 1000;    // pixels (PNG) or points (SVG)
  int panel_height = 260;
  std::string title;
};

// Plots a CSV written by write_csv (header t,"X(1,1)",...) into FILE.png or FILE.svg,
// chosen by the extension. Throws std::runtime_error naming the problem.
void plot_csv(const std::string& csv_path, const std::string& output_path, const PlotOptions& options = {});

}  // namespace terminus
