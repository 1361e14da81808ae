// The connection's outgoing pieces.
#include "server/write_queue.h"

#include <algorithm>

namespace flocke::server {
namespace {
// An owned piece grows by appends only up to this, so a write never waits on a huge one
// and a large reply is never copied into it.
constexpr std::size_t kCoalesceBytes = 64 * 1024;
constexpr std::size_t kMaxBuffersPerWrite = 64;
}  // namespace

void WriteQueue::append(std::string_view bytes) {
  if (bytes.empty()) return;
  if (pieces_.size() > frozen_ && !pieces_.back().shared &&
      pieces_.back().owned.size() + bytes.size() <= kCoalesceBytes) {
    pieces_.back().owned.append(bytes);
    held_bytes_ += bytes.size();
    held_owned_bytes_ += bytes.size();
    return;
  }
  push(Piece{std::string(bytes), nullptr});
}

void WriteQueue::append(std::string&& bytes) {
  if (bytes.size() <= kCoalesceBytes) {
    append(std::string_view(bytes));
    return;
  }
  push(Piece{std::move(bytes), nullptr});
}

void WriteQueue::append_shared(std::shared_ptr<const std::string> bytes) {
  if (!bytes || bytes->empty()) return;
  push(Piece{std::string(), std::move(bytes)});
}

void WriteQueue::push(Piece piece) {
  const std::size_t size = piece.view().size();
  held_bytes_ += size;
  if (!piece.shared) held_owned_bytes_ += size;
  pieces_.push_back(std::move(piece));
}

const std::vector<boost::asio::const_buffer>& WriteQueue::begin_write() {
  buffers_.clear();
  frozen_ = std::min(pieces_.size(), kMaxBuffersPerWrite);
  for (std::size_t i = 0; i < frozen_; ++i) {
    std::string_view v = pieces_[i].view();
    if (i == 0) v.remove_prefix(front_offset_);
    buffers_.emplace_back(v.data(), v.size());
  }
  return buffers_;
}

void WriteQueue::end_write(std::size_t written) {
  while (written > 0) {
    const std::size_t size = pieces_.front().view().size();
    const std::size_t left = size - front_offset_;
    if (written < left) {
      front_offset_ += written;
      break;
    }
    written -= left;
    held_bytes_ -= size;
    if (!pieces_.front().shared) held_owned_bytes_ -= size;
    pieces_.pop_front();
    front_offset_ = 0;
  }
  frozen_ = 0;
  buffers_.clear();
}

}  // namespace flocke::server
