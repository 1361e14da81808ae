// Where server-sent events go: a connection, seen by the parts that publish (the watch
// hub, the job runner) without their knowing about sockets. deliver() is safe from any
// thread and never blocks: a droppable event is skipped when the receiver is slow.
#pragma once

#include <cstdint>

#include "proto/api.pb.h"

namespace flocke::server {

class EventSink {
 public:
  virtual ~EventSink() = default;
  virtual void deliver(std::uint64_t request_id, const proto::Event& event, bool droppable) = 0;
};

}  // namespace flocke::server
