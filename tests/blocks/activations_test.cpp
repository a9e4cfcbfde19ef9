// Activation functions: S against its formula, S' against a central difference,
// oddness, and the settling times of dE/dt = -gain S(E) against an independent
// numerical integration of the scalar ODE.
#include "blocks/activation.hpp"
#include "blocks/settling_time.hpp"
#include "core/registry.hpp"
#include "tests/support/block_harness.hpp"
#include "tests/support/derivative_samples.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace terminus;
using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

// Samples for the derivative-rule check (tests/support/derivative_samples.hpp).
TERMINUS_DERIVATIVE_SAMPLES(
    {"linear", "y = linear(V)"},
    {"power_activation", "y = power_activation(V, p = 3) + power_activation(V, p = 0.6)"},
    {"bipolar_sigmoid", "y = bipolar_sigmoid(V, xi = 4)"},
    {"power_sigmoid", "y = power_sigmoid([2*V(1, :); 0.4*V(2, :)], xi = 4, p = 3)"},
    {"hyperbolic_sine", "y = hyperbolic_sine(V, xi = 2)"},
    {"power_sum", "y = power_sum(V, n = 3)"},
    {"sign_bi_power", "y = sign_bi_power(V, r = 0.4)"},
    {"weighted_sign_bi_power", "y = weighted_sign_bi_power(V, r = 0.4, k1 = 1, k2 = 2, k3 = 0.5)"},
    {"tunable", "y = tunable(V, r = 0.3, k1 = 2, k2 = 1)"},
    {"saturation", "y = saturation(0.2*V, limit = 1)"},
    {"terminal", "y = terminal(V, delta = 0.5)"});

const std::vector<double> points{-2.5, -1.2, -0.7, -0.05, 0.03, 0.4, 0.9, 1.7};

std::string points_literal() {
  std::string s = "[";
  for (size_t i = 0; i < points.size(); ++i) s += (i ? "; " : "") + std::to_string(points[i]);
  return s + "]";
}

Matrix apply(const std::string& call) {
  return evaluate_logged("e = " + points_literal() + "\ny = " + call + "\nlog y\n", "y");
}

double sgn(double e) { return (e > 0) - (e < 0); }

struct Formula {
  std::string call;
  std::function<double(double)> s;
};

const std::vector<Formula> formulas = {
    {"linear(e)", [](double e) { return e; }},
    {"power_activation(e, p = 3)", [](double e) { return e * e * e; }},
    {"power_activation(e, p = 0.5)", [](double e) { return std::sqrt(std::abs(e)) * sgn(e); }},
    {"bipolar_sigmoid(e, xi = 4)", [](double e) { return (1 + std::exp(-4.0)) / (1 - std::exp(-4.0)) * (1 - std::exp(-4 * e)) / (1 + std::exp(-4 * e)); }},
    {"power_sigmoid(e, xi = 4, p = 3)",
     [](double e) { return std::abs(e) >= 1 ? e * e * e : (1 + std::exp(-4.0)) / (1 - std::exp(-4.0)) * (1 - std::exp(-4 * e)) / (1 + std::exp(-4 * e)); }},
    {"hyperbolic_sine(e, xi = 2)", [](double e) { return (std::exp(2 * e) - std::exp(-2 * e)) / 2; }},
    {"power_sum(e, n = 3)", [](double e) { return e + std::pow(e, 3) + std::pow(e, 5); }},
    {"sign_bi_power(e, r = 0.4)", [](double e) { return 0.5 * (std::pow(std::abs(e), 0.4) + std::pow(std::abs(e), 2.5)) * sgn(e); }},
    {"weighted_sign_bi_power(e, r = 0.5, k1 = 1, k2 = 2, k3 = 3)",
     [](double e) { return std::sqrt(std::abs(e)) * sgn(e) + 2 * e + 3 * e * e * sgn(e); }},
    {"tunable(e, r = 0.5, k1 = 2, k2 = 1)", [](double e) { return 2 * std::sqrt(std::abs(e)) * sgn(e) + e; }},
    {"saturation(e, limit = 1)", [](double e) { return std::max(-1.0, std::min(1.0, e)); }},
    {"terminal(e, delta = 0.5)", [](double e) { return std::sqrt(std::abs(e) / (std::abs(e) + 2)) * sgn(e); }},  // eq. (13)
};

