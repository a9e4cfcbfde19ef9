#include "core/log.hpp"

namespace terminus {

Matrix LogChannel::sample(Index i) const {
  return Eigen::Map<const Matrix>(values.data() + i * shape.size(), shape.rows, shape.cols);
}

const LogChannel* SimulationLog::find(const std::string& name) const {
  for (const auto& c : channels)
    if (c.name == name) return &c;
  return nullptr;
}

void replay(const SimulationLog& log, LogSink& sink, const RunSummary& summary) {
  std::vector<LogChannel> layout;
  for (const auto& c : log.channels) layout.push_back({c.name, c.shape, c.signal, {}});
  sink.begin(layout);
  std::vector<const double*> values(log.channels.size());
  for (size_t k = 0; k < log.times.size(); ++k) {
    for (size_t i = 0; i < values.size(); ++i) values[i] = log.channels[i].values.data() + k * log.channels[i].shape.size();
    sink.write(log.times[k], values);
  }
  sink.finish(summary);
}

}  // namespace terminus
