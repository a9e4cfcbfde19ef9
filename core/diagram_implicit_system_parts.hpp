// The parts of the diagram's implicit system (core/diagram_implicit_system.hpp) that its
// passes share: the unknowns it adds, the tangent steps, and the Jacobian's pattern and
// colouring. Private to core/diagram_implicit_system.cpp and core/jacobian_pattern.cpp.
#pragma once

#include "core/context_wiring.hpp"
#include "core/diagram_implicit_system.hpp"

#include <deque>
#include <map>
#include <memory>
#include <tuple>
#include <utility>
#include <vector>

namespace terminus {

struct DiagramImplicitSystem::Parts {
  // An activation solved for in its square-root coordinates: its output is S(phi(w)), with
  // e - phi(w) = 0. Or a linear solve's output z taken as unknowns: r - M z = 0. Or an
  // algebraic constraint's z: g = 0.
  enum class Kind { square_root, linear_solve, algebraic };
  struct Coordinates {
    Kind kind;
    const SquareRootCoordinates* map;  // square_root only
    const Signal* input;          // e, r or g
    Signal* output;               // S(phi(w)) or z
    const Signal* input_tangent;  // de along the current direction
    Signal* output_tangent;
    Index offset = 0, size = 0;   // its unknowns in w
    int block = -1;
    int node = -1;                // its place in the derivative schedule
    int input_port = 0;              // the block's input that `input` is
    const Signal* matrix = nullptr;  // M, for a linear solve
    bool subtracts_output = false;   // an algebraic constraint's g is u - z (a loop's cut)
    Matrix scratch;                  // M dz, in a sweep
  };
  // A node of dx/dt that depends on the state, in evaluation order.
  struct TangentStep {
    int block;
    int coordinates = -1;  // index into `coordinates`, or -1
    bool stateful = false;
    Context* tangent = nullptr;
  };
  std::vector<Coordinates> coordinates;
  std::vector<TangentStep> steps;
  std::vector<std::pair<int, Context*>> stateful;
  std::deque<Context> contexts;
  std::vector<std::unique_ptr<Signal>> storage;
  std::map<std::tuple<int, int, int>, Signal*> tangent_of;  // (block, port, order) -> its tangent
  EvaluationPoint point;  // state: the direction; state_derivative: the Jacobian's column
  Vector direction;
  Index size = 0;  // of w
  bool exact = true;
  std::string note;
  // J's sparsity (build_pattern), and its colouring: per colour, its unknowns and the entries
  // (row, index into the values) that its sweep gives.
  bool patterned = false;
  RowPattern pattern;
  ColouredPattern coloured;
  std::vector<char> w_marked;  // [q]: w_q is in the current sweep's direction
  Vector column;

  Signal* new_signal(const Shape& s) {
    storage.push_back(std::make_unique<Signal>());
    storage.back()->allocate(s);
    return storage.back().get();
  }
};

}  // namespace terminus
