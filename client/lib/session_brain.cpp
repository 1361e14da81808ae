// The session's brain.
#include "client/lib/session_brain.h"

#include "core/brain_state.h"
#include "models/body_description.h"
#include "models/brain_defaults.h"

namespace flocke::client {

BrainConfig session_brain_config(const SessionBrainSpec& spec) {
  BrainChoice choice;
  choice.preset = spec.preset;
  choice.seed = spec.fresh_seed;
  choice.cpg = spec.cpg;
  return default_brain_config(body_description_by_name(spec.body), choice);
}

Brain make_session_brain(const SessionBrainSpec& spec, const proto::BrainState* start_state) {
  if (start_state == nullptr) return Brain(session_brain_config(spec));
  SessionBrainSpec loaded = spec;
  loaded.preset = start_state->topology_preset();
  loaded.fresh_seed = 1;  // a restored brain's generator continues from its state
  return restore_brain(*start_state, session_brain_config(loaded));
}

}  // namespace flocke::client
