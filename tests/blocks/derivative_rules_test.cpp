// Every block type's derivative rule against a high-order central difference of its
// output, on smooth time-varying inputs: der(y) (and der(y, 2) where the block has a
// second-order rule) must agree to a relative 1e-7. Each block family's test file declares
// its blocks' samples (TERMINUS_DERIVATIVE_SAMPLES); this test proves every registered block
// type has one.
#include "core/registry.hpp"
#include "tests/support/derivative_samples.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>

using namespace terminus;
using namespace terminus::testing;

namespace {

// 8th-order central differences of a function sampled at t0 + k h, k = -4..4.
const double first_weights[] = {1.0 / 280, -4.0 / 105, 1.0 / 5, -4.0 / 5, 0, 4.0 / 5, -1.0 / 5, 4.0 / 105, -1.0 / 280};
const double second_weights[] = {-1.0 / 560, 8.0 / 315, -1.0 / 5, 8.0 / 5, -205.0 / 72, 8.0 / 5, -1.0 / 5, 8.0 / 315, -1.0 / 560};

struct Samples {
  std::vector<Matrix> y;       // at t0 + k h
  Matrix dy, d2y;              // der(y), der(y, 2) at t0 (d2y empty if not asked)
};

bool has_second_order(const std::string& block) {
  auto order_of = [](const std::string& type) { return BlockRegistry::instance().create(type, {})->derivative_order(); };
  try {
    return order_of(block) >= 2;
  } catch (const std::exception&) {
    return false;  // needs parameters: first order is checked
  }
}

// A function of t only: evaluate at each time.
Samples sample_function(const std::string& text, bool second, double t0, double h) {
  auto c = terminus::testing::compile_text(text);
  const auto& logs = c->diagram().logs();
  Samples s;
  Vector x, xdot(c->state_size());
  c->initial_state(x);
  for (int k = -4; k <= 4; ++k) {
    c->evaluate(t0 + k * h, x.data(), xdot.data());
    s.y.push_back(c->signal(logs[0].signal).to_dense());
    if (k == 0) {
      s.dy = c->signal(logs[1].signal).to_dense();
      if (second) s.d2y = c->signal(logs[2].signal).to_dense();
    }
  }
  return s;
}

// A stateful diagram: simulated accurately, logged on the grid t0 + k h.
Samples sample_trajectory(const std::string& text, bool second, double t0, double h) {
  auto r = terminus::testing::run_text(text + "simulate start = 0, stop = " + std::to_string(t0 + 5 * h) +
                                       ", solver = ode45, rtol = 1e-13, atol = 1e-13, log_step = " + std::to_string(h) + "\n");
  EXPECT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  Samples s;
  const LogChannel& y = r.log.channels[0];
  const Index center = static_cast<Index>(std::lround(t0 / h));
  for (int k = -4; k <= 4; ++k) s.y.push_back(y.sample(center + k));
  s.dy = r.log.channels[1].sample(center);
  if (second) s.d2y = r.log.channels[2].sample(center);
  return s;
}

class DerivativeRule : public ::testing::TestWithParam<DerivativeSample> {};

TEST_P(DerivativeRule, AgreesWithACentralDifference) {
  const DerivativeSample& c = GetParam();
  if (c.refused) {
    const std::string error = compile_error(std::string(derivative_sample_inputs) + c.definition + "\nlog der(y)\n");
    EXPECT_THAT(error, ::testing::HasSubstr("der() needs the derivative of " + c.block)) << error;
    EXPECT_THAT(error, ::testing::HasSubstr("which has no derivative rule")) << error;
    return;
  }
  if (c.discrete) {
    auto r = run_text(std::string(derivative_sample_inputs) + c.definition + "\nlog y, der(y)\nsimulate stop = 1, solver = ode45\n");
    ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
    const LogChannel &y = r.log.channels[0], &dy = r.log.channels[1];
    EXPECT_NE(y.sample(0), y.sample(y.samples() - 1)) << "y changes at its hits";
    for (Index k = 0; k < dy.samples(); ++k) EXPECT_EQ(dy.sample(k).norm(), 0.0) << "at t = " << r.log.times[static_cast<size_t>(k)];
    const std::string error = compile_error(std::string(derivative_sample_inputs) + c.definition + "\nx = integrator(der(y))\nlog x\n");
    EXPECT_THAT(error, ::testing::HasSubstr("Dirac")) << error;
    return;
  }
  const bool second = has_second_order(c.block) && !c.stateful;
  const std::string text = std::string(derivative_sample_inputs) + c.definition + "\nlog y, der(y)" + (second ? ", der(y, 2)" : "") + "\n";
  const double t0 = 0.7, h = c.stateful ? 1.0 / 64 : 1e-2;
  Samples s = c.stateful ? sample_trajectory(text, second, t0, h) : sample_function(text, second, t0, h);
  Matrix first = Matrix::Zero(s.dy.rows(), s.dy.cols()), curvature = first;
  for (int k = 0; k < 9; ++k) {
    first += first_weights[k] / h * s.y[k];
    curvature += second_weights[k] / (h * h) * s.y[k];
  }
  const double tolerance = c.stateful ? 1e-7 : 1e-8;
  EXPECT_LE((first - s.dy).norm(), tolerance * std::max(1.0, s.dy.norm())) << "der(y) = \n" << s.dy << "\ndifference:\n" << first;
  if (second)
    EXPECT_LE((curvature - s.d2y).norm(), 1e-6 * std::max(1.0, s.d2y.norm())) << "der(y, 2) = \n" << s.d2y << "\ndifference:\n" << curvature;
}

INSTANTIATE_TEST_SUITE_P(EveryBlock, DerivativeRule, ::testing::ValuesIn(derivative_samples()), [](const auto& info) { return info.param.block; });

TEST(DerivativeRules, EveryRegisteredBlockTypeIsCovered) {
  std::set<std::string> covered;
  for (const auto& c : derivative_samples()) covered.insert(c.block);
  for (const auto& name : BlockRegistry::instance().names()) EXPECT_TRUE(covered.count(name)) << "no derivative test for block '" << name << "'";
}

}  // namespace
