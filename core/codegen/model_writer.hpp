// The generated model's data and evaluation code (core/codegen/generate.hpp): a buffer per
// signal, the blocks' members, and each node's code, which the block writes through an
// Emitter (core/codegen/emitter.hpp) the writer gives it.
#pragma once

#include "core/codegen/emitter.hpp"
#include "core/compiled_diagram.hpp"
#include "core/error.hpp"

#include <map>
#include <set>
#include <string>
#include <vector>

namespace terminus {

class ModelWriter {
 public:
  explicit ModelWriter(CompiledDiagram& diagram);

  // The code of one node (the block's outputs at an order), of one stateful block's dx/dt or
  // x(0); "" and a diagnostic where the block has none. A node whose code is an earlier node's,
  // but for the names of its outputs (the same block on the same inputs: Y(1:6) twice), is not
  // written again: its outputs are the earlier node's buffers.
  std::string node(const CompiledDiagram::Node& n);
  std::string state_derivative(int block);
  std::string initial_state(int block);

  // The C++ expression of a signal's buffer (`const double*`), as the blocks read it.
  std::string buffer(SignalRef s);
  // The parameter member (of NAME_params) holding a stateful block's initial state, and its shape.
  struct InitialValue {
    std::string member;
    Shape shape;
    int block, state;
  };
  const std::vector<InitialValue>& initial_values() const { return initial_values_; }

  // Where the code being written goes: a buffer that only the derivatives' nodes on the state
  // read and write (not those on t alone, kept from one evaluation to the next, nor the outputs)
  // is a local of the evaluation, which the compiler may keep in registers.
  enum class Section { time_only, derivatives, outputs };
  void section(Section s) { section_ = s; }

  // What the nodes asked for, once all are written.
  std::string buffer_declarations() const;    // members of the model
  std::string local_declarations() const;     // locals of the evaluation of dx/dt
  std::string member_declarations() const;    // the blocks' members
  std::string constant_definitions() const;   // the folded constants, and zeros
  const std::set<std::string>& includes() const { return includes_; }
  struct Library {
    std::string package, libraries, include_dirs;
  };
  const std::vector<Library>& libraries() const { return libraries_; }
  const std::vector<Diagnostic>& problems() const { return problems_; }
  void problem(int block, const std::string& message);

  // "integrator 'X/X' (lib/znn.tdl:18:8)"
  std::string describe(int block) const { return diagram_.describe_block(block); }
  CompiledDiagram& diagram() { return diagram_; }

 private:
  class BlockEmitter;
  struct Buffer {
    std::string name;
    Index size;
    bool local = true;  // only the derivatives' nodes on the state use it
  };
  // A buffer as the code reads it: a held array by its name, an allocated one through its pointer.
  static std::string expression(const Buffer& b);
  bool held_by_model(const Buffer& b) const { return !b.local || b.size > largest_local; }
  static constexpr Index largest_local = 1 << 10;
  Section section_ = Section::derivatives;
  std::string emit(int block, const Emission& what);
  // An integrator's output, lent its state (core/shared_buffers.cpp): where in x it is.
  bool lent(SignalRef s, Index* offset = nullptr) const;

  CompiledDiagram& diagram_;
  std::map<std::tuple<int, int, int>, Buffer> buffers_;  // [block, port, order]
  // The code of each node written so far, its outputs' names replaced, and those names.
  std::map<std::string, std::vector<std::tuple<int, int, int>>> written_;
  std::map<std::tuple<int, int, int>, std::tuple<int, int, int>> same_as_;  // a node's outputs: an earlier's
  std::map<std::tuple<int, int, int>, std::string> constants_;
  Index zeros_ = 0;  // the zeros' size: the largest derivative known to be 0 that is read
  struct Member {
    std::string type, name, construct;
  };
  std::vector<Member> members_;
  std::map<std::pair<int, std::string>, std::string> member_names_;
  std::set<std::string> includes_;
  std::vector<Library> libraries_;
  std::vector<InitialValue> initial_values_;
  std::vector<Diagnostic> problems_;
  std::set<int> reported_;  // the blocks problems_ names
};

// "name" as a C++ string literal.
std::string quoted(const std::string& text);
// A C++ identifier from a signal's or block's name: "Y/X" -> "Y_X".
std::string identifier(const std::string& name);
// "Eigen::Matrix<double, 2, 2>" (fixed-size) for a small shape, "Eigen::MatrixXd" for a large one.
std::string eigen_type(const Shape& s);
// Whether eigen_type(s) is fixed-size.
bool fixed_size(const Shape& s);

}  // namespace terminus
