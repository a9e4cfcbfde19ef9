// Samples for the derivative-rule check (tests/blocks/derivative_rules_test.cpp), declared by
// each block family's own test file beside its other tests:
//
//   TERMINUS_DERIVATIVE_SAMPLES({"sin", "y = sin(U)"}, {"cos", "y = cos(U)"});
//
// A sample defines y from the smooth inputs of derivative_sample_inputs (U, V, w, s, M, B); the
// check compares der(y) (and der(y, 2) where the block has that rule) with a central difference,
// and fails for any registered block that no test file gives a sample for. Adding a block is
// then its file and its test, with no row to add to a central table.
#pragma once

#include <string>
#include <vector>

namespace terminus::testing {

struct DerivativeSample {
  std::string block;       // the block type this sample covers
  std::string definition;  // defines y
  bool stateful = false;   // needs the trajectory (simulated), not a pure function of t
  bool refused = false;    // the block has no derivative rule: der(y) must be a located error
  bool discrete = false;   // a discrete block: y changes at its hits, der(y) is 0 between them, and
                           // an integrator of der(y) (a Dirac at each hit) is a located error
};

// Smooth inputs; no element crosses 0 near t0 = 0.7.
inline const char* const derivative_sample_inputs =
    "U = [sin(t) + 2, cos(2*t) + 1.5; t^2/3 + 0.4, exp(-t) + 1]\n"
    "V = [1 + t, sin(3*t) + 0.2; cos(t) - 1.5, 2 + t^3/5]\n"
    "w = [sin(t) + 1.5; cos(t/2) + 2]\n"
    "s = 0.3 + 0.2*sin(t)\n"
    "M = [4 + sin(t), 1, 0.5*t; 1, 5 + cos(t), 0.2; 0.3*t, 0.2, 6 + t^2]\n"
    "B = [t, 1; cos(t), 2; 1, sin(2*t)]\n";

inline std::vector<DerivativeSample>& derivative_samples() {
  static std::vector<DerivativeSample> all;
  return all;
}

struct DerivativeSampleRegistrar {
  explicit DerivativeSampleRegistrar(std::vector<DerivativeSample> samples) {
    for (auto& s : samples) derivative_samples().push_back(std::move(s));
  }
};

}  // namespace terminus::testing

#define TERMINUS_SAMPLES_CONCAT_INNER(a, b) a##b
#define TERMINUS_SAMPLES_CONCAT(a, b) TERMINUS_SAMPLES_CONCAT_INNER(a, b)
#define TERMINUS_DERIVATIVE_SAMPLES(...)                                                                      \
  static const ::terminus::testing::DerivativeSampleRegistrar TERMINUS_SAMPLES_CONCAT(derivative_samples_, __LINE__)( \
      std::vector<::terminus::testing::DerivativeSample>{__VA_ARGS__})
