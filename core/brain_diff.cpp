// Structured differences between two BrainStates.
#include "core/brain_diff.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "proto/error.h"

namespace flocke {
namespace {

const proto::Tensor* find_tensor(const proto::BrainState& s, const std::string& name) {
  for (const proto::Tensor& t : s.tensors()) {
    if (t.name() == name) return &t;
  }
  return nullptr;
}

const proto::Tensor& tensor(const proto::BrainState& s, const std::string& name) {
  if (const proto::Tensor* t = find_tensor(s, name)) return *t;
  throw Error(ErrorKind::kInvalidArgument, "the brain state has no tensor '" + name + "'");
}

void account(WeightChange& c, float a, float b) {
  ++c.weights;
  if (a == b) return;
  const double d = std::fabs(static_cast<double>(b) - static_cast<double>(a));
  c.mean_abs_delta += d;  // a sum until finish()
  c.max_abs_delta = std::max(c.max_abs_delta, d);
  ++c.changed;
}

void finish(WeightChange& c) {
  if (c.changed) c.mean_abs_delta /= static_cast<double>(c.changed);
}

// Element by element over a tensor both states carry with the same size; optional tensors
// (a state saved before they existed) leave the change empty.
WeightChange compare_floats(const proto::BrainState& from, const proto::BrainState& to,
                            const std::string& name) {
  WeightChange c;
  const proto::Tensor* a = find_tensor(from, name);
  const proto::Tensor* b = find_tensor(to, name);
  if (!a || !b || a->floats_size() != b->floats_size()) return c;
  for (int i = 0; i < b->floats_size(); ++i) account(c, a->floats(i), b->floats(i));
  finish(c);
  return c;
}

}  // namespace

BrainDiff diff_brain_states(const proto::BrainState& from, const proto::BrainState& to) {
  if (from.topology_fingerprint() != to.topology_fingerprint() ||
      from.topology_preset() != to.topology_preset()) {
    throw Error(ErrorKind::kInvalidArgument,
                "states of different topologies (" + from.topology_preset() + ", " +
                    to.topology_preset() + ") have no weight-by-weight diff");
  }
  const Topology layout = layout_topology(preset_by_name(from.topology_preset()));
  const proto::Tensor& rows = tensor(to, "topology.row_begin");
  const proto::Tensor& post = tensor(to, "topology.post");
  const proto::Tensor& w_from = tensor(from, "topology.weight");
  const proto::Tensor& w_to = tensor(to, "topology.weight");
  const auto same_ints = [](const proto::Tensor& a, const proto::Tensor& b) {
    return a.ints_size() == b.ints_size() &&
           std::equal(a.ints().begin(), a.ints().end(), b.ints().begin());
  };
  if (!same_ints(rows, tensor(from, "topology.row_begin")) ||
      !same_ints(post, tensor(from, "topology.post"))) {
    throw Error(ErrorKind::kInvalidArgument,
                "the two states are wired differently (another seed?)");
  }
  if (w_from.floats_size() != w_to.floats_size() || w_to.floats_size() != post.ints_size() ||
      rows.ints_size() != layout.neuron_count + 1) {
    throw Error(ErrorKind::kInvalidArgument,
                "the topology tensors do not match the preset's layout");
  }

  std::map<std::pair<int, int>, WeightChange> groups;
  std::map<int, WeightChange> incoming;
  for (int pre = 0; pre < layout.neuron_count; ++pre) {
    const int source = static_cast<int>(layout.population_of(pre));
    for (auto k = rows.ints(pre); k < rows.ints(pre + 1); ++k) {
      const int i = static_cast<int>(k);
      const auto target_neuron = post.ints(i);
      if (target_neuron < 0 || target_neuron >= layout.neuron_count)
        throw Error(ErrorKind::kInvalidArgument, "a synapse targets no neuron");
      const int target = static_cast<int>(layout.population_of(static_cast<int>(target_neuron)));
      account(groups[{source, target}], w_from.floats(i), w_to.floats(i));
      account(incoming[target], w_from.floats(i), w_to.floats(i));
    }
  }
  BrainDiff diff;
  for (auto& [key, change] : groups) {
    finish(change);
    diff.synapse_groups.push_back(
        {static_cast<Population>(key.first), static_cast<Population>(key.second), change});
  }
  for (auto& [target, change] : incoming) {
    finish(change);
    diff.populations.push_back(
        {static_cast<Population>(target), static_cast<Population>(target), change});
  }
  diff.parallel_fibres = compare_floats(from, to, "cerebellum.pf_weight");
  diff.readout_imitation = compare_floats(from, to, "readout.weight");
  diff.readout_reward = compare_floats(from, to, "readout.reward_weight");
  diff.total_steps = {static_cast<double>(from.counters().total_steps()),
                      static_cast<double>(to.counters().total_steps())};
  diff.session_count = {static_cast<double>(from.counters().session_count()),
                        static_cast<double>(to.counters().session_count())};
  diff.competence = {tensor(from, "gate.competence").floats(0),
                     tensor(to, "gate.competence").floats(0)};
  diff.cpg_weight = {from.summary().cpg_weight(), to.summary().cpg_weight()};
  return diff;
}

}  // namespace flocke
