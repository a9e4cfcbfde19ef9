// A run's log: the logged signals' samples, kept in memory or streamed to sinks as the run
// makes them (Drake's VectorLogSink, Simulink's To Workspace and To File).
#pragma once

#include "core/diagram.hpp"
#include "core/value.hpp"

#include <string>
#include <vector>

namespace terminus {

struct RunSummary;

// The values of one logged signal at every logged time, each sample column-major.
struct LogChannel {
  std::string name;
  Shape shape;
  SignalRef signal;
  std::vector<double> values;  // samples * shape.size()

  Index samples() const { return shape.size() == 0 ? 0 : static_cast<Index>(values.size()) / shape.size(); }
  // The sample at index i as a matrix.
  Matrix sample(Index i) const;
};

struct SimulationLog {
  std::vector<double> times;
  std::vector<LogChannel> channels;
  const LogChannel* find(const std::string& name) const;
};

// What a Simulation keeps of its log in memory: every sample (the default), or only the
// last, when sinks take the samples and the summary needs only the final values.
enum class KeptSamples { every, last };

// Receives each sample as it is logged. A sink that writes a file writes whole samples, so
// that a run stopped at any point leaves the samples up to there.
class LogSink {
 public:
  virtual ~LogSink() = default;
  // Before the first sample; the channels' names and shapes (their values are empty).
  virtual void begin(const std::vector<LogChannel>& channels) = 0;
  // One sample: the time and, per channel, its shape.size() values, column-major.
  virtual void write(double t, const std::vector<const double*>& values) = 0;
  // After the last sample, whatever the run's outcome.
  virtual void finish(const RunSummary& summary) = 0;
};

// Every sample of an in-memory log through a sink, as a run would have sent them.
void replay(const SimulationLog& log, LogSink& sink, const RunSummary& summary);

}  // namespace terminus
