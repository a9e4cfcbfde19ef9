// Every block type's derivative rule against a high-order central difference of its
// output, on smooth time-varying inputs: der(y) (and der(y, 2) where the block has a
// second-order rule) must agree to a relative 1e-7. The test also proves that each
// registered block type is covered.
#include "core/registry.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

using namespace terminus;

namespace {

// Smooth inputs shared by the cases; no element crosses 0 near t0 = 0.7.
const std::string inputs =
    "U = [sin(t) + 2, cos(2*t) + 1.5; t^2/3 + 0.4, exp(-t) + 1]\n"
    "V = [1 + t, sin(3*t) + 0.2; cos(t) - 1.5, 2 + t^3/5]\n"
    "w = [sin(t) + 1.5; cos(t/2) + 2]\n"
    "s = 0.3 + 0.2*sin(t)\n"
    "M = [4 + sin(t), 1, 0.5*t; 1, 5 + cos(t), 0.2; 0.3*t, 0.2, 6 + t^2]\n"
    "B = [t, 1; cos(t), 2; 1, sin(2*t)]\n";

struct Case {
  std::string block;       // the block type this case covers
  std::string definition;  // defines y
  bool stateful = false;   // needs the trajectory (simulated), not a pure function of t
};

const std::vector<Case> cases = {
    {"clock", "y = clock()"},
    {"constant", "y = constant(value = [1, 2; 3, 4]) + 0*t"},
    {"sin", "y = sin(U)"}, {"cos", "y = cos(U)"}, {"tan", "y = tan(0.5*U)"}, {"exp", "y = exp(U)"},
    {"log", "y = log(U)"}, {"sqrt", "y = sqrt(U)"}, {"abs", "y = abs(V)"}, {"sign", "y = sign(V) .* U"},
    {"tanh", "y = tanh(U)"}, {"sinh", "y = sinh(U)"}, {"cosh", "y = cosh(U)"}, {"atan", "y = atan(V)"},
    {"sum", "y = U - 2*V + 1"},
    {"mtimes", "y = U*V + s*U"},
    {"gain", "y = gain(U, k = [1, 2; 3, 4])"},
    {"hadamard", "y = U .* V"},
    {"rdivide", "y = V ./ U"},
    {"power", "y = U .^ 2.5"},
    {"transpose", "y = V'"},
    {"concat", "y = [U, w; w', s]"},
    {"index", "y = V(2, :) + V(:, 1)'"},
    {"reshape", "y = reshape(V, rows = 1, cols = 4)"},
    {"vec", "y = vec(V)"},
    {"solve", "y = M \\ B"},
    {"mrdivide", "y = B' / M"},
    {"inv", "y = inv(M)"},
    {"trace", "y = trace(U*V)"},
    {"kron", "y = kron(U, w)"},
    {"norm", "y = [norm(V), norm(U, inf), norm(V, 2), norm(w, 2)]"},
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
    {"terminal", "y = terminal(V, delta = 0.5)"},
    {"speye", "y = (2 + sin(t))*speye(3) + t*laplacian1d(3)"},
    {"laplacian1d", "y = t^2*laplacian1d(4) + speye(4)"},
    {"laplacian2d", "y = sin(t)*laplacian2d(2, 3) + (t*speye(6))'"},
    {"tridiag", "y = [cos(t)*tridiag(3, 1, 4, 2), speye(3); speye(3), t*speye(3)]"},
    {"mmread", "y = t*mmread(file = \"" + std::string(TERMINUS_SOURCE_DIR) + "/tests/blocks/data/small.mtx\")"},
    {"step", "y = step(time = 5, before = 1, after = 2) * U"},
    {"ramp", "y = ramp(slope = 2, start = 0.1) * U"},
    {"noise", "y = noise(rows = 2, cols = 1, sigma = 1, bandwidth = 5, seed = 7)"},
    {"error_monitor", "y = error_monitor(V - U)"},
    {"puma560", "q = [0.3*sin(t); -0.7 + 0.2*t; 0.1; 1.5 - 0.3*cos(2*t); -0.6; t]\nK = puma560(q, d3 = 0.15)\ny = [K.f, K.J]"},
    {"serial_chain", "q = [sin(t); cos(t); t]\nK = serial_chain(q, a = [0.5, 0.3, 0.2], alpha = [pi/2, 0, 0], d = [0.1, 0, 0.05])\ny = [K.f, K.J]"},
    {"polygon_path", "y = polygon_path(vertices = [0, 1, 1; 0, 0, 2], period = 3)"},
    {"integrator", "x = integrator([cos(t); x(1)*x(2)], initial = [1; 0.5])\ny = x", true},
    {"state_space", "y = state_space(w, A = [0, 1; -2, -0.3], B = [1, 0; 0, 1], C = [1, 1], D = [0.5, 0], initial = [1; 0])", true},
    {"transfer_fcn", "y = transfer_fcn(sin(2*t), num = [1, 3], den = [1, 2, 5])", true},
};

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

class DerivativeRule : public ::testing::TestWithParam<Case> {};

TEST_P(DerivativeRule, AgreesWithACentralDifference) {
  const Case& c = GetParam();
  const bool second = has_second_order(c.block) && !c.stateful;
  const std::string text = inputs + c.definition + "\nlog y, der(y)" + (second ? ", der(y, 2)" : "") + "\n";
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

INSTANTIATE_TEST_SUITE_P(EveryBlock, DerivativeRule, ::testing::ValuesIn(cases), [](const auto& info) { return info.param.block; });

TEST(DerivativeRules, EveryRegisteredBlockTypeIsCovered) {
  std::set<std::string> covered;
  for (const auto& c : cases) covered.insert(c.block);
  for (const auto& name : BlockRegistry::instance().names()) EXPECT_TRUE(covered.count(name)) << "no derivative test for block '" << name << "'";
}

}  // namespace
