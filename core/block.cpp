#include "core/block.hpp"

#include "core/error.hpp"

namespace terminus {

void Block::output_derivative(const Context&, int order) {
  throw std::logic_error("output_derivative of order " + std::to_string(order) + " called on a block without that rule");
}

int Block::find_input(const std::string& name) const {
  for (int i = 0; i < input_count(); ++i)
    if (inputs_[i].name == name) return i;
  return -1;
}

int Block::find_output(const std::string& name) const {
  for (int i = 0; i < output_count(); ++i)
    if (outputs_[i].name == name) return i;
  return -1;
}

InputPort Block::declare_input(std::string name, Feedthrough feedthrough) {
  inputs_.push_back({std::move(name), feedthrough});
  return {input_count() - 1};
}

OutputPort Block::declare_output(std::string name, ShapeRule rule) {
  outputs_.push_back({std::move(name), std::move(rule)});
  return {output_count() - 1};
}

StatePort Block::declare_state(std::string name, ShapeRule rule) {
  states_.push_back({std::move(name), std::move(rule)});
  return {state_count() - 1};
}

namespace shape_rules {
ShapeRule fixed(Shape s) {
  return [s](const ShapeQuery&) { return s; };
}
ShapeRule same_as(InputPort u) {
  return [u](const ShapeQuery& q) { return q[u]; };
}
ShapeRule dense_like(InputPort u) {
  return [u](const ShapeQuery& q) { return Shape::dense(q[u].rows, q[u].cols); };
}
}  // namespace shape_rules

void Context::check_interrupt() const {
  if (point_->interrupt && point_->interrupt->load(std::memory_order_relaxed)) throw RunInterrupted(point_->time);
}

}  // namespace terminus
