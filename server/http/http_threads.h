// The HTTP port's own threads, at a lower CPU priority than the rest of the server (nice
// +10): the dashboards' network work (a live socket's JSON for every frame) and store work
// (the fleet's lists, a series, a replay) yield the CPU to the wire's io threads and the
// ingest, so the robots' acknowledgements wait little for the people watching them. One
// network thread; store threads for the API (a replay holds one while it runs).
#pragma once

#include <utility>  // before Boost 1.74 Asio, whose awaitable.hpp uses std::exchange

#include <boost/asio.hpp>

#include <optional>
#include <thread>

namespace flocke::server {

class HttpThreads {
 public:
  static constexpr int kNiceIncrement = 10;

  // The store threads start now (lowered); the network thread at start().
  explicit HttpThreads(int store_threads);
  ~HttpThreads();  // stop()
  HttpThreads(const HttpThreads&) = delete;
  HttpThreads& operator=(const HttpThreads&) = delete;

  boost::asio::io_context& io() { return io_; }
  boost::asio::thread_pool& store() { return store_; }

  void start();
  // Once no HTTP connection is left: ends the network thread and joins the store threads.
  void stop();

 private:
  boost::asio::io_context io_;
  std::optional<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>> work_;
  boost::asio::thread_pool store_;
  std::thread network_;
};

}  // namespace flocke::server
