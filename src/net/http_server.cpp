#include "planegrip/net/http_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace planegrip::net {

using Clock = std::chrono::steady_clock;

namespace {

constexpr uint64_t kListenId = 0, kWakeId = 1;
constexpr int kDrainMs = 1000;  // reading what a client still sends after our last answer

Clock::time_point After(int ms) { return Clock::now() + std::chrono::milliseconds(ms); }

// {"error": why}: our own messages, escaped all the same.
std::string ErrorBody(const std::string& why) {
  std::string body = "{\"error\":\"";
  for (char c : why) {
    if (c == '"' || c == '\\') body += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) body += c;
  }
  return body + "\"}";
}

}  // namespace

struct HttpServer::Connection {
  enum class State {
    kReading,    // waiting for a whole request
    kHandling,   // a worker has it; nothing is read meanwhile
    kWriting,    // sending an answer
    kStreaming,  // an event stream: what is published is sent
    kDraining,   // answered and shut for writing: reading what is left, then closed
  };
  int fd = -1;
  uint64_t id = 0;
  State state = State::kReading;
  std::string in, out;
  size_t out_sent = 0;
  bool close_after = false;  // once `out` is sent
  bool peer_closed = false;  // the client shut its side (it may still read)
  bool started = false;      // bytes of the next request have come
  int stream_id = -1;
  uint32_t events = 0;              // as registered with epoll
  Clock::time_point deadline;       // reading, writing or draining: closed after
  Clock::time_point last_activity;  // the longest idle makes room at the limit
  Clock::time_point last_write;     // streams: a comment after a quiet second
};

HttpServer::HttpServer(const HttpServerConfig& config, Handler handler, UrgentTest urgent)
    : config_(config), handler_(std::move(handler)), urgent_(std::move(urgent)) {
  const std::string where = config_.host + ":" + std::to_string(config_.port);
  in_addr address{};
  if (inet_pton(AF_INET, config_.host.c_str(), &address) != 1) {
    throw std::runtime_error("cannot listen on " + where + ": not an IPv4 address");
  }
  listen_fd_ = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  const int one = 1;
  setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in bind_to{};
  bind_to.sin_family = AF_INET;
  bind_to.sin_port = htons(static_cast<uint16_t>(config_.port));
  bind_to.sin_addr = address;
  if (listen_fd_ < 0 ||
      bind(listen_fd_, reinterpret_cast<sockaddr*>(&bind_to), sizeof bind_to) != 0 ||
      listen(listen_fd_, 1024) != 0) {
    const std::string why = std::strerror(errno);
    if (listen_fd_ >= 0) close(listen_fd_);
    throw std::runtime_error("cannot listen on " + where + ": " + why);
  }
  socklen_t length = sizeof bind_to;
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&bind_to), &length);
  port_ = ntohs(bind_to.sin_port);

  rlimit files{};
  getrlimit(RLIMIT_NOFILE, &files);
  const size_t allowed =
      files.rlim_cur == RLIM_INFINITY ? 4096 : std::max<size_t>(16, files.rlim_cur - 128);
  max_connections_ =
      std::min<size_t>(config_.max_connections > 0 ? config_.max_connections : 4096, allowed);

  epoll_fd_ = epoll_create1(EPOLL_CLOEXEC);
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  spare_fd_ = open("/dev/null", O_RDONLY | O_CLOEXEC);  // given up to refuse at EMFILE
  epoll_event event{};
  event.events = EPOLLIN;
  event.data.u64 = kListenId;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &event);
  event.data.u64 = kWakeId;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &event);

  loop_ = std::thread(&HttpServer::Loop, this);
  workers_.emplace_back(&HttpServer::Work, this, true);
  for (int i = 0; i < std::max(1, config_.workers); ++i) {
    workers_.emplace_back(&HttpServer::Work, this, false);
  }
}

HttpServer::~HttpServer() { Stop(); }

void HttpServer::Stop() {
  std::call_once(stopped_, [this] {
    stop_ = true;
    Wake();
    if (loop_.joinable()) loop_.join();
    {
      std::lock_guard<std::mutex> lock(jobs_mutex_);
      jobs_ready_.notify_all();
      urgent_ready_.notify_all();
    }
    for (auto& w : workers_) w.join();
    for (auto& [id, c] : connections_) close(c->fd);
    connections_.clear();
    for (int fd : {listen_fd_, epoll_fd_, wake_fd_, spare_fd_}) {
      if (fd >= 0) close(fd);
    }
  });
}

void HttpServer::Wake() {
  const uint64_t one = 1;
  (void)!write(wake_fd_, &one, sizeof one);  // fails only when the loop is awake already
}

