// One block alone, as Drake's FixValue tests a system: the block from the registry with its
// parameters, each input fixed to a value and its time derivatives, and its outputs, output
// derivatives and state derivative read back. No language, no lowering, no sharing, no
// compiler: a block family test that uses it tests the block and nothing else.
//
//   BlockHarness h("solve");
//   h.input("M", m, {dm}).input("B", b, {db});
//   Matrix x = h.output("X"), dx = h.output("X", 1);
#pragma once

#include "core/context_wiring.hpp"
#include "core/registry.hpp"

#include <deque>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace terminus::testing {

class BlockHarness {
 public:
  explicit BlockHarness(const std::string& type, const Params& params = {}) : block_(BlockRegistry::instance().create(type, params)) {
    inputs_.resize(block_->input_count());
  }

  // Input `name` (or number) at the instant: its value, then der(u), der(u, 2), ...; orders not
  // given are zero, and the block is told so (Context::din_is_zero).
  BlockHarness& input(const std::string& name, const Matrix& value, const std::vector<Matrix>& derivatives = {}) {
    return input(port(name), value, derivatives);
  }
  BlockHarness& input(int port, const Matrix& value, const std::vector<Matrix>& derivatives = {}) {
    Fixed& f = inputs_.at(port);
    f.values.assign(1, value);
    f.values.insert(f.values.end(), derivatives.begin(), derivatives.end());
    f.sparse = false;
    wired_ = false;
    return *this;
  }
  BlockHarness& sparse_input(const std::string& name, const SparseMatrix& value, const std::vector<SparseMatrix>& derivatives = {}) {
    Fixed& f = inputs_.at(port(name));
    f.sparse_values.assign(1, value);
    f.sparse_values.insert(f.sparse_values.end(), derivatives.begin(), derivatives.end());
    f.sparse = true;
    wired_ = false;
    return *this;
  }
  BlockHarness& time(double t) {
    point_.time = t;
    return *this;
  }
  // The run's stop request, as the engine passes it while a run is watched.
  BlockHarness& interrupt(const std::atomic<bool>* flag) {
    point_.interrupt = flag;
    return *this;
  }
  // The continuous state x (all of the block's states, stacked as the engine stacks them);
  // without one, the block's own initial state.
  BlockHarness& state(const Vector& x) {
    state_ = x;
    given_state_ = true;
    wired_ = false;
    return *this;
  }

  // The rate of a discrete block (as the compiler resolves it), before its first output.
  BlockHarness& sample_time(SampleTime rate) {
    block_->resolve_sample_time(rate);
    wired_ = false;
    return *this;
  }
  // A sample hit's update (Block::update), after the block's outputs at the instant.
  BlockHarness& update() {
    evaluate(0);
    block_->update(context_);
    return *this;
  }

  // Output `name` at derivative `order`, evaluated now.
  Matrix output(const std::string& name = "", int order = 0) { return output(name.empty() ? 0 : output_port(name), order); }
  Matrix output(int port, int order = 0) {
    evaluate(order);
    return outputs_.at(port).at(order)->to_dense();
  }
  // dx/dt at the instant.
  Vector state_derivative() {
    evaluate(0);
    block_->state_derivative(context_);
    return state_derivative_;
  }
  Block& block() { return *block_; }

 private:
  struct Fixed {
    std::vector<Matrix> values;
    std::vector<SparseMatrix> sparse_values;
    bool sparse = false;
    int orders() const { return static_cast<int>(sparse ? sparse_values.size() : values.size()); }
  };

  class Query final : public ShapeQuery {
   public:
    explicit Query(const BlockHarness& h) : h_(h) {}
    Shape operator[](InputPort u) const override { return h_.input_signals_.at(u.index).at(0)->shape; }
    Shape output(OutputPort y) const override { return h_.output_shapes_.at(y.index); }
    int input_count() const override { return h_.block_->input_count(); }
    bool stalled() const override { return false; }
    bool known(InputPort) const override { return true; }
    const Block& source(InputPort, int*) const override { throw std::logic_error("a block alone has no sources"); }

