// Wiring: io threads, storage threads, acceptor, connections, HTTP, jobs, shutdown.
#include "server/server.h"

#include <spdlog/spdlog.h>

#include <utility>  // before Boost 1.74 Asio, whose awaitable.hpp uses std::exchange

#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>

#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

#include "client/lib/env.h"
#include "proto/error.h"
#include "server/connection.h"
#include "server/http/http_server.h"
#include "server/http/http_threads.h"
#include "server/job_runner.h"
#include "server/server_context.h"

namespace flocke::server {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace {

constexpr auto kDrainTimeout = std::chrono::seconds(10);
// After it, connections still open are closed; their handlers finish within this.
constexpr auto kCloseTimeout = std::chrono::seconds(5);
constexpr int kMaxRefusalsOpen = 64;
// The HTTP port's store threads: the API's reads, a replay holding one while it runs.
constexpr int kHttpStoreThreads = 2;

// Waits until no Connection object is left, or the deadline; true when none is.
bool wait_for_connections(const ServerContext& context,
                          std::chrono::steady_clock::time_point deadline) {
  while (context.connection_objects.load() > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return context.connection_objects.load() == 0;
}

tcp::endpoint resolve_endpoint(const Endpoint& where, const char* flag) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(where.host, ec);
  if (ec) {
    throw Error(ErrorKind::kInvalidArgument, std::string(flag) + ": '" + where.host +
                                                 "' is not an IP address (such as 127.0.0.1)");
  }
  return tcp::endpoint(address, where.port);
}

}  // namespace

struct Server::Impl {
  explicit Impl(ServerConfig config)
      : context((prepare_data_dir(config), config), server_store_options()),
        storage_threads(static_cast<std::size_t>(config.storage_threads)),
        acceptor(io),
        accept_retry(io) {}

  static void prepare_data_dir(const ServerConfig& config) {
    config.validate();
    std::error_code ec;
    std::filesystem::create_directories(config.data_dir, ec);
    if (ec) {
      throw Error(ErrorKind::kIo, "cannot create the data folder " + config.data_dir.string() +
                                      ": " + ec.message());
    }
  }

  void accept() {
    acceptor.async_accept(
        asio::make_strand(io), [this](boost::system::error_code ec, tcp::socket socket) {
          if (ec) {
            if (ec == asio::error::operation_aborted || stop_requested) return;  // shutdown
            // Out of descriptors (EMFILE) or another passing error: accepting must go on, or
            // the port would queue connections nobody ever takes.
            spdlog::warn("accept failed: {}; trying again in 100 ms", ec.message());
            accept_retry.expires_after(std::chrono::milliseconds(100));
            accept_retry.async_wait([this](const boost::system::error_code& e) {
              if (!e && !stop_requested) accept();
            });
            return;
          }
          boost::system::error_code peer_ec;
          const auto remote = socket.remote_endpoint(peer_ec);
          // Caps and budgets count by address_key: an IPv4 address or an IPv6 /64.
          const std::string address = peer_ec ? std::string("?") : address_key(remote.address());
          const std::string peer =
              peer_ec ? std::string("a client")
                      : remote.address().to_string() + ":" + std::to_string(remote.port());
          std::string refusal;
          auto place = context.connection_limits.admit(address, refusal);
          if (!place) {
            refuse(std::move(socket), address, peer, refusal);
            accept();
            return;
          }
          std::shared_ptr<ClientConnection> connection;
          if (tls) {
            auto c = std::make_shared<TlsConnection>(
                context, storage_threads, asio::ssl::stream<tcp::socket>(std::move(socket), *tls),
                std::move(place), address, peer);
            c->start();
            connection = c;
          } else {
            auto c = std::make_shared<PlainConnection>(context, storage_threads, std::move(socket),
                                                       std::move(place), address, peer);
            c->start();
            connection = c;
          }
          {
            std::lock_guard lock(connections_mutex);
            std::erase_if(connections, [](const auto& w) { return w.expired(); });
            connections.push_back(connection);
          }
          accept();
        });
  }