int HttpServer::OpenStream() {
  std::lock_guard<std::mutex> lock(streams_mutex_);
  if (streams_.size() >= config_.max_streams) return -1;
  const int id = next_stream_++;
  streams_[id] = Stream{};
  return id;
}

void HttpServer::Publish(const std::string& chunk) {
  {
    std::lock_guard<std::mutex> lock(streams_mutex_);
    for (auto& [id, s] : streams_) {
      if (s.pending.size() + chunk.size() > config_.max_stream_backlog_bytes) {
        s.overflow = true;
      } else {
        s.pending += chunk;
      }
    }
  }
  Wake();
}

HttpServerStats HttpServer::Stats() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  HttpServerStats s = stats_;
  std::lock_guard<std::mutex> streams(streams_mutex_);
  s.open_streams = streams_.size();
  return s;
}

void HttpServer::Loop() {
  std::vector<epoll_event> events(256);
  Clock::time_point checked = Clock::now();
  while (!stop_) {
    const int n = epoll_wait(epoll_fd_, events.data(), static_cast<int>(events.size()), 100);
    for (int i = 0; i < n && !stop_; ++i) {
      const uint64_t id = events[i].data.u64;
      if (id == kListenId) {
        Accept();
        continue;
      }
      if (id == kWakeId) {
        uint64_t count = 0;
        while (read(wake_fd_, &count, sizeof count) > 0) {
        }
        continue;
      }
      auto it = connections_.find(id);
      if (it == connections_.end()) continue;
      Connection* c = it->second.get();
      const uint32_t got = events[i].events;
      if (got & EPOLLIN) Read(c);
      if (connections_.count(id) != 0 && (got & EPOLLOUT)) Flush(c);
      if (connections_.count(id) != 0 && (got & (EPOLLERR | EPOLLHUP))) Close(id);
    }
    Deliver();
    // The timeouts need no finer grain than this; a busy loop (every event wakes it) does not
    // walk all its connections at each wake.
    if (Clock::now() - checked >= std::chrono::milliseconds(50)) {
      checked = Clock::now();
      CheckTimes();
    }
  }
}

void HttpServer::Accept() {
  for (;;) {
    int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      if (errno == EMFILE || errno == ENFILE) {
        if (MakeRoom()) continue;
        // Nothing to close: the spare descriptor takes the connection, to close it at once
        // (else it stays in the queue and the loop wakes for it for ever).
        if (spare_fd_ >= 0) close(spare_fd_);
        fd = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
        if (fd >= 0) close(fd);
        spare_fd_ = open("/dev/null", O_RDONLY | O_CLOEXEC);
        std::lock_guard<std::mutex> lock(stats_mutex_);
        ++stats_.refused;
        if (fd < 0) return;
        continue;
      }
      return;  // EAGAIN: all taken
    }
    if (connections_.size() >= max_connections_ && !MakeRoom()) {
      close(fd);
      std::lock_guard<std::mutex> lock(stats_mutex_);
      ++stats_.refused;
      continue;
    }
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    auto c = std::make_unique<Connection>();
    c->fd = fd;
    c->id = next_id_++;
    c->last_activity = Clock::now();
    c->deadline = After(config_.request_timeout_ms);
    epoll_event event{};
    event.events = EPOLLIN;
    event.data.u64 = c->id;
    c->events = EPOLLIN;
    if (epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &event) != 0) {
      close(fd);
      continue;
    }
    connections_.emplace(c->id, std::move(c));
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.accepted;
    stats_.open_connections = connections_.size();
  }
}

bool HttpServer::MakeRoom() {
  // The connection idle longest: one waiting for a request (none under way, no stream).
  Connection* oldest = nullptr;
  for (auto& [id, c] : connections_) {
    if (c->state != Connection::State::kReading && c->state != Connection::State::kDraining) {
      continue;
    }
    if (oldest == nullptr || c->last_activity < oldest->last_activity) oldest = c.get();
  }
  if (oldest == nullptr) return false;
  Close(oldest->id);
  std::lock_guard<std::mutex> lock(stats_mutex_);
  ++stats_.evicted;
  return true;
}

void HttpServer::Close(uint64_t id, bool timed_out) {
  auto it = connections_.find(id);
  if (it == connections_.end()) return;
  Connection* c = it->second.get();
  epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c->fd, nullptr);
  close(c->fd);
  if (c->stream_id >= 0) {
    std::lock_guard<std::mutex> lock(streams_mutex_);
    streams_.erase(c->stream_id);
  }
  connections_.erase(it);
  std::lock_guard<std::mutex> lock(stats_mutex_);
  if (timed_out) ++stats_.timed_out;
  stats_.open_connections = connections_.size();
}

