// Serialising an event once for all its receivers.
#include "server/event_sink.h"

namespace flocke::server {

std::shared_ptr<const SharedEvent> share_event(proto::Event event) {
  auto shared = std::make_shared<SharedEvent>();
  shared->frames = event.has_frames() ? static_cast<std::uint64_t>(event.frames().frames_size()) : 0;
  shared->ends_watch = event.has_watch_ended();
  proto::Envelope envelope;
  *envelope.mutable_event() = std::move(event);
  envelope.SerializeToString(&shared->envelope_bytes);
  return shared;
}

}  // namespace flocke::server
