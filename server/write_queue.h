// What a connection has yet to send, written with one gather write at a time: pieces it
// owns (replies, acks, the small head of an event), where a small piece takes the next
// small one in (a million pongs are one buffer, not a million strings), and pieces shared
// with other connections (a frame event serialised once for all its watchers). Owned by
// one connection's strand; not thread-safe.
#pragma once

#include <boost/asio/buffer.hpp>

#include <cstddef>
#include <deque>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace flocke::server {

class WriteQueue {
 public:
  void append(std::string_view bytes);
  void append(std::string&& bytes);  // a large one is kept as it is, not copied
  void append_shared(std::shared_ptr<const std::string> bytes);

  // The next bytes to write, as buffers; the pieces they point into stay put until
  // end_write(). At most one write at a time.
  const std::vector<boost::asio::const_buffer>& begin_write();
  // `written` bytes of that write went out.
  void end_write(std::size_t written);

  // Bytes the queue holds: every piece not yet sent to its last byte, whole (a reply is
  // memory until then, however much of it the kernel has taken).
  std::size_t held_bytes() const { return held_bytes_; }
  // ... of owned pieces (replies and the like, not shared events).
  std::size_t held_owned_bytes() const { return held_owned_bytes_; }
  bool empty() const { return pieces_.empty(); }

 private:
  struct Piece {
    std::string owned;
    std::shared_ptr<const std::string> shared;
    std::string_view view() const { return shared ? std::string_view(*shared) : owned; }
  };
  void push(Piece piece);

  std::deque<Piece> pieces_;
  std::size_t front_offset_ = 0;  // bytes of pieces_.front() already written
  std::size_t frozen_ = 0;        // pieces a write in flight points into
  std::size_t held_bytes_ = 0;
  std::size_t held_owned_bytes_ = 0;
  std::vector<boost::asio::const_buffer> buffers_;
};

}  // namespace flocke::server