  // A connection over a cap: told why (on plain TCP; a TLS peer would first need a
  // handshake, which is what a flood wants) and closed. Only kMaxRefusalsOpen are told at
  // once; past them a flood is closed at once, so it cannot take descriptors by the refusal
  // either. Logged once per 10 s at most.
  void refuse(tcp::socket socket, const std::string& address, const std::string& peer,
              const std::string& why) {
    context.metrics.connections_refused.fetch_add(1, std::memory_order_relaxed);
    ++refusals_unlogged;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_refusal_log >= std::chrono::seconds(10)) {
      spdlog::warn("refused {} connection(s), the last from {}: {}", refusals_unlogged, address,
                   why);
      refusals_unlogged = 0;
      last_refusal_log = now;
    }
    if (tls || context.refusals_open.load() >= kMaxRefusalsOpen) {
      boost::system::error_code ec;
      socket.close(ec);
      return;
    }
    context.refusals_open.fetch_add(1);
    std::make_shared<PlainConnection>(context, storage_threads, std::move(socket), nullptr, address,
                                      peer)
        ->start_refused(why);
  }

  Metrics::Gauges gauges() {
    Metrics::Gauges g;
    g.live_sessions = static_cast<std::int64_t>(context.hub.attached_robots());
    g.uptime_s = context.uptime_s();
    try {
      auto reg = context.pool.acquire();
      const JobCounts jobs = count_jobs(*reg);
      g.queued_jobs = jobs.queued;
      g.running_jobs = jobs.running;
    } catch (const std::exception& e) {
      spdlog::warn("metrics: jobs unreadable: {}", e.what());
    }
    g.store_bytes = static_cast<std::int64_t>(context.store_bytes());
    g.store_checkpoints = context.pool.checkpoints();
    g.store_checkpoint_failures = context.pool.checkpoint_failures();
    return g;
  }