class ActivationFormula : public ::testing::TestWithParam<Formula> {};

TEST_P(ActivationFormula, ValuesMatchTheFormulaAndAreOdd) {
  const Formula& f = GetParam();
  Matrix y = apply(f.call);
  Matrix minus = evaluate_logged("e = -" + points_literal() + "\ny = " + f.call + "\nlog y\n", "y");
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_NEAR(y(i), f.s(points[i]), 1e-14 * std::max(1.0, std::abs(y(i)))) << f.call << " at " << points[i];
    EXPECT_DOUBLE_EQ(minus(i), -y(i)) << "S(-e) = -S(e)";
  }
}

TEST_P(ActivationFormula, SlopeMatchesACentralDifference) {
  // der(S(e0 + t)) at t = 0 is S'(e0): compare with a 6th-order difference of the formula.
  const Formula& f = GetParam();
  Matrix slope = evaluate_logged("e = " + points_literal() + " + t\ny = der(" + f.call + ")\nlog y\n", "y", 0.0);
  const double h = 1e-3;
  for (size_t i = 0; i < points.size(); ++i) {
    const double e = points[i];
    if (f.call.rfind("saturation", 0) == 0 && std::abs(std::abs(e) - 1) < 4 * h) continue;  // the kink
    const double fd = (-f.s(e - 3 * h) + 9 * f.s(e - 2 * h) - 45 * f.s(e - h) + 45 * f.s(e + h) - 9 * f.s(e + 2 * h) + f.s(e + 3 * h)) / (60 * h);
    EXPECT_NEAR(slope(i), fd, 1e-7 * std::max(1.0, std::abs(fd))) << f.call << " at " << e;
  }
}

INSTANTIATE_TEST_SUITE_P(Activations, ActivationFormula, ::testing::ValuesIn(formulas), [](const auto& info) {
  std::string name = info.param.call.substr(0, info.param.call.find('('));
  return name + "_" + std::to_string(info.index);
});

TEST(Terminal, DeltaOutsideTheOpenUnitIntervalIsRejected) {
  for (const char* delta : {"0", "1", "1.5", "-0.2"})
    EXPECT_THAT(compile_error(std::string("y = terminal([1; 2], delta = ") + delta + ")\n"), HasSubstr("is out of range; allowed: (0, 1)"));
}

// terminal alone: eq. (13) and dS = S'(E) dE with S'(e) = (1/delta) / (2 sqrt|e| (|e| + 1/delta)^1.5),
// capped at |e| = epsilon and counted.
TEST(Terminal, AloneValueSlopeAndCap) {
  BlockHarness h("terminal", {{"delta", Matrix::Constant(1, 1, 0.25)}, {"epsilon", Matrix::Constant(1, 1, 1e-6)}});
  const Matrix e = (Matrix(3, 1) << -0.5, 2, 1e-9).finished(), de = (Matrix(3, 1) << 1, -2, 3).finished();
  h.input("e", e, {de});
  const Matrix y = h.output(), dy = h.output("y", 1);
  auto slope = [](double a) { return 4 / (2 * std::sqrt(a) * std::pow(a + 4, 1.5)); };
  EXPECT_DOUBLE_EQ(y(0), -std::sqrt(0.5 / 4.5));
  EXPECT_DOUBLE_EQ(y(1), std::sqrt(2 / 6.0));
  EXPECT_NEAR(dy(0), slope(0.5) * 1, 1e-15);
  EXPECT_NEAR(dy(1), slope(2.0) * -2, 1e-15);
  EXPECT_NEAR(dy(2), slope(1e-6) * 3, 1e-9 * slope(1e-6));
  EXPECT_EQ(h.block().statistics().at(0).value, 1.0);
}

