// An activation block as other blocks see it. The design formula of a Zhang network is
// dE/dt = -gain S(E) (eq. (1)); how fast it settles is a property of S, so the activation
// answers it and the error monitor (blocks/metrics.cpp) asks the activation that drives it.
#pragma once

#include "core/block.hpp"

namespace terminus {

class Activation : public Block {
 public:
  // The time from E(0) = initial_error until |E|_F stays below tolerance under
  // dE/dt = -gain S(E): exact, or an upper bound where the law gives only that; NaN when the
  // activation has no closed form for it.
  virtual double settling_time(double gain, const Matrix& initial_error, double tolerance) const = 0;
};

}  // namespace terminus