void HttpServer::Watch(Connection* c) {
  using State = Connection::State;
  const uint32_t out = c->out_sent < c->out.size() ? uint32_t{EPOLLOUT} : 0u;
  uint32_t want = 0;
  switch (c->state) {
    case State::kReading:
    case State::kDraining:
      want = EPOLLIN;
      break;
    case State::kHandling:
      want = 0;
      break;
    case State::kWriting:
      want = out;
      break;
    case State::kStreaming:
      want = EPOLLIN | out;
      break;
  }
  if (want == c->events) return;
  epoll_event event{};
  event.events = want;
  event.data.u64 = c->id;
  epoll_ctl(epoll_fd_, EPOLL_CTL_MOD, c->fd, &event);
  c->events = want;
}

void HttpServer::Read(Connection* c) {
  using State = Connection::State;
  char buffer[16384];
  // Reading stops while a request is handled, so at most one request and a read's worth
  // beyond it is ever held: a bound without a limit of its own.
  const size_t bound =
      config_.limits.max_head_bytes + config_.limits.max_body_bytes + sizeof buffer;
  for (;;) {
    const ssize_t n = recv(c->fd, buffer, sizeof buffer, 0);
    if (n > 0) {
      if (c->state == State::kReading) c->in.append(buffer, static_cast<size_t>(n));
      if (c->in.size() > bound) break;
      continue;
    }
    if (n == 0) {
      c->peer_closed = true;
      break;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) break;
    Close(c->id);
    return;
  }
  if (c->state == State::kDraining || c->state == State::kStreaming) {
    if (c->peer_closed) Close(c->id);
    return;
  }
  if (c->state != State::kReading) return;
  if (!c->in.empty() && !c->started) {
    c->started = true;
    c->deadline = After(config_.request_timeout_ms);
  }
  c->last_activity = Clock::now();
  Parse(c);
}

void HttpServer::Parse(Connection* c) {
  using State = Connection::State;
  HttpRequest request;
  const HttpParse parse = ParseHttpRequest(c->in, config_.limits, &request);
  if (parse.status == HttpParse::Status::kIncomplete) {
    if (c->peer_closed) Close(c->id);  // it ended before its request did
    return;
  }
  if (parse.status == HttpParse::Status::kError) {
    HttpResponse refusal;
    refusal.status = parse.error_status;
    refusal.body = ErrorBody(parse.error);
    c->out = HttpResponseHead(refusal, false) + refusal.body;
    c->out_sent = 0;
    c->close_after = true;
    c->state = State::kWriting;
    c->deadline = After(config_.write_timeout_ms);
    Flush(c);
    return;
  }
  c->in.erase(0, parse.consumed);
  c->state = State::kHandling;
  request.keep_alive = request.keep_alive && !c->peer_closed;
  Watch(c);
  const bool urgent = urgent_ && urgent_(request);
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.requests;
    if (urgent) ++stats_.urgent_requests;
  }
  std::lock_guard<std::mutex> lock(jobs_mutex_);
  (urgent ? urgent_jobs_ : jobs_).push_back(Job{c->id, std::move(request)});
  (urgent ? urgent_ready_ : jobs_ready_).notify_one();
}

