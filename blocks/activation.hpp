// An activation block as other blocks see it. The design formula of a Zhang network is
// dE/dt = -gain S(E) (eq. (1)); how fast it settles is a property of S alone, so the error
// monitor (blocks/metrics.cpp) reads S off the activation that drives it and integrates
// (blocks/settling_time.hpp).
#pragma once

#include "core/block.hpp"

namespace terminus {

class Activation : public Block {
 public:
  // S(e) of one element.
  virtual double law(double e) const = 0;
  // Whether S(c e) = c S(e) (S(e) = e): then |E|_F obeys the scalar law itself.
  virtual bool homogeneous() const = 0;
};

}  // namespace terminus
