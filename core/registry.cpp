#include "core/registry.hpp"

#include "core/error.hpp"

#include <stdexcept>

namespace terminus {

BlockRegistry& BlockRegistry::instance() {
  static BlockRegistry registry;
  return registry;
}

void BlockRegistry::add(BlockDoc doc, BlockFactory factory) {
  std::string name = doc.name;
  if (entries_.count(name)) throw std::logic_error("block type '" + name + "' registered twice");
  entries_.emplace(name, Entry{std::move(doc), std::move(factory)});
}

const BlockDoc& BlockRegistry::doc(const std::string& name) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) throw std::out_of_range("unknown block type '" + name + "'");
  return it->second.doc;
}

std::unique_ptr<Block> BlockRegistry::create(const std::string& name, const Params& params) const {
  const Entry& e = entries_.at(name);
  std::vector<std::string> known;
  for (const auto& p : e.doc.params) known.push_back(p.name);
  known.push_back(sample_time_parameter().name);
  for (const auto& [given, value] : params.values()) {
    bool found = false;
    for (const auto& k : known) found = found || k == given;
    if (!found) {
      std::string hint = closest_match(given, known);
      throw ParameterError(given, "block '" + name + "' has no parameter '" + given + "'" +
                                      did_you_mean(hint));
    }
  }
  std::unique_ptr<Block> block = e.factory(params);
  if (params.has(sample_time_parameter().name)) {
    const std::string& key = sample_time_parameter().name;
    try {
      block->declare_sample_time(SampleTime::from_parameter(params.matrix_with_infinities(key)));
    } catch (const std::invalid_argument& why) {
      throw ParameterError(key, "parameter '" + key + "': " + why.what());
    }
  }
  return block;
}

const ParamDoc& sample_time_parameter() {
  static const ParamDoc doc{"sample_time", "-1",
                            "every block's: [period, offset] or period (discrete), 0 continuous, -1 inherited from the "
                            "inputs, inf constant"};
  return doc;
}

std::vector<std::string> BlockRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [name, entry] : entries_) out.push_back(name);
  return out;
}

std::string BlockDoc::format() const {
  std::string s = name + " — " + summary + "\n";
  if (!formula.empty()) s += "  computes:   " + formula + "\n";
  if (!derivative_rule.empty()) s += "  derivative: " + derivative_rule + "\n";
  auto ports = [&](const char* title, const std::vector<PortDoc>& list) {
    if (list.empty()) return;
    s += std::string("  ") + title + "\n";
    for (const auto& p : list) s += "    " + p.name + std::string(p.name.size() < 10 ? 10 - p.name.size() : 1, ' ') + p.description + "\n";
  };
  ports("inputs:", inputs);
  ports("outputs:", outputs);
  if (!params.empty()) {
    s += "  parameters:\n";
    for (const auto& p : params) {
      std::string head = p.name + (p.default_value.empty() ? " (required)" : " = " + p.default_value);
      s += "    " + head + std::string(head.size() < 22 ? 22 - head.size() : 1, ' ') + p.description + "\n";
    }
  }
  const ParamDoc& rate = sample_time_parameter();
  s += "  and " + rate.name + " = " + rate.default_value + ": " + rate.description + "\n";
  return s;
}

namespace detail {
BlockRegistrar::BlockRegistrar(BlockDoc doc, BlockFactory factory) {
  BlockRegistry::instance().add(std::move(doc), std::move(factory));
}
}  // namespace detail

}  // namespace terminus
