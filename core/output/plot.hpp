// Plots of logged signals through gnuplot: one panel per signal against time, one line
// per element, legends with MATLAB-style indices.
#pragma once

#include <string>
#include <vector>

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

// The field's figure: one panel with `signal` from each of several runs, each a CSV (as run
// --out writes it) or a MAT file (its variable of that name, made a MATLAB identifier), one
// line per run and element, the legend naming the file. Throws std::runtime_error naming a
// file that is not a terminus output or does not log the signal.
void plot_runs(const std::vector<std::string>& runs, const std::string& signal, const std::string& output_path,
               const PlotOptions& options = {});

}  // namespace terminus
