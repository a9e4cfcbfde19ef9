// The lowering of a parsed program into a Diagram, shared by the files of core/language/ that
// each do one part of it (see README, "The front end"):
//   statements.cpp   a file's top level: parameters, definitions, log lines, the simulate statement
//   scopes.cpp       names, forward references (feedback) and their resolution
//   parameters.cpp   parameters, --set overrides and constant values
//   expressions.cpp  operators, matrices, fields, der()
//   calls.cpp        calls: blocks, built-ins (eye, zeros, ones, norm), indexing, subsystem instances
//   emit.cpp         blocks and connections, with sharing of identical blocks and weight folding
//   loading.cpp      reading files and `use`
// Names are resolved lazily, so definitions may come in any order; a name used before its
// definition is finished (feedback) is connected once everything is lowered.
#pragma once

#include "core/language/front_end.hpp"

#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace terminus::language::detail {

struct Scope;
struct NamedOutput;

// What an expression lowers to.
struct Value {
  enum class Kind { signal, forward, multi, text, poisoned };
  Kind kind = Kind::poisoned;
  SignalRef signal;
  // forward: a name whose definition is still being lowered, with what was applied to it
  Scope* scope = nullptr;
  std::string name;
  std::vector<std::string> fields;
  int order = 0;
  // multi: the named outputs of a block or subsystem instance
  std::vector<NamedOutput> outputs;
  std::string text;
  SourceLocation location;

  static Value of(SignalRef s);
  static Value poison();
};

struct NamedOutput {
  std::string first;  // the output's name
  Value second;
};

struct Scope {
  std::string prefix;              // block-name prefix: "", "znn#1/"
  std::vector<std::string> path;   // subsystem instances, outermost first
  std::shared_ptr<const std::vector<SourceLocation>> call_sites;  // where each was called
  // hashed: a file may define 10^5 names (known_names() sorts them for suggestions)
  std::unordered_map<std::string, const Definition*> definitions;
  std::unordered_map<std::string, Value> values;
  std::unordered_set<std::string> in_progress;
  std::map<std::string, Value> inputs;
  std::map<std::string, const ParamDecl*> param_decls;
  std::map<std::string, ParamValue> params;
  std::map<std::string, std::shared_ptr<const SourceFile>> override_files;  // --set texts
  std::map<std::string, ExprPtr> override_exprs;
  std::set<std::string> params_in_progress;
  std::map<std::string, SourceLocation> param_locations;
  Scope* caller = nullptr;  // where a subsystem's parameter values are evaluated
};

struct SubsystemEntry {
  const Subsystem* subsystem;
};

// Blocks go into a target diagram: the real one, or a scratch one for a constant.
struct Target {
  Diagram* diagram = nullptr;
  int clock = -1;
  std::map<std::pair<const Scope*, std::string>, int> param_blocks;
  struct Pending {
    Value forward;
    InputRef to;
    SourceLocation where;
  };
  std::vector<Pending> pending;
  bool constant_only = false;
  // Anonymous stateless blocks by (type, parameters, inputs): `sin(3*t)` written twice is
  // one block, so it is computed (and differentiated) once.
  std::unordered_map<std::string, int> shared;
  // The 1x1 constant blocks (numbers, scalar params) and their values.
  std::map<int, double> scalar_constants;
};

class Lowerer {
 public:
  Lowerer(const LoadOptions& options, std::vector<Diagnostic>& errors) : options_(options), errors_(errors) {}
  void add_subsystems(const Program& program);
  LoadedDiagram lower(const Program& program);

 private:
  struct Abort {};  // the current definition cannot be lowered; its errors are recorded
  // ---- lowerer.cpp: errors and labels
  [[noreturn]] void fail(const SourceLocation& where, std::string message, std::vector<std::string> notes = {});
  void error(const SourceLocation& where, std::string message, std::vector<std::string> notes = {});
  // A misspelt name at `where`: the message, the closest known name (`hint`, "" for none)
  // suggested after it and offered as the fix.
  [[noreturn]] void misspelt(const SourceLocation& where, const std::string& message, const std::string& hint);
  Scope& new_scope() { return scopes_.emplace_back(); }
  static std::string text_of(const Expr& e);

  // ---- scopes.cpp: names and forward references
  void define_all(Scope& s, const std::vector<Definition>& defs);
  // Lowers every definition of a scope; a name that is only an alias of itself
  // (x = x, or a = b with b = a) is reported here, since no block would ever see it.
  void lower_definitions(Scope& s, const std::vector<Definition>& defs);
  Value lower_name(Scope& s, const std::string& name);
  std::vector<std::string> known_names(const Scope& s);
  Value resolve_name(Scope& s, const Expr& e);
  // Follows forward references to what they name; meeting a name twice is a cycle of
  // definitions with no block in between (x = x, a = b with b = a, y = y.out).
  Value resolve(Value v);
  void resolve_pending(Target& t);
  void resolve_ready_pending(Target& t);

