// A block diagram before compilation: blocks, the connections between their ports,
// and what to log. Built by the language front end or directly from C++.
#pragma once

#include "core/block.hpp"
#include "core/params.hpp"
#include "core/source_location.hpp"

#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace terminus {

// An output port of a block, or one of its time derivatives (order > 0), as der() gives.
struct SignalRef {
  int block = -1;
  int port = 0;
  int order = 0;
  bool operator==(const SignalRef&) const = default;
};

// d/dt of a signal reference: the same port, one order higher.
inline SignalRef der(SignalRef s, int times = 1) {
  s.order += times;
  return s;
}

struct InputRef {
  int block = -1;
  int port = 0;
};

// Where a block came from, for error messages, `check` and `graph`.
struct BlockInfo {
  SourceLocation location;
  std::string label;               // what the user wrote, "A*X"; defaults to the name
  std::vector<std::string> scope;  // enclosing subsystem instances, outermost first
  // Where each of those instances was called, outermost first (shared by the instance's blocks).
  std::shared_ptr<const std::vector<SourceLocation>> call_sites;
};

struct DiagramBlock {
  std::string name;  // unique within the diagram
  std::string type;  // the registry name, or the C++ class's label for custom blocks
  std::unique_ptr<Block> block;
  BlockInfo info;
  std::vector<std::optional<SignalRef>> inputs;  // the source driving each input port
  std::vector<SourceLocation> input_locations;   // where each connection was written
  // A registry block's parameters, to build another like it (der(F, hold = X) copies the
  // blocks between X and F); empty for a block built in C++.
  std::shared_ptr<const Params> params;
};

struct LoggedSignal {
  std::string name;
  SignalRef signal;
  SourceLocation location;
};

class Diagram {
 public:
  // A block from the registry. Throws DiagramError (located by info) for unknown
  // types and bad parameters. Names must be unique; "" picks fresh_name(type).
  int add(const std::string& type, const std::string& name = "", const Params& params = {}, BlockInfo info = {});
  // A block from the registry named `wanted` if no block has that name yet, else
  // fresh_name(stem): the language's blocks, named after what they define.
  int add_preferring(const std::string& type, const std::string& wanted, const std::string& stem, const Params& params,
                     BlockInfo info);
  // A block built in C++ (a user's own block type, not in the registry).
  int add(std::unique_ptr<Block> block, const std::string& type, const std::string& name = "", BlockInfo info = {});

  // The output port named `port` of block id ("" for a block's only output).
  SignalRef output(int block, const std::string& port = "") const;
  InputRef input(int block, const std::string& port) const;
  InputRef input(int block, int port) const { return {block, port}; }

  void connect(SignalRef from, InputRef to, SourceLocation where = {});
  void log(const std::string& name, SignalRef signal, SourceLocation where = {});

  int find(const std::string& name) const;  // -1 when absent; a hash look-up
  // Room for `blocks` blocks without regrowing (a hint, not a limit).
  void reserve(int blocks);
  // A name no block has: "stem#N". The diagram is the one owner of invented names.
  std::string fresh_name(const std::string& stem);
  int size() const { return static_cast<int>(blocks_.size()); }
  const DiagramBlock& block(int id) const { return blocks_.at(id); }
  DiagramBlock& block(int id) { return blocks_.at(id); }
  const std::vector<LoggedSignal>& logs() const { return logs_; }

  // The name the user logs the block's output under (J_E, for the monitor `J` of instance X),
  // else the block's own name (X/J).
  std::string user_name(int block) const;
  // [block]: whether its value depends on signal x at the same instant (through inputs that
  // feed through) and block f's value depends on it: the blocks between x and f, f among them
  // where it depends on x at all.
  std::vector<char> between(SignalRef x, int f) const;
  // The shape of signal s from the shape rules of the blocks upstream of it, as connected so
  // far (while the language is still building the diagram): nullopt where a rule needs an
  // input that is not connected yet, or one that depends on itself.
  std::optional<Shape> shape_so_far(SignalRef s) const;
  // "E", "A.dy", "der(X)": a readable name for a signal reference.
  std::string signal_name(SignalRef s) const;

 private:
  std::unique_ptr<Block> create(const std::string& type, const std::string& name, const Params& params, const BlockInfo& info) const;
  // Claims `name` for the next block; false when a block has it.
  bool claim(const std::string& name) { return index_.try_emplace(name, size()).second; }
  std::string claim_fresh(const std::string& stem);
  int append(std::unique_ptr<Block> block, const std::string& type, std::string name, BlockInfo info);

  std::vector<DiagramBlock> blocks_;
  std::vector<LoggedSignal> logs_;
  std::unordered_map<std::string, int> index_;   // block name -> id
  std::unordered_set<std::string> logged_names_;
  long invented_ = 0;                            // the N of the last fresh_name
};

}  // namespace terminus
