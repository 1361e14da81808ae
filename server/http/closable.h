// What the HTTP server needs of each connection it opened, to end them at shutdown.
#pragma once

namespace flocke::server {

class Closable {
 public:
  virtual ~Closable() = default;
  // Safe from any thread: the close is posted to the connection's executor.
  virtual void close() = 0;
};

}  // namespace flocke::server
