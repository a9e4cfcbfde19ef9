// What a block writes its generated code through (Block::emit, `terminus generate`).
//
// The generated model holds every signal in a buffer of its own, column-major, of the shape
// the compiler inferred; a block's code reads and writes them by the names the emitter gives.
// A block writes the same arithmetic, in the same order, as its interpreter code (or calls the
// same kernel, kernels/), so that generated code and engine give the same bits.
#pragma once

#include "core/block.hpp"

#include <string>
#include <vector>

namespace terminus {

// What a block is asked to write.
struct Emission {
  enum class Kind {
    output,            // output() (order 0) or output_derivative(order)
    state_derivative,  // state_derivative(): dx/dt into dstate()
    initial_state,     // initial_state(): x(0) into initial_state()
  };
  Kind kind = Kind::output;
  int order = 0;
};

class Emitter {
 public:
  virtual ~Emitter() = default;

  // Buffers, as C++ expressions: `const double*` for inputs and states, `double*` for outputs,
  // state derivatives and initial states; the shapes are the interpreter's.
  virtual std::string in(InputPort u, int order = 0) = 0;
  virtual std::string out(OutputPort y, int order = 0) = 0;
  virtual std::string state(StatePort s) = 0;
  virtual std::string dstate(StatePort s) = 0;
  virtual std::string initial_state(StatePort s) = 0;
  virtual Shape input_shape(InputPort u) const = 0;
  virtual Shape output_shape(OutputPort y) const = 0;
  virtual Shape state_shape(StatePort s) const = 0;
  // True when the compiler proved this derivative identically zero (Context::din_is_zero).
  virtual bool din_is_zero(InputPort u, int order = 1) const = 0;
  // The time, a `double` expression.
  virtual std::string time() const = 0;

  // One or more statements, appended to the node's code.
  virtual void line(const std::string& code) = 0;
  // A member of the model that keeps its value from one evaluation to the next (a
  // factorisation, a memo), of C++ type `type`, constructed by `construct` (such as "(9, 9)";
  // "" for the default) when the model is initialised. Returns its name; the same stem asked
  // again by the same block names the same member.
  virtual std::string member(const std::string& type, const std::string& stem, const std::string& construct = "") = 0;
  // `if (condition) fail with message`: the step stops there and returns a fault naming the block.
  virtual void fault_if(const std::string& condition, const std::string& message) = 0;
  // A header the code needs: a standard or Eigen header ("<cmath>"), or a kernel header the
  // generator ships with the code ("kernels/small_product.hpp").
  virtual void include(const std::string& header) = 0;
  // A library the code links: its CMake package and the variables or targets to link, as the
  // generated CMakeLists.txt writes them (KDL: "orocos_kdl", "${orocos_kdl_LIBRARIES}").
  virtual void link(const std::string& package, const std::string& libraries, const std::string& include_dirs = "") = 0;
};

// A C++ literal that reads back as exactly v (hexadecimal where decimal would not be short).
std::string literal(double v);
// "{a, b, ...}": the elements of m, column-major, as literals.
std::string literal_list(ConstView m);
// Code that moves elements, the copies of most blocks (index, concat, transpose, reshape):
// y[k] = u[k] for k < n; y[k] = 0; y[k] = u[from[k]]; y[to[k]] = u[k]. Contiguous runs are
// copied, a scattered map goes through a table.
std::string copy_code(const std::string& y, const std::string& u, Index n);
std::string zero_code(const std::string& y, Index n);
std::string gather_code(const std::string& y, const std::string& u, const std::vector<Index>& from);
std::string scatter_code(const std::string& y, const std::string& u, const std::vector<Index>& to);

// A buffer as the engine's dynamic-size view of it (ConstView, View: an Eigen::Map of a
// MatrixXd), for code that writes the Eigen expression the engine evaluates:
// "Eigen::Map<const Eigen::MatrixXd>(data, rows, cols)", and the writable one.
std::string matrix_view(const std::string& data, Index rows, Index cols);
std::string writable_matrix_view(const std::string& data, Index rows, Index cols);

// "terminus::kernels::" for a call into the kernels (kernels/).
inline const char* const kernel_prefix = "terminus::kernels::";

}  // namespace terminus