  void shutdown() {
    spdlog::info("shutting down: finishing requests in flight");
    asio::post(io, [this] {
      boost::system::error_code ec;
      acceptor.close(ec);
      accept_retry.cancel();
    });
    if (http) asio::post(http_threads.io(), [this] { http->close(); });
    std::vector<std::weak_ptr<ClientConnection>> open;
    {
      std::lock_guard lock(connections_mutex);
      open.swap(connections);
    }
    for (auto& w : open) {
      if (auto c = w.lock()) c->drain();
    }
    // Every connection must be gone while io still runs: a handler still holding one when
    // io stops would end it after the context it uses.
    if (!wait_for_connections(context, std::chrono::steady_clock::now() + kDrainTimeout)) {
      spdlog::warn("{} connections did not finish within {} s; closing them",
                   context.connection_objects.load(), kDrainTimeout.count());
      for (auto& w : open) {
        if (auto c = w.lock()) c->close();
      }
      if (!wait_for_connections(context, std::chrono::steady_clock::now() + kCloseTimeout))
        spdlog::error("{} connections still open after closing them",
                      context.connection_objects.load());
    }
    // The dashboards' connections hold the context too: gone before it is.
    const auto http_deadline = std::chrono::steady_clock::now() + kCloseTimeout;
    while (
        (context.metrics.http_connections.load() > 0 || context.metrics.live_sockets.load() > 0) &&
        std::chrono::steady_clock::now() < http_deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    http_threads.stop();
    if (jobs) jobs->stop();
    context.ingest.stop();
    storage_threads.join();
    try {
      auto reg = context.pool.acquire();
      const int interrupted = reg->sessions().interrupt_live();
      if (interrupted > 0)
        spdlog::info("{} live sessions marked interrupted (their frames are kept)", interrupted);
    } catch (const std::exception& e) {
      spdlog::error("could not mark live sessions interrupted: {}", e.what());
    }
    io.stop();
  }

  asio::io_context io;
  MemoryTrim memory_trim{io};
  ServerContext context;
  asio::thread_pool storage_threads;
  HttpThreads http_threads{kHttpStoreThreads};
  tcp::acceptor acceptor;
  asio::steady_timer accept_retry;
  std::optional<asio::ssl::context> tls;
  std::unique_ptr<HttpServer> http;
  std::unique_ptr<JobRunner> jobs;
  std::mutex connections_mutex;
  std::vector<std::weak_ptr<ClientConnection>> connections;
  std::atomic<bool> stop_requested{false};
  // Written by the accept handler only, which never runs twice at once.
  std::chrono::steady_clock::time_point last_refusal_log{};
  std::uint64_t refusals_unlogged = 0;
  std::thread shutdown_thread;
  bool created_admin = false;
};

Server::Server(ServerConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {
  Impl& s = *impl_;
  const ServerConfig& c = s.context.config;
  if (c.tls()) {
    s.tls.emplace(asio::ssl::context::tls_server);
    s.tls->set_options(asio::ssl::context::default_workarounds | asio::ssl::context::no_sslv2 |
                       asio::ssl::context::no_sslv3 | asio::ssl::context::no_tlsv1 |
                       asio::ssl::context::no_tlsv1_1);
    try {
      s.tls->use_certificate_chain_file(c.tls_cert.string());
      s.tls->use_private_key_file(c.tls_key.string(), asio::ssl::context::pem);
    } catch (const boost::system::system_error& e) {
      throw Error(ErrorKind::kInvalidArgument, "TLS: cannot use --tls-cert " + c.tls_cert.string() +
                                                   " with --tls-key " + c.tls_key.string() + ": " +
                                                   e.what());
    }
  }
  const tcp::endpoint endpoint = resolve_endpoint(c.listen, "--listen");
  boost::system::error_code ec;
  s.acceptor.open(endpoint.protocol());
  s.acceptor.set_option(tcp::acceptor::reuse_address(true));
  s.acceptor.bind(endpoint, ec);
  if (ec) {
    throw Error(ErrorKind::kUnavailable,
                "cannot listen on " + c.listen.text() + ": " + ec.message() +
                    " (another flocke-server running? pick another --listen)");
  }
  s.acceptor.listen(asio::socket_base::max_listen_connections);
  if (c.http) {
    s.http = std::make_unique<HttpServer>(
        s.http_threads.io(), s.http_threads.store(), s.context, *c.http, s.tls ? &*s.tls : nullptr,
        [&s] { return s.context.metrics.prometheus_text(s.gauges(), s.context.config); },
        [&s] {
          auto reg = s.context.pool.acquire();
          reg->brains();  // the store answers
          return std::string("ok\n");
        });
  }
  {  // the first admin, once the addresses are known to be good
    auto reg = s.context.pool.acquire();
    if (reg->accounts().list().empty()) {
      const std::string token =
          reg->accounts().add("admin", storage::PrincipalKind::kUser, storage::Role::kAdmin);
      // Readable by the owner only, durably, replacing any old file.
      client::Env::standard().write_file_durably(admin_token_file(), token + "\n", 0600);
      s.created_admin = true;
      spdlog::info("first start: created user 'admin'; its token is in {} (mode 0600)",
                   admin_token_file().string());
    }
  }
  s.context.memory_trim = &s.memory_trim;
  s.jobs = std::make_unique<JobRunner>(s.context, c.workers);
  s.context.jobs = s.jobs.get();
  s.accept();
}

Server::~Server() {
  if (impl_->shutdown_thread.joinable()) impl_->shutdown_thread.join();
  if (impl_->jobs) impl_->jobs->stop();
  impl_->context.jobs = nullptr;
}

std::uint16_t Server::port() const { return impl_->acceptor.local_endpoint().port(); }

std::optional<std::uint16_t> Server::http_port() const {
  if (!impl_->http) return std::nullopt;
  return impl_->http->port();
}

std::filesystem::path Server::admin_token_file() const {
  return impl_->context.config.data_dir / "admin.token";
}

bool Server::created_admin() const { return impl_->created_admin; }

void Server::run(bool handle_signals) {
  Impl& s = *impl_;
  std::optional<asio::signal_set> signals;
  if (handle_signals) {
    signals.emplace(s.io, SIGTERM, SIGINT);
    signals->async_wait([this](const boost::system::error_code& ec, int signal) {
      if (ec) return;
      spdlog::info("{} received", signal == SIGTERM ? "SIGTERM" : "SIGINT");
      stop();
    });
  }
  spdlog::info(
      "flocke-server {} listening on {}:{}{}{}, data in {}", FLOCKE_VERSION,
      s.context.config.listen.host, port(), s.tls ? " (TLS)" : "",
      s.http ? ", HTTP on " + s.context.config.http->host + ":" + std::to_string(s.http->port())
             : std::string(),
      s.context.config.data_dir.string());
  auto guard = asio::make_work_guard(s.io);
  std::vector<std::thread> threads;
  for (int i = 1; i < s.context.config.io_threads; ++i) threads.emplace_back([&s] { s.io.run(); });
  s.http_threads.start();
  s.io.run();
  for (auto& t : threads) t.join();
  if (s.shutdown_thread.joinable()) s.shutdown_thread.join();
  spdlog::info("flocke-server stopped");
}

void Server::stop() {
  if (impl_->stop_requested.exchange(true)) return;
  impl_->shutdown_thread = std::thread([this] { impl_->shutdown(); });
}

}  // namespace flocke::server
