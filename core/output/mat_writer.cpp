#include "core/output/mat_writer.hpp"

#include <matio.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <unistd.h>
#include <vector>

namespace terminus {

std::string matlab_identifier(const std::string& name) {
  std::string out;
  for (char c : name) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_';
    if (ok) out += c;
    else if (!out.empty() && out.back() != '_') out += '_';
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  if (out.empty() || !std::isalpha(static_cast<unsigned char>(out[0]))) out = "x_" + out;
  return out.substr(0, 63);
}

namespace {

matvar_t* scalar(const char* name, double v) {
  size_t dims[2] = {1, 1};
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &v, 0);  // copies the data
}

matvar_t* text(const char* name, const std::string& s) {
  size_t dims[2] = {1, s.size()};
  return Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT8, 2, dims, const_cast<char*>(s.data()), 0);
}

struct MatFile {
  mat_t* file;
  ~MatFile() {
    if (file) Mat_Close(file);
  }
};

void write(mat_t* file, matvar_t* var, const std::string& what) {
  if (!var) throw std::runtime_error("cannot create MAT variable '" + what + "'");
  const int status = Mat_VarWrite(file, var, MAT_COMPRESSION_NONE);
  Mat_VarFree(var);
  if (status != 0) throw std::runtime_error("cannot write MAT variable '" + what + "'");
}

}  // namespace

void write_mat_file(const std::string& path, const SimulationLog& log, const SimulationSettings& settings, const RunSummary& summary) {
  const std::string temporary = path + ".tmp-" + std::to_string(::getpid());
  try {
    MatFile mat{Mat_CreateVer(temporary.c_str(), nullptr, MAT_FT_MAT5)};
    if (!mat.file) throw std::runtime_error("cannot write '" + path + "'");
    const size_t samples = log.times.size();
    {
      size_t dims[2] = {samples, 1};
      write(mat.file, Mat_VarCreate("t", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(log.times.data()), 0), "t");
    }
    for (const auto& c : log.channels) {
      const size_t m = static_cast<size_t>(c.shape.rows), n = static_cast<size_t>(c.shape.cols);
      // T x m x n, column-major: element (k, i, j) at k + T (i + m j)
      std::vector<double> data(samples * m * n);
      for (size_t k = 0; k < samples; ++k)
        for (size_t e = 0; e < m * n; ++e) data[k + samples * e] = c.values[k * m * n + e];
      size_t dims[3] = {samples, m, n};
      const std::string name = matlab_identifier(c.name);
      write(mat.file, Mat_VarCreate(name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, n == 1 ? 2 : 3, dims, data.data(), 0), name);
    }
    // The run struct: the solver, the run's times, the solver's own settings, then the outcome.
    const auto used = solver_settings(settings);
    std::vector<const char*> fields{"solver", "start", "stop"};
    for (const auto& [setting, value] : used) fields.push_back(setting->name);
    for (const char* f : {"status", "message", "end_time", "steps", "rejected_steps", "derivative_evaluations", "wall_time_s"})
      fields.push_back(f);
    size_t dims[2] = {1, 1};
    matvar_t* run = Mat_VarCreateStruct("run", 2, dims, fields.data(), static_cast<unsigned>(fields.size()));
    if (!run) throw std::runtime_error("cannot create MAT struct 'run'");
    Mat_VarSetStructFieldByName(run, "solver", 0, text("solver", settings.solver));
    Mat_VarSetStructFieldByName(run, "start", 0, scalar("start", settings.start));
    Mat_VarSetStructFieldByName(run, "stop", 0, scalar("stop", settings.stop));
    for (const auto& [setting, value] : used) Mat_VarSetStructFieldByName(run, setting->name, 0, scalar(setting->name, value));
    Mat_VarSetStructFieldByName(run, "status", 0, text("status", to_string(summary.status)));
    Mat_VarSetStructFieldByName(run, "message", 0, text("message", summary.message));
    Mat_VarSetStructFieldByName(run, "end_time", 0, scalar("end_time", summary.end_time));
    Mat_VarSetStructFieldByName(run, "steps", 0, scalar("steps", static_cast<double>(summary.stats.steps)));
    Mat_VarSetStructFieldByName(run, "rejected_steps", 0, scalar("rejected_steps", static_cast<double>(summary.stats.rejected_steps)));
    Mat_VarSetStructFieldByName(run, "derivative_evaluations", 0,
                                scalar("derivative_evaluations", static_cast<double>(summary.stats.derivative_evaluations)));
    Mat_VarSetStructFieldByName(run, "wall_time_s", 0, scalar("wall_time_s", summary.wall_seconds));
    write(mat.file, run, "run");
  } catch (...) {
    std::remove(temporary.c_str());
    throw;
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw std::runtime_error("cannot rename output into '" + path + "'");
  }
}

}  // namespace terminus
