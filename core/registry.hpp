// The block library's registry: every block type with its factory and its documentation.
//
// core/ never names a block type; blocks/ registers them with TERMINUS_REGISTER_BLOCK,
// and `terminus blocks` prints the same BlockDoc the registry holds.
#pragma once

#include "core/block.hpp"
#include "core/error.hpp"
#include "core/params.hpp"

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace terminus {

struct PortDoc {
  std::string name;
  std::string description;
  bool conditional = false;  // declared only for some parameter values (its description says which)
};

struct BlockDoc {
  std::string name;            // the type name used in diagrams: "gain"
  std::string summary;         // one line
  std::string formula;         // what it computes, with the paper's equation where it has one
  std::string derivative_rule; // how der() passes through it: "dy = k*du"
  std::vector<PortDoc> inputs;
  std::vector<PortDoc> outputs;
  std::vector<ParamDoc> params;
  std::string family;          // "sources", "math", "activations", ...

  std::string format() const;  // the text `terminus blocks NAME` prints
};

// The parameter every block takes besides its own: its sample time (core/sample_time.hpp).
const ParamDoc& sample_time_parameter();

using BlockFactory = std::function<std::unique_ptr<Block>(const Params&)>;

class BlockRegistry {
 public:
  static BlockRegistry& instance();

  void add(BlockDoc doc, BlockFactory factory);
  bool has(const std::string& name) const { return entries_.count(name) > 0; }
  const BlockDoc& doc(const std::string& name) const;
  // Builds a block; throws ParameterError for missing, bad or unknown parameters.
  std::unique_ptr<Block> create(const std::string& name, const Params& params) const;
  std::vector<std::string> names() const;  // sorted

 private:
  struct Entry {
    BlockDoc doc;
    BlockFactory factory;
  };
  std::map<std::string, Entry> entries_;
};

namespace detail {
struct BlockRegistrar {
  BlockRegistrar(BlockDoc doc, BlockFactory factory);
};
}  // namespace detail

#define TERMINUS_CONCAT_INNER(a, b) a##b
#define TERMINUS_CONCAT(a, b) TERMINUS_CONCAT_INNER(a, b)
// Registers a block class constructible from `const Params&` under doc.name.
#define TERMINUS_REGISTER_BLOCK(CLASS, ...)                                              \
  static const ::terminus::detail::BlockRegistrar TERMINUS_CONCAT(registrar_, __LINE__)( \
      ::terminus::BlockDoc __VA_ARGS__,                                                  \
      [](const ::terminus::Params& p) -> std::unique_ptr<::terminus::Block> { return std::make_unique<CLASS>(p); })

}  // namespace terminus
