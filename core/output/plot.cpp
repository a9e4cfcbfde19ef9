#include "core/output/plot.hpp"

#include "core/output/csv_writer.hpp"
#include "core/output/gnuplot.hpp"
#include "core/output/mat_writer.hpp"

#include <matio.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace terminus {

namespace {

std::string checked_extension(const std::string& output_path) {
  const std::string ext = std::filesystem::path(output_path).extension().string();
  if (ext != ".png" && ext != ".svg") throw std::runtime_error("plot '" + output_path + "': the format is chosen by the extension, .png or .svg");
  return ext;
}

std::string terminal(const std::string& ext, const PlotOptions& o, int height, const std::string& output_path) {
  return std::string(ext == ".png" ? "set terminal pngcairo size " : "set terminal svg size ") + std::to_string(o.width) + "," +
         std::to_string(height) + " enhanced font 'Sans,9'\nset output " + gnuplot_quote(output_path) +
         "\nset datafile separator ','\nset grid\nset key outside right\nset xlabel 't'\n" +
         // Enhanced text for the tick labels' exponents only: every name is printed as it is written.
         (o.log_y ? "set logscale y\nset format y '10^{%L}'\n" : "");
}

// gnuplot writes the file itself: render to a temporary name, then rename (never half a file).
void render(std::string script, const std::string& output_path) {
  const std::string ext = std::filesystem::path(output_path).extension().string();
  const std::string temporary = output_path + ".tmp-plot" + ext;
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

std::string column(int k, bool log_y) { return log_y ? "(abs($" + std::to_string(k) + "))" : std::to_string(k); }

// A run's columns of `signal`: the CSV's own columns (1-based, "J_E" or "X(1,2)"), or for a MAT
// file a CSV of t and the signal's elements written to `scratch`, whose columns they are.
struct RunColumns {
  std::string data;  // the CSV gnuplot reads
  std::vector<std::pair<int, std::string>> columns;
};

RunColumns csv_columns(const std::string& path, const std::string& signal) {
  const std::vector<std::string> fields = read_csv_header(path);
  if (fields.empty() || fields[0] != "t") throw std::runtime_error("'" + path + "' is not a terminus CSV: its first column is not t");
  RunColumns r{path, {}};
  std::string logged;
  for (size_t k = 1; k < fields.size(); ++k) {
    const std::string name = fields[k].substr(0, fields[k].find('('));
    if (name == signal) r.columns.push_back({static_cast<int>(k + 1), fields[k]});
    if (logged.find(" " + name + ",") == std::string::npos) logged += " " + name + ",";
  }
  if (r.columns.empty())
    throw std::runtime_error("'" + path + "' logs no signal '" + signal + "'; it logs" + (logged.empty() ? " nothing" : logged.substr(0, logged.size() - 1)));
  return r;
}

RunColumns mat_columns(const std::string& path, const std::string& signal, const std::string& scratch) {
  mat_t* file = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (!file) throw std::runtime_error("'" + path + "' is not a MAT file that can be read");
  const std::string name = matlab_identifier(signal);
  matvar_t* t = Mat_VarRead(file, "t");
  matvar_t* v = Mat_VarRead(file, name.c_str());
  auto done = [&] {
    if (t) Mat_VarFree(t);
    if (v) Mat_VarFree(v);
    Mat_Close(file);
  };
  if (!t || t->class_type != MAT_C_DOUBLE || !v || v->class_type != MAT_C_DOUBLE || v->rank < 2 || v->dims[0] != t->dims[0] * t->dims[1]) {
    const bool has_t = t != nullptr;
    done();
    throw std::runtime_error("'" + path + "' " + (has_t ? "has no signal '" + name + "' of one row per t" : "is not a terminus MAT file: it has no t"));
  }
  const size_t samples = v->dims[0], elements = v->rank == 2 ? v->dims[1] : v->dims[1] * v->dims[2];
  const size_t rows = v->dims[1];
  const auto* times = static_cast<const double*>(t->data);
  const auto* values = static_cast<const double*>(v->data);
  RunColumns r{scratch, {}};
  std::ofstream out(scratch);
  out.precision(17);
  out << "t";
  for (size_t e = 0; e < elements; ++e) {
    std::string label = elements == 1 ? signal
                        : v->rank == 2 || v->dims[2] == 1 ? signal + "(" + std::to_string(e + 1) + ")"
                                                          : signal + "(" + std::to_string(e % rows + 1) + "," + std::to_string(e / rows + 1) + ")";
    out << "," << label;
    r.columns.push_back({static_cast<int>(e + 2), label});
  }
  out << "\n";
  for (size_t k = 0; k < samples; ++k) {
    out << times[k];
    for (size_t e = 0; e < elements; ++e) out << "," << values[k + samples * e];
    out << "\n";
  }
  done();
  if (!out) throw std::runtime_error("cannot write the plot's data to " + scratch);
  return r;
}

}  // namespace

void plot_runs(const std::vector<std::string>& runs, const std::string& signal, const std::string& output_path, const PlotOptions& o) {
  const std::string ext = checked_extension(output_path);
  if (runs.empty()) throw std::runtime_error("plot: no run to draw");
  std::vector<RunColumns> data;
  std::vector<std::string> scratch;
  auto clean = [&] {
    for (const auto& f : scratch) std::filesystem::remove(f);
  };
  try {
    for (size_t i = 0; i < runs.size(); ++i) {
      if (std::filesystem::path(runs[i]).extension() == ".mat") {
        scratch.push_back(output_path + ".run" + std::to_string(i) + ".csv");
        data.push_back(mat_columns(runs[i], signal, scratch.back()));
      } else {
        data.push_back(csv_columns(runs[i], signal));
      }
    }
    std::ostringstream g;
    g << terminal(ext, o, o.panel_height + 100 + (o.title.empty() ? 0 : 30), output_path);
    if (!o.title.empty()) g << "set title " << gnuplot_quote(o.title) << " noenhanced\n";
    g << "set ylabel " << gnuplot_quote(o.log_y ? "|" + signal + "|" : signal) << " noenhanced\nplot ";
    bool first = true;
    for (size_t i = 0; i < runs.size(); ++i)
      for (const auto& [k, label] : data[i].columns) {
        const std::string name = std::filesystem::path(runs[i]).filename().string();
        g << (first ? "" : ", ") << gnuplot_quote(data[i].data) << " using 1:" << column(k, o.log_y) << " with lines lw 1.5 title "
          << gnuplot_quote(data[i].columns.size() == 1 ? name : name + " " + label) << " noenhanced";
        first = false;
      }
    g << "\n";
    render(g.str(), output_path);
  } catch (...) {
    clean();
    throw;
  }
  clean();
}

void plot_csv(const std::string& csv_path, const std::string& output_path, const PlotOptions& o) {
  const std::string ext = checked_extension(output_path);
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
  g << terminal(ext, o, height, output_path) << "set multiplot layout " << signals.size() << ",1"
    << (o.title.empty() ? "" : " title " + gnuplot_quote(o.title) + " noenhanced") << "\n";
  for (const auto& signal : signals) {
    g << "set title " << gnuplot_quote(o.log_y ? "|" + signal + "|" : signal) << " noenhanced\nplot ";
    const auto& list = columns[signal];
    for (size_t k = 0; k < list.size(); ++k) {
      g << (k ? ", " : "") << (k ? "''" : gnuplot_quote(csv_path)) << " using 1:" << column(list[k].first, o.log_y)
        << " with lines lw 1.5 title " << gnuplot_quote(list[k].second) << " noenhanced";
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  render(g.str(), output_path);
}

}  // namespace terminus
