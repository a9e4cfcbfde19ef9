// Errors with the place they came from, and the CLI's exit codes.
#pragma once

#include "core/source_location.hpp"

#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

namespace terminus {

// Documented exit codes of the terminus command.
enum ExitCode : int {
  exit_success = 0,
  exit_simulation_failed = 1,  // a numerical fault or an interrupt during a run
  exit_bad_input = 2,          // bad usage, a malformed diagram, a bad parameter
  exit_internal_error = 3,     // a broken invariant in terminus itself (a bug: please report it)
};

struct Diagnostic {
  SourceLocation location;
  std::string message;
  std::vector<std::string> notes;  // extra lines, printed indented below the caret
  const char* severity = "error";  // or "note": what a diagram that compiles is told
  // A fix, where there is one: what the located text should be (a misspelt name's closest
  // match, which the message suggests). The language server offers it as a quick fix.
  std::string replacement;

  // GCC style: "file:line:col: error: message", the source line, a caret under the column.
  std::string format() const;
};

// A diagram that cannot be compiled: one or more located diagnostics. Exit code 2.
class DiagramError : public std::runtime_error {
 public:
  explicit DiagramError(std::vector<Diagnostic> diagnostics);
  DiagramError(SourceLocation where, std::string message, std::vector<std::string> notes = {});
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  std::string format() const;  // every diagnostic, each followed by a newline

 private:
  std::vector<Diagnostic> diagnostics_;
};

// A fault while simulating: names the block, the time, the value. Exit code 1.
class SimulationError : public std::runtime_error {
 public:
  // block: the name of the block the fault names (its name in the diagram, "X/dX"), where one does.
  SimulationError(double time, std::string message, std::string block = "");
  double time() const { return time_; }
  const std::string& block() const { return block_; }

 private:
  double time_;
  std::string block_;
};

// An interrupt (SIGINT, SIGTERM) seen inside a step: the run stops there, as it does between
// steps, with what it logged. Not a SimulationError, so that no solver takes it for a fault.
class RunInterrupted : public std::runtime_error {
 public:
  explicit RunInterrupted(double time);
  double time() const { return time_; }

 private:
  double time_;
};

// A fault a block reports from its evaluation; the engine adds the block's name, place and the time.
class BlockFault : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A parameter that is missing, of the wrong kind or out of range; the compiler adds the block.
class ParameterError : public std::runtime_error {
 public:
  ParameterError(std::string parameter, std::string message)
      : std::runtime_error(std::move(message)), parameter_(std::move(parameter)) {}
  const std::string& parameter() const { return parameter_; }

 private:
  std::string parameter_;
};

// Bad usage of the command line or of a setting. Exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What the terminus command prints for an exception that ended it, and its exit code:
// a DiagramError its diagnostics (2), a UsageError or std::invalid_argument "error: ..." (2),
// any other std::logic_error an internal error (3), anything else "error: ..." (1).
int describe_exception(std::exception_ptr e, std::string& message);

// Closest candidate by edit distance, for "did you mean" hints; "" when none is close.
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);
// "; did you mean 'hint'?", or "" for no hint: how a message about a misspelt name ends.
std::string did_you_mean(const std::string& hint);

}  // namespace terminus