  // ---- parameters.cpp: parameters, overrides, constants
  void apply_overrides(Scope& global);
  std::optional<ParamValue> param_value(Scope& s, const std::string& name, const SourceLocation& used_at);
  // The value of a constant expression: lowered into a scratch diagram and evaluated by its blocks.
  ParamValue constant_value(const Expr& e, Scope& s);
  Matrix constant_matrix(const Expr& e, Scope& s, const char* what);
  double constant_scalar(const Expr& e, Scope& s, const char* what);
  long constant_integer(const Expr& e, Scope& s, const char* what, long low, long high);
  Matrix range(const Expr& e, Scope& s);

  // ---- expressions.cpp
  Value lower(const Expr& e, Scope& s, const std::string& hint = "");
  Value binary(const Expr& e, Scope& s, const std::string& hint);
  Value matrix(const Expr& e, Scope& s, const std::string& hint);
  Value field(const Expr& e, Scope& s);
  Value pick(const Value& base, const std::string& field, const SourceLocation& where);
  static Value derivative(Value v, int n, const SourceLocation& where, Lowerer& self);
  // der(F, n, hold = X): the partial time derivative with X fixed (core/held_derivative.hpp).
  Value held_derivative(Scope& s, const std::string& hint, const Expr& e, const Expr& f, const Expr& held, int n);
  // rows(X), cols(X), numel(X), size(X): constants, from X's shape as its blocks give it so far.
  Value size_of(Scope& s, const std::string& f, const std::string& hint, const Expr& e, const Expr& x);
  // jacobian(F, X): d vec(F) / d vec(X) (core/signal_jacobian.hpp).
  Value jacobian(Scope& s, const std::string& hint, const Expr& e, const Expr& f, const Expr& x);
  Value core_block(Scope& s, const std::string& hint, const Expr& e, std::unique_ptr<Block> block, const std::string& type,
                   const std::vector<const Expr*>& operands);

  // ---- calls.cpp
  Value call(const Expr& e, Scope& s, const std::string& hint);
  // X(i), X(i, j), X(:, j), X(2:3, :): constant 1-based indices.
  Value index(const Expr& e, Scope& s, const std::string& hint, const std::vector<const Expr*>& subscripts);
  Value instantiate(const Subsystem& sub, const Expr& e, Scope& caller, const std::string& hint,
                    const std::vector<const Expr*>& positional, const std::vector<std::pair<std::string, const Expr*>>& named,
                    const std::vector<SourceLocation>& named_at);

  // ---- emit.cpp: blocks, connections, sharing, weight folding
  int add_block(Scope& s, const std::string& type, const std::string& hint, const Params& params, const Expr& e);
  void connect(const Value& v, InputRef to, const SourceLocation& where);
  static std::string output_list(const Value& v);
  Value block_value(int id);
  Value constant_block(Scope& s, const Matrix& m, const std::string& hint, const Expr& e);
  // A term of a sum: k*u or u*k with k a constant scalar is u, with k returned in `weight`
  // (the sum takes it as the term's weight, so `a - gain*S(E)` is one block, not two).
  Value sum_term(const Expr& e, Scope& s, double& weight);
  // A block with its operands connected in order.
  Value operation(Scope& s, const std::string& type, const std::string& hint, const Params& params, const Expr& e,
                  const std::vector<const Expr*>& operands);
  void lower_operands(Scope& s, const std::vector<const Expr*>& operands, std::vector<Value>& values, std::vector<SourceLocation>& where);
  // The block for already lowered inputs: an existing identical one if there is one.
  Value operation_on(Scope& s, const std::string& type, const std::string& hint, const Params& params, const Expr& e,
                     const std::vector<Value>& inputs, const std::vector<SourceLocation>& where);

  // ---- statements.cpp
  void log(Scope& global, const LogItem& item);
  void settings(Scope& global, const Program& program, LoadedDiagram& out);

  const LoadOptions& options_;
  std::vector<Diagnostic>& errors_;
  std::deque<Scope> scopes_;
  std::map<std::string, SubsystemEntry> subsystems_;
  std::vector<std::string> instantiating_;
  Target* target_ = nullptr;
  Target* network_ = nullptr;  // the diagram being built (target_ may be a constant's scratch one)
  // Lowers into `t` while it lives: a constant's scratch diagram, or back into the network.
  class Into {
   public:
    Into(Lowerer& l, Target* t) : l_(l), saved_(l.target_) { l.target_ = t; }
    ~Into() { l_.target_ = saved_; }
    Into(const Into&) = delete;
    Into& operator=(const Into&) = delete;

   private:
    Lowerer& l_;
    Target* saved_;
  };
  int depth_ = 0;
  std::vector<DefinedName> names_;  // with LoadOptions::record_names
};

}  // namespace terminus::language::detail
