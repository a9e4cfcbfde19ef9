#include "core/diagram.hpp"

#include "core/error.hpp"
#include "core/registry.hpp"

#include <map>

namespace terminus {

std::unique_ptr<Block> Diagram::create(const std::string& type, const std::string& name, const Params& params,
                                       const BlockInfo& info) const {
  const BlockRegistry& registry = BlockRegistry::instance();
  if (!registry.has(type)) {
    std::string hint = closest_match(type, registry.names());
    throw DiagramError(info.location, "unknown block type '" + type + "'" + did_you_mean(hint));
  }
  try {
    return registry.create(type, params);
  } catch (const ParameterError& e) {
    throw DiagramError(info.location, type + (name.empty() ? "" : " '" + name + "'") + ": " + e.what());
  }
}

int Diagram::add(const std::string& type, const std::string& name, const Params& params, BlockInfo info) {
  const int id = add(create(type, name, params, info), type, name, std::move(info));
  blocks_.back().params = std::make_shared<const Params>(params);
  return id;
}

int Diagram::add_preferring(const std::string& type, const std::string& wanted, const std::string& stem, const Params& params,
                            BlockInfo info) {
  std::string name = wanted;
  if (name.empty() || !claim(name)) name = claim_fresh(stem);
  std::unique_ptr<Block> block;
  try {
    block = create(type, name, params, info);
  } catch (...) {
    index_.erase(name);
    throw;
  }
  const int id = append(std::move(block), type, std::move(name), std::move(info));
  blocks_.back().params = std::make_shared<const Params>(params);
  return id;
}

int Diagram::add(std::unique_ptr<Block> block, const std::string& type, const std::string& name, BlockInfo info) {
  std::string unique = name;
  if (unique.empty())
    unique = claim_fresh(type);
  else if (!claim(unique))
    throw DiagramError(info.location, "a block named '" + unique + "' already exists");
  return append(std::move(block), type, std::move(unique), std::move(info));
}

int Diagram::append(std::unique_ptr<Block> block, const std::string& type, std::string name, BlockInfo info) {
  if (info.label.empty()) info.label = name;
  DiagramBlock entry;
  entry.name = std::move(name);
  entry.type = type;
  entry.inputs.resize(block->input_count());
  entry.input_locations.resize(block->input_count());
  entry.block = std::move(block);
  entry.info = std::move(info);
  blocks_.push_back(std::move(entry));
  return size() - 1;
}

SignalRef Diagram::output(int id, const std::string& port) const {
  const DiagramBlock& b = block(id);
  if (port.empty()) {
    if (b.block->output_count() != 1)
      throw DiagramError(b.info.location, "block '" + b.name + "' has " + std::to_string(b.block->output_count()) +
                                              " outputs; name the one you mean");
    return {id, 0, 0};
  }
  int p = b.block->find_output(port);
  if (p < 0) throw DiagramError(b.info.location, "block '" + b.name + "' (" + b.type + ") has no output '" + port + "'");
  return {id, p, 0};
}

InputRef Diagram::input(int id, const std::string& port) const {
  const DiagramBlock& b = block(id);
  int p = b.block->find_input(port);
  if (p < 0) throw DiagramError(b.info.location, "block '" + b.name + "' (" + b.type + ") has no input '" + port + "'");
  return {id, p};
}

void Diagram::connect(SignalRef from, InputRef to, SourceLocation where) {
  DiagramBlock& b = block(to.block);
  if (from.block < 0 || from.block >= size() || from.port < 0 || from.port >= block(from.block).block->output_count())
    throw DiagramError(where, "connection from a port that does not exist");
  if (to.port < 0 || to.port >= b.block->input_count())
    throw DiagramError(where, "connection to a port that block '" + b.name + "' does not have");
  if (b.inputs[to.port])
    throw DiagramError(where, "input '" + b.block->input_name(to.port) + "' of block '" + b.name + "' is connected twice");
  b.inputs[to.port] = from;
  b.input_locations[to.port] = std::move(where);
}

void Diagram::log(const std::string& name, SignalRef signal, SourceLocation where) {
  if (!logged_names_.insert(name).second) throw DiagramError(where, "signal '" + name + "' is logged twice");
  logs_.push_back({name, signal, std::move(where)});
}

int Diagram::find(const std::string& name) const {
  const auto it = index_.find(name);
  return it == index_.end() ? -1 : it->second;
}

void Diagram::reserve(int blocks) {
  blocks_.reserve(static_cast<size_t>(blocks));
  index_.reserve(static_cast<size_t>(blocks));
}

std::string Diagram::fresh_name(const std::string& stem) {
  std::string name;
  do name = stem + "#" + std::to_string(++invented_);
  while (index_.count(name));
  return name;
}

std::string Diagram::claim_fresh(const std::string& stem) {
  std::string name;
  do name = stem + "#" + std::to_string(++invented_);
  while (!claim(name));
  return name;
}

std::string Diagram::signal_name(SignalRef s) const {
  const DiagramBlock& b = block(s.block);
  std::string n = b.info.label;
  if (b.block->output_count() > 1) n += "." + b.block->output_name(s.port);
  for (int k = 0; k < s.order; ++k) n = "der(" + n + ")";
  return n;
}

std::string Diagram::user_name(int id) const {
  for (const auto& l : logs_)
    if (l.signal == SignalRef{id, 0, 0}) return l.name;
  return block(id).name;
}

std::vector<char> Diagram::between(SignalRef x, int f) const {
  const Diagram& d = *this;
  const int n = d.size();
  std::vector<std::vector<int>> consumers(static_cast<size_t>(n));
  for (int c = 0; c < n; ++c)
    for (const auto& in : d.block(c).inputs)
      if (in) consumers[static_cast<size_t>(in->block)].push_back(c);
  auto feeds = [&](int c, auto&& reads) {
    const DiagramBlock& e = d.block(c);
    for (int u = 0; u < e.block->input_count(); ++u)
      if (e.inputs[u] && e.block->feedthrough(u) == Feedthrough::direct && reads(*e.inputs[u])) return true;
    return false;
  };
  std::vector<char> after(static_cast<size_t>(n), 0), before(static_cast<size_t>(n), 0);
  std::vector<int> work;
  auto reach = [&](int c) {
    if (!after[static_cast<size_t>(c)] && c != x.block &&
        feeds(c, [&](SignalRef s) { return (s.block == x.block && s.port == x.port) || after[static_cast<size_t>(s.block)]; })) {
      after[static_cast<size_t>(c)] = 1;
      work.push_back(c);
    }
  };
  for (int c : consumers[static_cast<size_t>(x.block)]) reach(c);
  while (!work.empty()) {
    const int b = work.back();
    work.pop_back();
    for (int c : consumers[static_cast<size_t>(b)]) reach(c);
  }
  work = {f};
  before[static_cast<size_t>(f)] = 1;
  while (!work.empty()) {
    const DiagramBlock& e = d.block(work.back());
    work.pop_back();
    for (int u = 0; u < e.block->input_count(); ++u)
      if (e.inputs[u] && e.block->feedthrough(u) == Feedthrough::direct && !before[static_cast<size_t>(e.inputs[u]->block)]) {
        before[static_cast<size_t>(e.inputs[u]->block)] = 1;
        work.push_back(e.inputs[u]->block);
      }
  }
  for (int b = 0; b < n; ++b) after[static_cast<size_t>(b)] = after[static_cast<size_t>(b)] && before[static_cast<size_t>(b)];
  return after;
}


namespace {

struct NotYet {};  // a shape rule asked for a shape not had (yet)

// Reads the shapes found so far; the blocks are visited upstream first.
class ShapesSoFar final : public ShapeQuery {
 public:
  using Known = std::map<std::pair<int, int>, Shape>;
  ShapesSoFar(const Diagram& d, const Known& known, int block) : d_(d), known_(known), block_(block) {}
  Shape operator[](InputPort u) const override {
    const auto& in = d_.block(block_).inputs.at(static_cast<size_t>(u.index));
    if (!in) throw NotYet{};
    return find(in->block, in->port);
  }
  bool known(InputPort u) const override {
    const auto& in = d_.block(block_).inputs.at(static_cast<size_t>(u.index));
    return in && known_.count({in->block, in->port});
  }
  Shape output(OutputPort y) const override { return find(block_, y.index); }
  int input_count() const override { return d_.block(block_).block->input_count(); }
  bool stalled() const override { return false; }
  const Block& source(InputPort u, int* order) const override {
    const auto& in = d_.block(block_).inputs.at(static_cast<size_t>(u.index));
    if (!in) throw NotYet{};
    if (order) *order = in->order;
    return *d_.block(in->block).block;
  }

