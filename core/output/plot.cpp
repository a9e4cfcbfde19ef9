#include "core/output/plot.hpp"

#include "core/output/csv_writer.hpp"
#include "core/output/gnuplot.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace terminus {

void plot_csv(const std::string& csv_path, const std::string& output_path, const PlotOptions& o) {
  const std::string ext = std::filesystem::path(output_path).extension().string();
  if (ext != ".png" && ext != ".svg") throw std::runtime_error("plot '" + output_path + "': the format is chosen by the extension, .png or .svg");
  const std::vector<std::string> fields = read_csv_header(csv_path);
  if (fields.empty() || fields[0] != "t") throw std::runtime_error("'" + csv_path + "' is not a terminus CSV: its first column is not t");
  // Group columns by signal: "X(1,2)" belongs to X.
  std::vector<std::string> signals;
  std::map<std::string, std::vector<std::pair<int, std::string>>> columns;
  for (size_t k = 1; k < fields.size(); ++k) {
    const std::string signal = fields[k].substr(0, fields[k].find('('));
    if (!columns.count(signal)) signals.push_back(signal);
    columns[signal].push_back({static_cast<int>(k + 1), fields[k]});
  }
  if (signals.empty()) throw std::runtime_error("'" + csv_path + "' logs no signal to plot");
  const int height = o.panel_height * static_cast<int>(signals.size()) + (o.title.empty() ? 0 : 30);
  std::ostringstream g;
  g << (ext == ".png" ? "set terminal pngcairo size " : "set terminal svg size ") << o.width << "," << height << " enhanced font 'Sans,9'\n"
    << "set output " << gnuplot_quote(output_path) << "\nset datafile separator ','\nset grid\nset key outside right\n"
    << "set xlabel 't'\nset multiplot layout " << signals.size() << ",1" << (o.title.empty() ? "" : " title " + gnuplot_quote(o.title) + " noenhanced")
    << "\n";
  // Enhanced text for the tick labels' exponents only: every name is printed as it is written.
  if (o.log_y) g << "set logscale y\nset format y '10^{%L}'\n";
  for (const auto& signal : signals) {
    g << "set title " << gnuplot_quote(o.log_y ? "|" + signal + "|" : signal) << " noenhanced\nplot ";
    const auto& list = columns[signal];
    for (size_t k = 0; k < list.size(); ++k) {
      g << (k ? ", " : "") << (k ? "''" : gnuplot_quote(csv_path)) << " using 1:" << (o.log_y ? "(abs($" + std::to_string(list[k].first) + "))" : std::to_string(list[k].first))
        << " with lines lw 1.5 title " << gnuplot_quote(list[k].second) << " noenhanced";
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  // gnuplot writes the file itself: render to a temporary name, then rename (never half a file).
  const std::string temporary = output_path + ".tmp-plot" + ext;
  std::string script = g.str();
  const std::string quoted_out = gnuplot_quote(output_path);
  script.replace(script.find(quoted_out), quoted_out.size(), gnuplot_quote(temporary));
  try {
    run_gnuplot(script);
  } catch (...) {
    std::filesystem::remove(temporary);
    throw;
  }
  std::filesystem::rename(temporary, output_path);
}

}  // namespace terminus
