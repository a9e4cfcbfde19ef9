// Shared buffers: signals that are, at every evaluation, a slice of the state or of dx/dt, and
// are therefore not copied there or from there.
//
// An integrator without limits (Block::integrates) has y = x and dx/dt = u. Its output's signal
// is lent the integrator's slice of the state being evaluated, and its output() is not called;
// where it is the only reader of u's signal, and the block computing u does so at every
// evaluation from its inputs, that signal is lent the slice of dx/dt, and the integrator's
// state_derivative() is not called: x' = -x then costs the gain's one pass over the state,
// as a hand-written loop does, where copies would add four (BENCHMARKS.md, "Large states").
//
// A signal is lent at the start of each evaluation (CompiledDiagram::begin_derivatives) and
// read through its value() view everywhere, so that sharing changes no result: the tests
// compare every solver's runs with and without it (CompileOptions::share_buffers), bitwise.
// What is computed once and reused (the nodes on t alone, the held outputs of discrete blocks,
// the constants) is never lent, nor is what the engine itself writes between evaluations (an
// algebraic unknown, a linear solve's or an activation's coordinates). A run gives every signal
// its own storage back, with its value, before the solver's vectors go (own_buffers()).
#include "core/compiled_diagram.hpp"
#include "core/context_wiring.hpp"

#include <map>
#include <unordered_map>
#include <utility>

namespace terminus {

namespace {

// Whether the block computing this node's outputs from its inputs does so at every evaluation,
// with nothing of the engine's written into them.
bool computed_at_every_evaluation(const CompiledDiagram::Step& s) {
  Block::LinearSystemInputs unused;
  return !s.time_only && s.rate < 0 && !s.lent && !s.block->is_algebraic_constraint() && !s.block->linear_system(unused) &&
         !s.block->square_root_coordinates();
}

}  // namespace

void CompiledDiagram::share_buffers() {
  if (!options_.share_buffers) {
    derivative_blocks_ = stateful_blocks_;
    return;
  }
  auto state_size_of = [&](int b) { return (b + 1 < diagram_.size() ? state_offset_[b + 1] : state_size_) - state_offset_[b]; };
  std::vector<int> integrators;
  std::vector<Block::Integration> ports;
  // The integrators' outputs first: such a signal is then not lent dx/dt as well.
  for (int b : stateful_blocks_) {
    Block& block = *diagram_.block(b).block;
    Block::Integration p;
    if (block.state_count() != 1 || block.output_count() != 1 || !block.integrates(p)) continue;
    Signal& y = *signals_[b][p.output.index][0];
    if (y.shape.sparse || y.shape.size() != state_size_of(b)) continue;
    lent_state_.push_back({&y, state_offset_[b]});
    for (auto* steps : {&steps_, &derivative_steps_, &output_steps_})
      for (Step& s : *steps)
        if (s.block_id == b && s.order == 0) s.lent = true;
    integrators.push_back(b);
    ports.push_back(p);
  }
  // Every signal's readers, and the node computing each signal dx/dt needs: in one pass each.
  std::unordered_map<const Signal*, long> readers;
  for (Context& c : contexts_)
    for (const Signal* s : ContextWiring(c).input_signals())
      if (s) ++readers[s];
  std::map<std::pair<int, int>, const Step*> producers;  // (block, order)
  for (const Step& s : derivative_steps_) producers[{s.block_id, s.order}] = &s;
  std::vector<char> writes_derivative(static_cast<size_t>(diagram_.size()), 1);
  for (size_t i = 0; i < integrators.size(); ++i) {
    const int b = integrators[i];
    const SignalRef u = *diagram_.block(b).inputs[static_cast<size_t>(ports[i].rate.index)];
    Signal& rate = *signals_[u.block][u.port][u.order];
    const auto producer = producers.find({u.block, u.order});
    if (rate.shape.sparse || rate.shape.size() != state_size_of(b) || readers[&rate] != 1 || producer == producers.end() ||
        !computed_at_every_evaluation(*producer->second))
      continue;
    lent_derivative_.push_back({&rate, state_offset_[b]});
    writes_derivative[static_cast<size_t>(b)] = 0;
  }
  for (int b : stateful_blocks_)
    if (writes_derivative[static_cast<size_t>(b)]) derivative_blocks_.push_back(b);
}

void CompiledDiagram::own_buffers() {
  for (const Lent& l : lent_state_) l.signal->own();
  for (const Lent& l : lent_derivative_) l.signal->own();
}

}  // namespace terminus