TEST(Terminal, SlopeIsCappedAtEpsilonAndCounted) {
  auto c = compile_text("e = [0; 1e-12] + 0*t\ny = der(terminal(e + t, delta = 0.5, epsilon = 1e-8))\nlog y\n");
  Vector x, xdot;
  c->initial_state(x);
  c->evaluate(0.0, x.data(), xdot.data());
  Matrix slope = c->signal(c->diagram().logs()[0].signal).value();
  const double a = 1e-8, b = a + 2;
  EXPECT_DOUBLE_EQ(slope(0), 2 / (2 * std::sqrt(a) * b * std::sqrt(b)));
  EXPECT_TRUE(std::isfinite(slope(1)));
}

// Integrates de/dt = -gain S(e) from e0 with classic RK4 until e falls to `level` (placed
// linearly in ln e between the two steps around it), or reaches zero: an independent check of
// descent_time(). Each step moves e by about a thousandth of itself (h = 1e-3 e / (gain S(e)))
// but is at least 1e-7, so that a slow tail and a fast start are both resolved and a
// finite-time law crosses 0.
double integrate_settling(const std::function<double(double)>& s, double gain, double e0, double level = 0) {
  double e = e0, t = 0;
  auto f = [&](double x) { return -gain * s(std::max(x, 0.0)); };
  while (e > level && t < 1e12) {
    const double h = std::max(1e-3 * e / (gain * s(e)), 1e-7);
    double k1 = f(e), k2 = f(e + h / 2 * k1), k3 = f(e + h / 2 * k2), k4 = f(e + h * k3);
    double next = e + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (next <= level) {
      if (level == 0 || next <= 0) return t + h * (e - level) / (e - next);
      return t + h * std::log(e / level) / std::log(e / next);
    }
    e = next;
    t += h;
  }
  return t;
}

TEST(SettlingTime, Eq18MatchesTheScalarOdeAndThePapersNumber) {
  EXPECT_NEAR(terminal_settling_time(5, 0.5, 1.0), 0.6098, 5e-5);  // the paper: t_s = 0.609 s
  for (auto [kappa, delta, e0] : std::vector<std::tuple<double, double, double>>{{5, 0.5, 1}, {8, 0.3, 2}, {3, 0.9, 0.2}}) {
    auto s = [delta = delta](double e) { return std::sqrt(e / (e + 1 / delta)); };
    EXPECT_NEAR(terminal_settling_time(kappa, delta, e0), integrate_settling(s, kappa, e0), 1e-4) << kappa << " " << delta << " " << e0;
  }
}

