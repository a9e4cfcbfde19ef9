#include "core/sample_times.hpp"

#include <algorithm>
#include <optional>

namespace terminus {

namespace {

using Kind = SampleTime::Kind;

class RatePass {
 public:
  RatePass(Diagram& d, std::vector<Diagnostic>& errors) : d_(d), errors_(errors), rate_(d.size()) {}

  DiagramRates run() {
    for (int b = 0; b < d_.size(); ++b) rate_[b] = own_rate(b);
    propagate(false);
    propagate(true);  // what is left sits in loops of inheriting blocks: take the one rate that reaches them
    DiagramRates out;
    out.of_block.resize(d_.size());
    for (int b = 0; b < d_.size(); ++b) {
      if (!rate_[b]) {
        if (block(b).requires_discrete_rate())
          error(b, describe(b) + " inherits its sample time, but it sits in a loop of blocks that all inherit theirs; "
                                 "give it sample_time = [period, offset]");
        rate_[b] = SampleTime::constant();
      }
      out.of_block[b] = *rate_[b];
    }
    check(out.of_block);
    for (const SampleTime& s : out.of_block)
      if (s.is_discrete() && std::find(out.discrete.begin(), out.discrete.end(), s) == out.discrete.end()) out.discrete.push_back(s);
    std::sort(out.discrete.begin(), out.discrete.end());
    out.index.assign(d_.size(), -1);
    for (int b = 0; b < d_.size(); ++b) {
      if (out.of_block[b].is_discrete())
        out.index[b] = static_cast<int>(std::find(out.discrete.begin(), out.discrete.end(), out.of_block[b]) - out.discrete.begin());
      block(b).resolve_sample_time(out.of_block[b]);
    }
    return out;
  }

 private:
  Block& block(int b) { return *d_.block(b).block; }
  std::string describe(int b) { return d_.block(b).type + " '" + d_.block(b).info.label + "'"; }
  std::string where(int b) {
    const auto& at = d_.block(b).info.location;
    return describe(b) + (at.known() ? " at " + at.file_line() : std::string());
  }
  void error(int b, std::string message, std::vector<std::string> notes = {}) {
    errors_.push_back({d_.block(b).info.location, std::move(message), std::move(notes)});
  }

  // The rate a block has before propagation; none where it inherits.
  std::optional<SampleTime> own_rate(int b) {
    Block& k = block(b);
    const SampleTime given = k.declared_sample_time();
    const bool continuous_by_nature = k.state_count() > 0 || k.is_algebraic_constraint();
    if (given.kind() != Kind::inherited) {
      if (continuous_by_nature && given.kind() != Kind::continuous)
        error(b, describe(b) + " has continuous states; it cannot have the sample time " + given.str());
      else if (k.requires_discrete_rate() && !given.is_discrete())
        error(b, describe(b) + " updates at sample hits; its sample time must be discrete, not " + given.str());
      return given;
    }
    if (continuous_by_nature || k.depends_on_time()) {
      if (k.requires_discrete_rate()) {
        error(b, describe(b) + " needs a discrete sample time: give it sample_time = [period, offset]");
        return SampleTime::discrete(1);
      }
      return SampleTime::continuous();
    }
    if (k.input_count() == 0) {
      if (k.requires_discrete_rate()) error(b, describe(b) + " needs a discrete sample time: give it sample_time = [period, offset]");
      return SampleTime::constant();
    }
    return std::nullopt;
  }

  // Resolves inheriting blocks from their inputs until nothing changes. With `partial`, a block
  // some of whose inputs are still unresolved takes the one rate of those resolved.
  void propagate(bool partial) {
    for (bool changed = true; changed;) {
      changed = false;
      for (int b = 0; b < d_.size(); ++b) {
        if (rate_[b]) continue;
        if (auto r = inherit(b, partial)) {
          rate_[b] = r;
          changed = true;
          if (partial) break;  // one at a time, so that the full rule settles the rest
        }
      }
      if (partial && changed) propagate(false);
    }
  }

  std::optional<SampleTime> inherit(int b, bool partial) {
    std::vector<std::pair<SampleTime, int>> discrete;  // (rate, the input's source)
    bool unresolved = false;
    for (const auto& in : d_.block(b).inputs) {
      if (!in) continue;
      const auto& r = rate_[in->block];
      if (!r) {
        unresolved = true;
        continue;
      }
      if (r->kind() == Kind::continuous) return SampleTime::continuous();
      if (r->is_discrete() && std::none_of(discrete.begin(), discrete.end(), [&](const auto& p) { return p.first == *r; }))
        discrete.push_back({*r, in->block});
    }
    if (unresolved && !(partial && !discrete.empty())) return std::nullopt;
    if (discrete.empty()) return SampleTime::constant();
    if (discrete.size() > 1) {
      std::vector<std::string> notes;
      for (const auto& [rate, from] : discrete) notes.push_back(rate.str() + " from " + where(from));
      notes.push_back("an inheriting block takes one rate; put a rate_transition(u, sample_time = ...) on all but one input");
      error(b, describe(b) + " reads signals of " + std::to_string(discrete.size()) + " different sample times", notes);
      std::sort(discrete.begin(), discrete.end(), [](const auto& a, const auto& c) { return a.first < c.first; });
    }
    return discrete.front().first;
  }

  void check(const std::vector<SampleTime>& rates) {
    for (int b = 0; b < d_.size(); ++b) {
      const DiagramBlock& e = d_.block(b);
      if (e.block->requires_discrete_rate() && !rates[b].is_discrete() && e.block->declared_sample_time().kind() == Kind::inherited &&
          e.block->input_count() > 0 && rate_known_from_inputs(b))
        error(b, describe(b) + " inherits the sample time " + rates[b].str() + " from its inputs, but it updates at sample hits; "
                               "give it sample_time = [period, offset]");
      if (rates[b].kind() != Kind::continuous) continue;
      for (size_t u = 0; u < e.inputs.size(); ++u) {
        const auto& in = e.inputs[u];
        if (in && in->order > 0 && rates[in->block].is_discrete())
          errors_.push_back({e.input_locations[u].known() ? e.input_locations[u] : e.info.location,
                             "der() of " + describe(in->block) + ", which is " + rates[in->block].str() + ", read by " + describe(b) +
                                 ", which is continuous",
                             {"a discrete signal is constant between its hits and jumps at them: its derivative is 0 between "
                              "them and a Dirac impulse at each; only a discrete block may read der() of it"}});
      }
    }
  }
  bool rate_known_from_inputs(int b) {
    for (const auto& in : d_.block(b).inputs)
      if (in && !rate_[in->block]) return false;
    return true;
  }

  Diagram& d_;
  std::vector<Diagnostic>& errors_;
  std::vector<std::optional<SampleTime>> rate_;
};

}  // namespace

DiagramRates resolve_sample_times(Diagram& diagram, std::vector<Diagnostic>& errors) { return RatePass(diagram, errors).run(); }

}  // namespace terminus
