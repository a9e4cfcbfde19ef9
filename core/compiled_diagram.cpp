#include "core/compiled_diagram.hpp"

#include "core/algebraic_solve.hpp"
#include "core/error.hpp"
#include "core/operating_point.hpp"

#include <algorithm>
#include <cmath>

namespace terminus {

CompiledDiagram::CompiledDiagram() = default;
CompiledDiagram::~CompiledDiagram() = default;

void CompiledDiagram::initial_state(Vector& x0) {
  x0.setZero(state_size_);
  point_.initial_state = x0.data();
  for (int b : stateful_blocks_) diagram_.block(b).block->initial_state(contexts_[b]);
  point_.initial_state = nullptr;
}

bool CompiledDiagram::absolute_tolerances(double fallback, Vector& atol) {
  const bool given = atol.size() == state_size_ && state_size_ > 0;  // the run's, per state
  bool own = given;
  if (!given) atol.resize(state_size_);
  point_.state_tolerance = atol.data();
  std::vector<size_t> run_atol;  // the stateful blocks, by index, without tolerances of their own
  for (size_t i = 0; i < stateful_blocks_.size(); ++i) {
    const int b = stateful_blocks_[i];
    if (diagram_.block(b).block->absolute_tolerance(contexts_[b])) own = true;
    else if (!given) run_atol.push_back(i);
  }
  point_.state_tolerance = nullptr;
  // Where no block has any, the vector is not written (at 10^6 states, 8 MB faulted in for nothing).
  if (!own) {
    atol.resize(0);
    return false;
  }
  for (size_t i : run_atol) {
    const Index end = i + 1 < stateful_blocks_.size() ? state_offset_[stateful_blocks_[i + 1]] : state_size_;
    std::fill(atol.data() + state_offset_[stateful_blocks_[i]], atol.data() + end, fallback);
  }
  return true;
}

void CompiledDiagram::run(const Step& s) {
  if (s.order == 0)
    s.block->output(*s.context);
  else
    s.block->output_derivative(*s.context, s.order);
}

void CompiledDiagram::evaluate(double t, const double* x, double* xdot) {
  if (algebraic_) algebraic_->solve(t, x, xdot, false);
  else evaluate_derivatives(t, x, xdot);
  complete_outputs();
}

void CompiledDiagram::evaluate_derivatives(double t, const double* x, double* xdot) {
  if (algebraic_) return algebraic_->solve(t, x, xdot, true);
  begin_derivatives(t, x, xdot);
  run_derivative_nodes(time_only_steps_, static_cast<int>(derivative_steps_.size()));
  end_derivatives();
}

long CompiledDiagram::algebraic_unknowns() const { return algebraic_ ? algebraic_->size() : 0; }
long CompiledDiagram::algebraic_iterations() const { return algebraic_ ? algebraic_->iterations() : 0; }

void CompiledDiagram::begin_derivatives(double t, const double* x, double* xdot) {
  check_interrupt();
  ++evaluations_;
  point_.time = t;
  point_.state = x;
  point_.state_derivative = xdot;
  lend_buffers(x, xdot);
  if (t == time_only_time_) return;  // the nodes on t alone were computed at this t
  time_only_time_ = std::numeric_limits<double>::quiet_NaN();  // until all of them are
  run_derivative_nodes(0, time_only_steps_);
  time_only_time_ = t;
}

void CompiledDiagram::run_derivative_nodes(int from, int to) {
  const Step* step = derivative_steps_.data() + from;
  try {
    for (const Step* const end = derivative_steps_.data() + to; step != end; ++step)
      if (!skipped(*step)) run(*step);
  } catch (const BlockFault& e) {
    fault(step->block_id, e);
  }
}

void CompiledDiagram::end_derivatives() {
  int current = -1;
  try {
    for (int b : derivative_blocks_) {
      current = b;
      diagram_.block(b).block->state_derivative(contexts_[b]);
    }
  } catch (const BlockFault& e) {
    fault(current, e);
  }
}

void CompiledDiagram::fault(int block, const BlockFault& e) {
  throw SimulationError(point_.time, describe_block(block) + ": " + e.what(), block < 0 ? "" : diagram_.block(block).name);
}

void CompiledDiagram::complete_outputs() {
  int current = -1;
  try {
    for (const Step& s : output_steps_) {
      current = s.block_id;
      if (!skipped(s)) run(s);
    }
  } catch (const BlockFault& e) {
    fault(current, e);
  }
}

void CompiledDiagram::sample_hit(double t, const double* x, const std::vector<char>& outputs, const std::vector<char>& updates) {
  hit_ = outputs;
  time_only_time_ = std::numeric_limits<double>::quiet_NaN();  // discrete nodes may be among those on t alone
  hit_scratch_.resize(state_size_);
  try {
    evaluate(t, x, hit_scratch_.data());
  } catch (...) {
    hit_.assign(hit_.size(), 0);
    throw;
  }
  hit_.assign(hit_.size(), 0);
  time_only_time_ = std::numeric_limits<double>::quiet_NaN();  // held discrete values are not recomputed
  int current = -1;
  try {
    for (int b : updaters_) {
      current = b;
      if (updates[rates_.index[b]]) diagram_.block(b).block->update(contexts_[b]);
    }
  } catch (const BlockFault& e) {
    fault(current, e);
  }
}

void CompiledDiagram::list_zero_crossings() {
  zero_crossing_blocks_.clear();
  zero_crossing_offset_.clear();
  zero_crossing_direction_.clear();
  zero_crossing_count_ = 0;
  for (int b = 0; b < diagram_.size(); ++b) {
    const Block& k = *diagram_.block(b).block;
    const Index n = k.zero_crossing_count();
    if (n == 0) continue;
    zero_crossing_blocks_.push_back(b);
    zero_crossing_offset_.push_back(zero_crossing_count_);
    for (Index i = 0; i < n; ++i) zero_crossing_direction_.push_back(static_cast<signed char>(k.zero_crossing_direction(i)));
    zero_crossing_count_ += n;
  }
}

void CompiledDiagram::zero_crossings(Vector& g) const {
  g.resize(zero_crossing_count_);
  for (size_t i = 0; i < zero_crossing_blocks_.size(); ++i) {
    const int b = zero_crossing_blocks_[i];
    diagram_.block(b).block->zero_crossings(contexts_[b], g.data() + zero_crossing_offset_[i]);
  }
}

int CompiledDiagram::zero_crossing_block(Index i) const {
  const auto at = std::upper_bound(zero_crossing_offset_.begin(), zero_crossing_offset_.end(), i) - zero_crossing_offset_.begin() - 1;
  return zero_crossing_blocks_[static_cast<size_t>(at)];
}

void CompiledDiagram::zero_crossings_located(const std::vector<signed char>& crossed) {
  for (size_t k = 0; k < zero_crossing_blocks_.size(); ++k) {
    Block& b = *diagram_.block(zero_crossing_blocks_[k]).block;
    const Index from = zero_crossing_offset_[k], to = k + 1 < zero_crossing_offset_.size() ? zero_crossing_offset_[k + 1] : zero_crossing_count_;
    for (Index i = from; i < to; ++i)
      if (crossed[static_cast<size_t>(i)]) b.zero_crossing_located(i - from, crossed[static_cast<size_t>(i)]);
  }
}

void CompiledDiagram::hold_modes(bool held) {
  for (int b : zero_crossing_blocks_) diagram_.block(b).block->hold_modes(held);
}

void CompiledDiagram::major_step() {
  for (int b : observers_) diagram_.block(b).block->major_step(contexts_[b]);
}

bool CompiledDiagram::apply_state_resets(Vector& x) {
  point_.initial_state = x.data();
  bool changed = false;
  for (int b : observers_) changed = diagram_.block(b).block->reset_states(contexts_[b]) || changed;
  point_.initial_state = nullptr;
  return changed;
}

std::string CompiledDiagram::stop_requested() const {
  for (int b : observers_)
    if (std::string why = diagram_.block(b).block->stop_requested(); !why.empty()) return describe_block(b) + ": " + why;
  return "";
}

void CompiledDiagram::reset() {
  for (const auto& signal : storage_) signal->own(false);  // whatever they were lent may be gone
  time_only_time_ = std::numeric_limits<double>::quiet_NaN();
  for (int b = 0; b < diagram_.size(); ++b) diagram_.block(b).block->reset();
  if (algebraic_) algebraic_->reset();
}

void CompiledDiagram::operating_point(StateArchive& a) {
  a.part("diagram");
  a.require("blocks", std::to_string(diagram_.size()));
  a.require("states", std::to_string(state_size_));
  a.require("signals", std::to_string(storage_.size()));
  // Every signal as the last evaluation left it: a discrete block's held outputs, and the
  // values that the next evaluation skips (those on t alone, at time_only_time_).
  Matrix dense;
  SparseMatrix sparse;
  for (const auto& signal : storage_) {
    signal->own(!a.restoring());  // a resumed run lends them again where it evaluates
    if (!a.restoring()) {
      dense = signal->value();
      a("value", dense);
      if (signal->shape.sparse) a("sparse_value", signal->sparse);
      continue;
    }
    a("value", dense);
    if (dense.rows() != signal->value().rows() || dense.cols() != signal->value().cols())
      throw OperatingPointError("the state file does not belong to this run: a signal of another size");
    signal->value() = dense;
    if (!signal->shape.sparse) continue;
    a("sparse_value", sparse);
    const SparseMatrix& held = signal->sparse;
    if (sparse.nonZeros() != held.nonZeros() || sparse.rows() != held.rows() || sparse.cols() != held.cols() ||
        !std::equal(held.innerIndexPtr(), held.innerIndexPtr() + held.nonZeros(), sparse.innerIndexPtr()))
      throw OperatingPointError("the state file does not belong to this run: a sparse signal of another pattern");
    std::copy(sparse.valuePtr(), sparse.valuePtr() + sparse.nonZeros(), signal->sparse.valuePtr());
  }
  a("time_only_time", time_only_time_);
  a("hit", hit_);
  for (int b = 0; b < diagram_.size(); ++b) {
    a.part("block " + std::to_string(b) + " " + diagram_.block(b).name);
    diagram_.block(b).block->operating_point(contexts_[b], a);
  }
  a.part("algebraic constraints");
  if (algebraic_) algebraic_->operating_point(a);
}

const Signal& CompiledDiagram::signal(SignalRef s) const {
  const auto& slots = signals_.at(s.block).at(s.port);
  if (s.order >= static_cast<int>(slots.size()) || !slots[s.order])
    throw std::out_of_range("signal " + diagram_.signal_name(s) + " was not compiled");
  return *slots[s.order];
}

std::string CompiledDiagram::describe_block(int b) const {
  if (b < 0) return "diagram";
  const DiagramBlock& e = diagram_.block(b);
  std::string s = e.type + " '" + e.info.label + "'";
  // Inside subsystem instances: which instance, where the user's file called it, then the
  // block's own line in the subsystem's file.
  std::string path, calls;
  for (size_t i = 0; i < e.info.scope.size(); ++i) {
    path += (i ? "/" : "") + e.info.scope[i];
    if (e.info.call_sites && i < e.info.call_sites->size() && (*e.info.call_sites)[i].known())
      calls += (calls.empty() ? "called at " : ", ") + (*e.info.call_sites)[i].file_line();
  }
  if (!path.empty()) s += " in instance '" + path + "'";
  if (e.info.location.known()) s += " (" + (calls.empty() ? "" : calls + "; ") + e.info.location.file_line() + ")";
  return s;
}

// "NaN at (2,1)", "-Inf at (1)": the first bad element, 1-based as in MATLAB.
static std::string first_bad_element(const Signal& s) {
  Matrix m = s.to_dense();
  for (Index j = 0; j < m.cols(); ++j)
    for (Index i = 0; i < m.rows(); ++i) {
      double v = m(i, j);
      if (std::isfinite(v)) continue;
      std::string what = std::isnan(v) ? "NaN" : (v > 0 ? "Inf" : "-Inf");
      if (m.size() == 1) return what;
      return what + " at (" + std::to_string(i + 1) + (m.cols() == 1 ? "" : "," + std::to_string(j + 1)) + ")";
    }
  return "a non-finite value";
}

std::string CompiledDiagram::find_non_finite(int* culprit) const {
  auto check = [&](const Node& n) -> std::string {
    const DiagramBlock& e = diagram_.block(n.block);
    for (int p = 0; p < e.block->output_count(); ++p) {
      const auto& slots = signals_[n.block][p];
      if (n.order < static_cast<int>(slots.size()) && slots[n.order] && !slots[n.order]->all_finite())
        return describe_block(n.block) + ": " + diagram_.signal_name({n.block, p, n.order}) + " holds " +
               first_bad_element(*slots[n.order]);
    }
    return "";
  };
  auto found = [&](int block, std::string s) {
    if (culprit) *culprit = block;
    return s;
  };
  for (const Node& n : constants_)
    if (auto s = check(n); !s.empty()) return found(n.block, s);
  for (const Step& step : derivative_steps_)
    if (auto s = check({step.block_id, step.order}); !s.empty()) return found(step.block_id, s);
  return "";
}

void CompiledDiagram::non_finite_fault(double t) const {
  int block = -1;
  const std::string culprit = find_non_finite(&block);
  throw SimulationError(t, culprit.empty() ? "the state derivative holds NaN or Inf" : culprit, block < 0 ? "" : diagram_.block(block).name);
}

}  // namespace terminus
