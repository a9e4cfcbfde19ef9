// The rate pass, between the diagram and the compiler: every block's sample time resolved as
// Simulink propagates them, and checked.
//
// A block takes the rate it was given (its `sample_time`); else a block with continuous states,
// one that reads t or an algebraic unknown is continuous, a block without inputs is constant, and
// every other block inherits: continuous if any input is, else the one discrete rate its inputs
// have, else constant. Two different discrete rates into an inheriting block are a conflict (a
// rate_transition resolves it); a block that updates at sample hits (Block::requires_discrete_rate)
// must end with a discrete rate; der() of a discrete signal read by a continuous block would be a
// Dirac impulse at each hit, and is refused.
#pragma once

#include "core/diagram.hpp"
#include "core/error.hpp"
#include "core/sample_time.hpp"

#include <vector>

namespace terminus {

struct DiagramRates {
  std::vector<SampleTime> of_block;  // [block]: continuous, constant or discrete
  std::vector<SampleTime> discrete;  // the distinct discrete rates, fastest first
  std::vector<int> index;            // [block]: its rate's place in `discrete`, or -1
};

// Resolves the rates and writes each into its block (Block::resolve_sample_time); appends an
// error for each conflict to `errors`.
DiagramRates resolve_sample_times(Diagram& diagram, std::vector<Diagnostic>& errors);

}  // namespace terminus