 private:
  Shape find(int block, int port) const {
    auto it = known_.find({block, port});
    if (it == known_.end()) throw NotYet{};
    return it->second;
  }
  const Diagram& d_;
  const Known& known_;
  int block_;
};

}  // namespace

std::optional<Shape> Diagram::shape_so_far(SignalRef s) const {
  // The blocks upstream of s, each after those it reads (an iterative depth-first search, so
  // a chain of 10^5 blocks takes no deep stack); a loop's back edge is left unread.
  std::vector<int> order;
  std::map<int, char> state;  // 1 on the stack, 2 done
  std::vector<std::pair<int, int>> stack{{s.block, 0}};
  state[s.block] = 1;
  while (!stack.empty()) {
    auto& [b, next] = stack.back();
    const DiagramBlock& e = block(b);
    if (next < static_cast<int>(e.inputs.size())) {
      const auto& in = e.inputs[static_cast<size_t>(next++)];
      if (in && !state.count(in->block)) {
        state[in->block] = 1;
        stack.push_back({in->block, 0});
      }
      continue;
    }
    state[b] = 2;
    order.push_back(b);
    stack.pop_back();
  }
  ShapesSoFar::Known known;
  for (int b : order)
    for (int p = 0; p < block(b).block->output_count(); ++p) {
      try {
        known[{b, p}] = block(b).block->output_shape_rule(p)(ShapesSoFar(*this, known, b));
      } catch (...) {  // not known from what is connected so far
      }
    }
  auto it = known.find({s.block, s.port});
  if (it == known.end()) return std::nullopt;
  return it->second;
}

}  // namespace terminus