   private:
    const BlockHarness& h_;
  };

  int port(const std::string& name) const {
    const int p = block_->find_input(name);
    if (p < 0) throw std::invalid_argument("the block has no input '" + name + "'");
    return p;
  }
  int output_port(const std::string& name) const {
    const int p = block_->find_output(name);
    if (p < 0) throw std::invalid_argument("the block has no output '" + name + "'");
    return p;
  }

  Signal* signal(const Shape& shape) {
    storage_.emplace_back();
    storage_.back().allocate(shape);
    return &storage_.back();
  }

  // Wires every order up to `top`, as the compiler would, then evaluates orders 0..top.
  void evaluate(int top) {
    if (top > block_->derivative_order()) throw std::invalid_argument("the block has no derivative rule of that order");
    if (!wired_ || top > wired_top_) wire(top);
    block_->output(context_);
    for (int k = 1; k <= top; ++k) block_->output_derivative(context_, k);
  }

  void wire(int top) {
    storage_.clear();
    input_signals_.assign(inputs_.size(), {});
    ContextWiring w(context_);
    w.point(&point_);
    w.inputs(block_->input_count());
    for (int u = 0; u < block_->input_count(); ++u) {
      const Fixed& f = inputs_[u];
      if (f.orders() == 0) throw std::invalid_argument("input '" + block_->input_name(u) + "' is not given");
      for (int k = 0; k <= std::max(top, f.orders() - 1); ++k) {
        const bool given = k < f.orders();
        Signal* s;
        if (f.sparse) {
          const SparseMatrix& v = f.sparse_values[given ? k : 0];
          s = signal({v.rows(), v.cols(), true});
          s->sparse = given ? v : SparseMatrix(v.rows(), v.cols());
        } else {
          const Matrix& v = f.values[given ? k : 0];
          s = signal(Shape::dense(v.rows(), v.cols()));
          if (given) s->value() = v;
        }
        input_signals_[u].push_back(s);
        w.input(u, k, s, !given);
      }
    }
    Query q(*this);
    output_shapes_.clear();
    for (int p = 0; p < block_->output_count(); ++p) output_shapes_.push_back(block_->output_shape_rule(p)(q));
    outputs_.assign(block_->output_count(), {});
    w.outputs(block_->output_count());
    for (int p = 0; p < block_->output_count(); ++p)
      for (int k = 0; k <= top; ++k) {
        outputs_[p].push_back(signal(output_shapes_[p]));
        w.output(p, k, outputs_[p].back());
      }
    Index size = 0;
    for (int s = 0; s < block_->state_count(); ++s) {
      const Shape shape = block_->state_shape_rule(s)(q);
      w.state(size, shape);
      size += shape.size();
    }
    block_->check_shapes(q);
    block_->prepare(context_);
    block_->reset();  // as at a run's start
    if (!given_state_) {
      state_ = Vector::Zero(size);
      point_.initial_state = state_.data();
      block_->initial_state(context_);
      point_.initial_state = nullptr;
    }
    if (state_.size() != size) throw std::invalid_argument("the state has " + std::to_string(size) + " elements");
    state_derivative_ = Vector::Zero(size);
    point_.state = state_.data();
    point_.state_derivative = state_derivative_.data();
    wired_ = true;
    wired_top_ = top;
  }

  std::unique_ptr<Block> block_;
  std::vector<Fixed> inputs_;
  EvaluationPoint point_;
  Context context_;
  std::deque<Signal> storage_;  // stable addresses
  std::vector<std::vector<Signal*>> input_signals_;
  std::vector<Shape> output_shapes_;
  std::vector<std::vector<Signal*>> outputs_;
  Vector state_, state_derivative_;
  bool given_state_ = false, wired_ = false;
  int wired_top_ = 0;
};

}  // namespace terminus::testing