void HttpServer::Flush(Connection* c) {
  using State = Connection::State;
  while (c->out_sent < c->out.size()) {
    const ssize_t n =
        send(c->fd, c->out.data() + c->out_sent, c->out.size() - c->out_sent, MSG_NOSIGNAL);
    if (n > 0) {
      c->out_sent += static_cast<size_t>(n);
      c->deadline = After(config_.write_timeout_ms);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    Close(c->id);
    return;
  }
  if (c->out_sent < c->out.size()) {
    if (c->out_sent > (64u << 10)) {  // what is sent goes, so a long stream does not grow
      c->out.erase(0, c->out_sent);
      c->out_sent = 0;
    }
    Watch(c);
    return;
  }
  c->out.clear();
  c->out_sent = 0;
  c->last_write = Clock::now();
  if (c->state == State::kWriting) {
    if (c->close_after || c->peer_closed) {
      if (c->peer_closed) {
        Close(c->id);
        return;
      }
      // Shut for writing, then read what the client still sends before closing: a close
      // with unread bytes would reset the connection and could lose the answer.
      shutdown(c->fd, SHUT_WR);
      c->state = State::kDraining;
      c->in.clear();
      c->deadline = After(kDrainMs);
      Watch(c);
      return;
    }
    c->state = State::kReading;
    c->last_activity = Clock::now();
    c->started = !c->in.empty();
    c->deadline = After(c->started ? config_.request_timeout_ms : config_.idle_timeout_ms);
    Watch(c);
    if (c->started) Parse(c);  // a request sent behind the last one
    return;
  }
  Watch(c);
}

void HttpServer::Deliver() {
  using State = Connection::State;
  std::vector<Done> done;
  {
    std::lock_guard<std::mutex> lock(jobs_mutex_);
    done.swap(done_);
  }
  for (Done& d : done) {
    auto it = connections_.find(d.connection);
    const int stream = d.response.stream_id;
    if (it == connections_.end()) {  // the client went while it was handled
      if (stream >= 0) {
        std::lock_guard<std::mutex> lock(streams_mutex_);
        streams_.erase(stream);
      }
      continue;
    }
    Connection* c = it->second.get();
    c->out += HttpResponseHead(d.response, d.keep_alive) + d.response.body;
    if (stream >= 0) {
      std::lock_guard<std::mutex> lock(streams_mutex_);
      auto s = streams_.find(stream);
      if (s != streams_.end()) {
        s->second.connection = c->id;
        c->out += s->second.pending;
        s->second.pending.clear();
        c->stream_id = stream;
        c->state = State::kStreaming;
      }
    }
    if (c->state != State::kStreaming) {
      c->state = State::kWriting;
      c->close_after = !d.keep_alive || stream >= 0;
    }
    c->deadline = After(config_.write_timeout_ms);
    Flush(c);
  }
  // What was published since, to the streams' connections.
  std::vector<std::pair<uint64_t, std::string>> news;
  std::vector<uint64_t> overflowed;
  {
    std::lock_guard<std::mutex> lock(streams_mutex_);
    for (auto& [id, s] : streams_) {
      if (s.connection == 0) continue;
      if (s.overflow) {
        overflowed.push_back(s.connection);
      } else if (!s.pending.empty()) {
        news.emplace_back(s.connection, std::move(s.pending));
        s.pending.clear();
      }
    }
  }
  for (uint64_t id : overflowed) {
    Close(id);
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.slow_streams;
  }
  for (auto& [id, text] : news) {
    auto it = connections_.find(id);
    if (it == connections_.end()) continue;
    Connection* c = it->second.get();
    if (c->out.size() - c->out_sent + text.size() > config_.max_stream_backlog_bytes) {
      Close(id);
      std::lock_guard<std::mutex> lock(stats_mutex_);
      ++stats_.slow_streams;
      continue;
    }
    c->out += text;
    Flush(c);
  }
}

void HttpServer::CheckTimes() {
  using State = Connection::State;
  const Clock::time_point now = Clock::now();
  std::vector<uint64_t> late, quiet;
  for (auto& [id, c] : connections_) {
    switch (c->state) {
      case State::kReading:
      case State::kWriting:
      case State::kDraining:
        if (now > c->deadline) late.push_back(id);
        break;
      case State::kStreaming:
        if (c->out_sent == c->out.size() &&
            now - c->last_write > std::chrono::milliseconds(config_.stream_keepalive_ms)) {
          quiet.push_back(id);
        } else if (c->out_sent < c->out.size() && now > c->deadline) {
          late.push_back(id);  // a stream that nobody reads
        }
        break;
      case State::kHandling:
        break;
    }
  }
  for (uint64_t id : late) {
    Connection* c = connections_.at(id).get();
    if (c->state == State::kReading && c->started) {  // half a request: say so, then close
      HttpResponse late_answer;
      late_answer.status = 408;
      late_answer.body = ErrorBody("the request did not arrive whole in time");
      c->out = HttpResponseHead(late_answer, false) + late_answer.body;
      c->out_sent = 0;
      c->close_after = true;
      c->state = State::kWriting;
      c->deadline = After(config_.write_timeout_ms);
      {
        std::lock_guard<std::mutex> lock(stats_mutex_);
        ++stats_.timed_out;
      }
      Flush(c);
    } else {
      Close(id, c->state == State::kReading);
    }
  }
  for (uint64_t id : quiet) {
    auto it = connections_.find(id);
    if (it == connections_.end()) continue;
    it->second->out += ": alive\n\n";
    Flush(it->second.get());
  }
}

void HttpServer::Work(bool urgent) {
  std::deque<Job>& queue = urgent ? urgent_jobs_ : jobs_;
  std::condition_variable& ready = urgent ? urgent_ready_ : jobs_ready_;
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(jobs_mutex_);
      ready.wait(lock, [&] { return stop_.load() || !queue.empty(); });
      if (stop_) return;
      job = std::move(queue.front());
      queue.pop_front();
    }
    HttpResponse response;
    try {
      response = handler_(job.request);
    } catch (const std::exception& e) {  // never out of the worker
      std::fprintf(stderr, "planegrip serve: request %s %s failed: %s\n",
                   job.request.method.c_str(), job.request.path.c_str(), e.what());
      response = HttpResponse{};
      response.status = 500;
      response.body = ErrorBody("internal error");
    }
    {
      std::lock_guard<std::mutex> lock(jobs_mutex_);
      done_.push_back(Done{job.connection, std::move(response), job.request.keep_alive});
    }
    Wake();
  }
}

}  // namespace planegrip::net
