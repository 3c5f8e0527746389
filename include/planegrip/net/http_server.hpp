#pragma once

// The console's HTTP server: one thread owns every connection (epoll, non-blocking), so an
// idle, slow or streaming connection costs a descriptor and a buffer, never a thread. Complete
// requests go to a few worker threads; the urgent ones (the emergency stop) to a thread of
// their own, ahead of any slow request. A request must arrive whole within its timeout, an
// idle connection is closed after its own, and at the connection limit the longest-idle one
// makes room: no crowd of connections keeps an E-STOP out (docs/console.md, "The server").

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "planegrip/net/http.hpp"

namespace planegrip::net {

struct HttpServerConfig {
  std::string host = "127.0.0.1";  // an IPv4 address
  int port = 0;                    // 0: any free port (HttpServer::port() says which)
  HttpLimits limits;
  int workers = 4;  // threads for the ordinary requests (the urgent lane has one more)
  /// Open connections at most; 0: what the process's descriptor limit allows (up to 4096).
  /// At the limit a new connection closes the one idle longest (no request under way).
  size_t max_connections = 0;
  size_t max_streams = 512;  // open event streams at most (503 beyond)
  /// A connection's first request, and every request from its first byte, must be whole
  /// within this (a half-sent request is closed with 408).
  int request_timeout_ms = 3000;
  int idle_timeout_ms = 5000;    // a kept-alive connection with nothing sent is closed after
  int write_timeout_ms = 10000;  // an answer that makes no progress for this long is dropped
  /// An event stream whose client reads slower than events come is closed beyond this.
  size_t max_stream_backlog_bytes = 1u << 20;
  int stream_keepalive_ms = 1000;  // a comment line on a stream after this long of nothing
};

/// What the server has done since it started (for the tests and the load benchmark).
struct HttpServerStats {
  uint64_t accepted = 0, requests = 0, urgent_requests = 0;
  uint64_t timed_out = 0;     // closed for a request not whole in time, or an idle keep-alive
  uint64_t evicted = 0;       // closed to make room at the connection limit
  uint64_t refused = 0;       // closed at once: at the limit with nothing idle to close
  uint64_t slow_streams = 0;  // streams closed for their backlog
  size_t open_connections = 0, open_streams = 0;
};

class HttpServer {
 public:
  using Handler = std::function<HttpResponse(const HttpRequest&)>;
  /// Whether a request goes to the urgent lane (it is decided on the parsed request, before
  /// any ordinary request queued ahead of it).
  using UrgentTest = std::function<bool(const HttpRequest&)>;

  /// Binds and listens (std::runtime_error naming the address when it cannot) and starts the
  /// threads. `handler` is called from the worker threads, concurrently; an exception from it
  /// is answered 500 and logged to stderr.
  HttpServer(const HttpServerConfig& config, Handler handler, UrgentTest urgent = nullptr);
  ~HttpServer();  // Stop()
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  int port() const { return port_; }

  /// A new event stream, for a handler's response (HttpResponse::stream_id); -1 when
  /// max_streams are open. What is published after this call reaches it, after the
  /// response's own body.
  int OpenStream();
  /// Sends `chunk` to every open event stream. Any thread; never blocks on a client.
  void Publish(const std::string& chunk);

  HttpServerStats Stats() const;
  /// Closes every connection and stops the threads (idempotent).
  void Stop();

 private:
  struct Connection;
  struct Job {
    uint64_t connection;
    HttpRequest request;
  };
  struct Done {
    uint64_t connection;
    HttpResponse response;
    bool keep_alive;
  };
  struct Stream {
    std::string pending;      // published, not yet handed to its connection
    uint64_t connection = 0;  // 0 until the response that opened it is sent
    bool overflow = false;
  };
  void Loop();
  void Work(bool urgent);
  void Accept();
  void Read(Connection* c);
  void Parse(Connection* c);  // a request whole in the connection's bytes: to a worker
  void Flush(Connection* c);
  void Close(uint64_t id, bool timed_out = false);
  void Watch(Connection* c);  // sets the connection's epoll events from its state
  void Deliver();             // the workers' answers and the streams' news to connections
  void CheckTimes();
  bool MakeRoom();
  void Wake();

  const HttpServerConfig config_;
  const Handler handler_;
  const UrgentTest urgent_;
  int listen_fd_ = -1, epoll_fd_ = -1, wake_fd_ = -1, spare_fd_ = -1;
  int port_ = 0;
  size_t max_connections_ = 0;
  std::atomic<bool> stop_{false};

  // The loop thread's own.
  std::unordered_map<uint64_t, std::unique_ptr<Connection>> connections_;
  uint64_t next_id_ = 2;  // 0: the listening socket, 1: the wake-up descriptor

  mutable std::mutex jobs_mutex_;
  std::condition_variable jobs_ready_, urgent_ready_;
  std::deque<Job> jobs_, urgent_jobs_;
  std::vector<Done> done_;

  mutable std::mutex streams_mutex_;
  std::map<int, Stream> streams_;
  int next_stream_ = 0;

  mutable std::mutex stats_mutex_;
  HttpServerStats stats_;

  std::thread loop_;
  std::vector<std::thread> workers_;
  std::once_flag stopped_;
};

}  // namespace planegrip::net