// The quadrature from S alone against every closed form the library knows, to e = 0.
TEST(SettlingTime, QuadratureOfSGivesEveryClosedForm) {
  for (auto [kappa, delta, e0] : std::vector<std::tuple<double, double, double>>{{5, 0.5, 1}, {8, 0.3, 2}, {3, 0.9, 0.2}, {5, 0.5, 1e-9}}) {
    auto s = [delta = delta](double e) { return std::sqrt(e / (e + 1 / delta)); };
    const double closed = terminal_settling_time(kappa, delta, e0);
    EXPECT_NEAR(descent_time(s, kappa, e0, 0), closed, 1e-11 * closed) << kappa << " " << delta << " " << e0;
  }
  for (double p : {0.1, 0.5, 0.9, 0.99}) {
    auto s = [p](double e) { return std::pow(e, p); };
    EXPECT_NEAR(descent_time(s, 2, 1.5, 0), power_settling_time(2, p, 1.5), 1e-10 * power_settling_time(2, p, 1.5)) << p;
  }
  auto tunable = [](double e) { return 2 * std::pow(e, 0.3) + 3 * e; };
  EXPECT_NEAR(descent_time(tunable, 1.5, 1.2, 0), tunable_settling_time(1.5, 0.3, 2, 3, 1.2), 1e-11);
  // Asymptotic laws never reach 0; to a level they take ln(e0 / level) / gain, for S(e) = e.
  auto linear = [](double e) { return e; };
  EXPECT_TRUE(std::isinf(descent_time(linear, 2, 1.0, 0)));
  EXPECT_TRUE(std::isinf(descent_time([](double e) { return e * e * e; }, 2, 1.0, 0)));
  EXPECT_NEAR(descent_time(linear, 2, 1.0, 1e-6), std::log(1e6) / 2, 1e-12);
  // S vanishing on the way: e stalls there.
  EXPECT_TRUE(std::isinf(descent_time([](double e) { return e > 0.5 ? e - 0.5 : 0.0; }, 1, 1.0, 1e-3)));
  EXPECT_EQ(descent_time(linear, 2, 1e-7, 1e-6), 0.0);  // already below
  // Sign-bi-power's closed form is only a bound; the quadrature is the value.
  auto sbp = [](double e) { return 0.5 * (std::pow(e, 0.4) + std::pow(e, 2.5)); };
  EXPECT_GT(sign_bi_power_settling_bound(3, 0.4, 2.0), descent_time(sbp, 3, 2.0, 0));
  EXPECT_NEAR(descent_time(sbp, 3, 2.0, 0), integrate_settling(sbp, 3, 2.0), 1e-6);
}

// Every activation of the library, at its default parameters and at some others, and one the
// library does not have: the quadrature of its S to 0 (finite-time laws) and to a level,
// against a direct integration of the scalar design formula.
TEST(SettlingTime, EveryActivationAgreesWithTheScalarDesignFormula) {
  const BlockRegistry& registry = BlockRegistry::instance();
  std::vector<std::pair<std::string, Params>> cases;
  for (const auto& name : registry.names())
    if (registry.doc(name).family == "activations") cases.push_back({name, {}});
  cases.push_back({"power_activation", {{"p", Matrix::Constant(1, 1, 0.6)}}});
  cases.push_back({"weighted_sign_bi_power", {{"k2", Matrix::Constant(1, 1, 0.0)}, {"k3", Matrix::Constant(1, 1, 0.0)}}});
  cases.push_back({"tunable", {{"k2", Matrix::Constant(1, 1, 0.0)}}});
  cases.push_back({"saturation", {{"limit", Matrix::Constant(1, 1, 0.3)}}});
  EXPECT_GE(cases.size(), 11u + 4u);
  const double gain = 3, e0 = 1.5, level = 1e-3;
  for (const auto& [name, params] : cases) {
    auto block = registry.create(name, params);
    const auto* activation = dynamic_cast<const Activation*>(block.get());
    ASSERT_NE(activation, nullptr) << name;
    auto s = [activation](double e) { return activation->law(e); };
    const double to_level = integrate_settling(s, gain, e0, level);
    EXPECT_NEAR(descent_time(s, gain, e0, level), to_level, 1e-6 * to_level) << name;
    const double to_zero = descent_time(s, gain, e0, 0);
    if (std::isfinite(to_zero)) EXPECT_NEAR(to_zero, integrate_settling(s, gain, e0), 1e-5 * to_zero) << name;
    else EXPECT_LE(s(1e-9) / 1e-9, 1.01 * s(1e-8) / 1e-8) << name << ": asymptotic, so S(e)/e stays bounded at 0";
  }
  // A law the library does not ship: S(e) = atan(e) + e^(1/3), finite-time.
  auto own = [](double e) { return std::atan(e) + std::cbrt(e); };
  EXPECT_NEAR(descent_time(own, gain, e0, 0), integrate_settling(own, gain, e0), 1e-6);
  EXPECT_NEAR(descent_time(own, gain, e0, level), integrate_settling(own, gain, e0, level), 1e-6);
}

}  // namespace
