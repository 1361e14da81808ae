// Where server-sent events go: a connection, seen by the parts that publish (the watch
// hub, the job runner) without their knowing about sockets. An event is serialised once,
// however many connections it goes to; deliver() is safe from any thread and never
// blocks: a droppable event is skipped when the receiver is behind.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "proto/api.pb.h"

namespace flocke::server {

// An Event as the bytes of an Envelope holding only it. A receiver frames
// [its own Envelope{request_id}][these bytes]: protobuf fields may be concatenated, so
// that is the Envelope {request_id, event}.
struct SharedEvent {
  std::string envelope_bytes;
  std::uint64_t frames = 0;  // frames it carries (a frames event), for the skip count
  bool ends_watch = false;   // watch_ended: the receiver's skip count is told before it
};
std::shared_ptr<const SharedEvent> share_event(proto::Event event);

class EventSink {
 public:
  virtual ~EventSink() = default;
  virtual void deliver(std::uint64_t request_id, std::shared_ptr<const SharedEvent> event,
                       bool droppable) = 0;
};

}  // namespace flocke::server
