// MAT-file output (libmatio, MATLAB level 5) for Octave and MATLAB users.
#pragma once

#include "core/provenance.hpp"
#include "core/simulation.hpp"

#include <functional>
#include <string>
#include <vector>

typedef struct _mat_t mat_t;

namespace terminus {

// Writes a run's samples to a MAT file that Octave and MATLAB load: t (T x 1), one T x m x n
// array per logged signal (T x m for a column; its name made a valid MATLAB identifier: der(X)
// becomes der_X), and a struct `run` with the settings, the status and the statistics.
// The format follows MATLAB's own rule for `save`: MAT 5 while the log fits in memory_budget
// bytes, written at finish(); past it, MAT 7.3 (HDF5), to which the samples are appended as
// the run goes, in blocks of about block_bytes (a larger sample on its own, without a copy),
// so memory never holds more than the budget. (Octave reads 7.3's text fields,
// run.solver and run.status, as character codes: char(run.solver).) The file is written
// beside the target and renamed over it at finish(): it is complete or absent, and a run
// that fails or is interrupted still finishes it, with what it logged.
class MatFileSink final : public LogSink {
 public:
  static constexpr size_t default_memory_budget = size_t{64} << 20;
  static constexpr size_t block_bytes = size_t{8} << 20;
  MatFileSink(std::string path, SimulationSettings settings, size_t memory_budget = default_memory_budget);
  ~MatFileSink() override;  // unfinished: the temporary file is removed
  MatFileSink(const MatFileSink&) = delete;
  MatFileSink& operator=(const MatFileSink&) = delete;

  void begin(const std::vector<LogChannel>& channels) override;
  void write(double t, const std::vector<const double*>& values) override;
  void finish(const RunSummary& summary) override;
  // How the run was made (version, diagram hash, parameters): run.terminus_version,
  // run.diagram_hash and a struct `parameters`, one field per parameter.
  void record(Provenance provenance) { provenance_ = std::move(provenance); }

 private:
  // MAT 7.3: the buffered samples, appended; k samples appended.
  void append_buffered();
  void append(size_t k, const std::function<double*(size_t)>& data, double* times);
  void discard();

  std::string path_, temporary_;
  SimulationSettings settings_;
  Provenance provenance_;
  size_t memory_budget_, sample_bytes_ = 0;
  mat_t* file_ = nullptr;             // open once the log went past the budget (MAT 7.3), or in finish()
  std::vector<LogChannel> channels_;  // each channel's buffered values
  std::vector<double> times_;
};

// The whole of an in-memory log, through MatFileSink.
void write_mat_file(const std::string& path, const SimulationLog& log, const SimulationSettings& settings,
                    const RunSummary& summary);

// "der(X)" -> "der_X", "2x" -> "x_2x": a valid, unique-enough MATLAB variable name.
std::string matlab_identifier(const std::string& name);

}  // namespace terminus
