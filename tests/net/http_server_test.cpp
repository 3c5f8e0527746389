// The console's HTTP server in process: answers, keep-alive and pipelining, the urgent lane
// ahead of busy workers, idle crowds that hold nothing, the timeouts, the connection limit,
// event streams, and a handler that throws. Bounds here are liveness bounds (seconds), not
// timing goals: the E-STOP's latency under load is bench/console_load_bench's.
#include "planegrip/net/http_server.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace planegrip::net {
namespace {

std::map<int, std::string>& Leftovers() {
  static std::map<int, std::string> leftovers;
  return leftovers;
}

int Connect(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  Leftovers().erase(fd);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval timeout{10, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

void Send(int fd, const std::string& bytes) {
  ASSERT_EQ(send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL), static_cast<ssize_t>(bytes.size()));
}

// One answer from `fd` (its head and Content-Length bytes of body); "" when the connection
// ends or 10 s pass first. What came after it (the next pipelined answer) is kept for the
// next call on the same descriptor.
std::string ReadAnswer(int fd) {
  std::map<int, std::string>& after = Leftovers();
  std::string text = std::move(after[fd]);
  after.erase(fd);
  char buffer[4096];
  for (;;) {
    const size_t end = text.find("\r\n\r\n");
    if (end != std::string::npos) {
      const size_t at = text.find("Content-Length: ");
      const size_t length = at < end ? std::stoul(text.substr(at + 16)) : 0;
      if (text.size() >= end + 4 + length) {
        if (text.size() > end + 4 + length) after[fd] = text.substr(end + 4 + length);
        return text.substr(0, end + 4 + length);
      }
    }
    const ssize_t n = recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) return "";
    text.append(buffer, static_cast<size_t>(n));
  }
}

// Whether the server has closed `fd` (reads to its end within `ms`).
bool ClosedWithin(int fd, int ms) {
  pollfd p{fd, POLLIN, 0};
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  char buffer[4096];
  while (std::chrono::steady_clock::now() < until) {
    if (poll(&p, 1, 50) == 1) {
      const ssize_t n = recv(fd, buffer, sizeof buffer, MSG_DONTWAIT);
      if (n == 0) return true;
      if (n < 0 && errno != EAGAIN) return true;
    }
  }
  return false;
}

// Waits (up to 2 s) while `pending`: a liveness bound for what the server's own thread does.
template <typename Pending>
void WaitWhile(Pending pending) {
  for (int i = 0; i < 200 && pending(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

int Status(const std::string& answer) {
  return answer.rfind("HTTP/1.1 ", 0) == 0 ? std::stoi(answer.substr(9, 3)) : 0;
}

std::string Get(const std::string& path, const std::string& extra = "") {
  return "GET " + path + " HTTP/1.1\r\nHost: t\r\n" + extra + "\r\n";
}

// A handler that answers "/echo" with the path, blocks "/slow" until released, opens a stream
// on "/stream", and throws on "/throw".
struct Fixture {
  std::mutex mutex;
  std::condition_variable released_cv;
  bool released = false;
  std::atomic<int> slow_started{0};
  HttpServer* server = nullptr;

  HttpResponse Handle(const HttpRequest& r) {
    HttpResponse out;
    if (r.path == "/slow") {
      ++slow_started;
      std::unique_lock<std::mutex> lock(mutex);
      released_cv.wait(lock, [&] { return released; });
    }
    if (r.path == "/throw") throw std::runtime_error("on purpose");
    if (r.path == "/stream") {
      out.stream_id = server->OpenStream();
      if (out.stream_id < 0) out.status = 503;
      out.body = out.stream_id < 0 ? "" : "data: first\n\n";
      return out;
    }
    out.body = r.path + ":" + r.body;
    return out;
  }
  void Release() {
    std::lock_guard<std::mutex> lock(mutex);
    released = true;
    released_cv.notify_all();
  }
};

std::unique_ptr<HttpServer> Start(Fixture* f, HttpServerConfig config = {}) {
  auto server = std::make_unique<HttpServer>(
      config, [f](const HttpRequest& r) { return f->Handle(r); },
      [](const HttpRequest& r) { return r.path == "/estop"; });
  f->server = server.get();
  return server;
}

TEST(HttpServer, AnswersKeepsTheConnectionAndTakesPipelinedRequests) {
  Fixture f;
  auto server = Start(&f);
  const int fd = Connect(server->port());
  ASSERT_GE(fd, 0);
  Send(fd, Get("/echo"));
  const std::string first = ReadAnswer(fd);
  EXPECT_EQ(Status(first), 200) << first;
  EXPECT_NE(first.find("Connection: keep-alive"), std::string::npos);
  EXPECT_NE(first.find("/echo:"), std::string::npos);
  // Two at once on the same connection, answered in order.
  Send(fd, "POST /a HTTP/1.1\r\nContent-Length: 2\r\n\r\nhiGET /b HTTP/1.1\r\n\r\n");
  EXPECT_NE(ReadAnswer(fd).find("/a:hi"), std::string::npos);
  const std::string b = ReadAnswer(fd);
  EXPECT_NE(b.find("/b:"), std::string::npos) << b;
  Send(fd, Get("/last", "Connection: close\r\n"));
  EXPECT_NE(ReadAnswer(fd).find("Connection: close"), std::string::npos);
  EXPECT_TRUE(ClosedWithin(fd, 3000));
  close(fd);
  EXPECT_EQ(server->Stats().requests, 4u);
}

TEST(HttpServer, ABadRequestIsAnsweredWithItsStatusAndClosed) {
  Fixture f;
  auto server = Start(&f);
  const int fd = Connect(server->port());
  Send(fd, "GET / HTTP/3.0\r\n\r\n");
  const std::string answer = ReadAnswer(fd);
  EXPECT_EQ(Status(answer), 505) << answer;
  EXPECT_NE(answer.find("\"error\""), std::string::npos);
  EXPECT_TRUE(ClosedWithin(fd, 3000));
  close(fd);
  // A body over the limit: refused as soon as its length is said, even while it still comes.
  const int big = Connect(server->port());
  Send(big, "POST /echo HTTP/1.1\r\nContent-Length: 5000\r\n\r\n" + std::string(3000, 'x'));
  EXPECT_EQ(Status(ReadAnswer(big)), 413);
  close(big);
}

TEST(HttpServer, AHandlerThatThrowsIsA500AndTheServerGoesOn) {
  Fixture f;
  auto server = Start(&f);
  const int fd = Connect(server->port());
  Send(fd, Get("/throw"));
  EXPECT_EQ(Status(ReadAnswer(fd)), 500);
  Send(fd, Get("/echo"));
  EXPECT_EQ(Status(ReadAnswer(fd)), 200);
  close(fd);
}

// Every worker held by a slow request: the urgent request is answered all the same.
TEST(HttpServer, AnUrgentRequestIsAnsweredWhileEveryWorkerIsBusy) {
  Fixture f;
  HttpServerConfig config;
  config.workers = 2;
  auto server = Start(&f, config);
  std::vector<int> slow;
  for (int i = 0; i < 6; ++i) {  // two held, four queued behind them
    slow.push_back(Connect(server->port()));
    Send(slow.back(), Get("/slow"));
  }
  WaitWhile([&] { return f.slow_started < 2; });
  ASSERT_EQ(f.slow_started.load(), 2);
  const int estop = Connect(server->port());
  Send(estop, "POST /estop HTTP/1.1\r\nContent-Length: 2\r\n\r\n{}");
  const std::string answer = ReadAnswer(estop);
  EXPECT_EQ(Status(answer), 200) << answer;
  EXPECT_EQ(f.slow_started.load(), 2);  // answered while the slow ones still wait
  EXPECT_EQ(server->Stats().urgent_requests, 1u);
  // An ordinary request waits its turn behind them.
  const int ordinary = Connect(server->port());
  Send(ordinary, Get("/echo"));
  pollfd p{ordinary, POLLIN, 0};
  EXPECT_EQ(poll(&p, 1, 300), 0);
  f.Release();
  for (int fd : slow) {
    EXPECT_EQ(Status(ReadAnswer(fd)), 200);
    close(fd);
  }
  EXPECT_EQ(Status(ReadAnswer(ordinary)), 200);
  close(ordinary);
  close(estop);
}

// Idle connections and half-sent requests hold no thread: with 300 open, a request is
// answered while they all stay open (CivetWeb's thread per connection answered only after
// they had timed out).
TEST(HttpServer, ThreeHundredIdleOrHalfSentConnectionsHoldNothing) {
  Fixture f;
  HttpServerConfig config;
  config.request_timeout_ms = 60000;  // they stay for the whole test
  auto server = Start(&f, config);
  std::vector<int> crowd;
  for (int i = 0; i < 300; ++i) {
    crowd.push_back(Connect(server->port()));
    ASSERT_GE(crowd.back(), 0);
    if (i % 2 == 1) Send(crowd.back(), "POST /echo HTTP/1.1\r\nContent-Le");  // half a head
  }
  WaitWhile([&] { return server->Stats().open_connections < 300; });
  const int fd = Connect(server->port());
  Send(fd, Get("/echo"));
  EXPECT_EQ(Status(ReadAnswer(fd)), 200);
  EXPECT_GE(server->Stats().open_connections, 301u);
  EXPECT_EQ(server->Stats().timed_out + server->Stats().evicted, 0u);
  close(fd);
  for (int c : crowd) close(c);
}

TEST(HttpServer, AHalfSentRequestGets408AndASilentConnectionIsClosed) {
  Fixture f;
  HttpServerConfig config;
  config.request_timeout_ms = 300;
  config.idle_timeout_ms = 300;
  auto server = Start(&f, config);
  const int half = Connect(server->port());
  const int silent = Connect(server->port());
  const int kept = Connect(server->port());
  Send(half, "GET /echo HTTP/1.1\r\nHo");
  Send(kept, Get("/echo"));
  EXPECT_EQ(Status(ReadAnswer(kept)), 200);
  const std::string late = ReadAnswer(half);
  EXPECT_EQ(Status(late), 408) << late;
  EXPECT_TRUE(ClosedWithin(silent, 3000));
  EXPECT_TRUE(ClosedWithin(kept, 3000));  // kept alive, then idle too long
  EXPECT_EQ(server->Stats().timed_out, 3u);
  for (int fd : {half, silent, kept}) close(fd);
}

TEST(HttpServer, AtTheConnectionLimitTheLongestIdleMakesRoom) {
  Fixture f;
  HttpServerConfig config;
  config.max_connections = 20;
  config.request_timeout_ms = 60000;
  auto server = Start(&f, config);
  std::vector<int> idle;
  for (int i = 0; i < 20; ++i) {
    idle.push_back(Connect(server->port()));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));  // an order of age
  }
  WaitWhile([&] { return server->Stats().open_connections < 20; });
  const int fd = Connect(server->port());
  Send(fd, Get("/echo"));
  EXPECT_EQ(Status(ReadAnswer(fd)), 200);
  EXPECT_TRUE(ClosedWithin(idle.front(), 3000));  // the oldest went
  EXPECT_FALSE(ClosedWithin(idle.back(), 200));   // the newest stayed
  EXPECT_EQ(server->Stats().evicted, 1u);
  EXPECT_LE(server->Stats().open_connections, 20u);
  close(fd);
  for (int c : idle) close(c);
}

TEST(HttpServer, AStreamGetsItsBodyThenEveryPublishedChunkInOrder) {
  Fixture f;
  HttpServerConfig config;
  config.stream_keepalive_ms = 200;
  auto server = Start(&f, config);
  std::vector<int> watchers;
  for (int i = 0; i < 3; ++i) {
    watchers.push_back(Connect(server->port()));
    Send(watchers.back(), Get("/stream"));
  }
  WaitWhile([&] { return server->Stats().open_streams < 3; });
  ASSERT_EQ(server->Stats().open_streams, 3u);
  for (int k = 0; k < 50; ++k) server->Publish("data: " + std::to_string(k) + "\n\n");
  for (int fd : watchers) {
    std::string text;
    char buffer[4096];
    while (text.find("data: 49\n\n") == std::string::npos) {
      const ssize_t n = recv(fd, buffer, sizeof buffer, 0);
      ASSERT_GT(n, 0) << text;
      text.append(buffer, static_cast<size_t>(n));
    }
    EXPECT_EQ(text.find("Content-Length"), std::string::npos);
    size_t at = text.find("data: first\n\n");
    ASSERT_NE(at, std::string::npos);
    for (int k = 0; k < 50; ++k) {
      const size_t next = text.find("data: " + std::to_string(k) + "\n\n");
      ASSERT_NE(next, std::string::npos) << k;
      EXPECT_GT(next, at) << k;
      at = next;
    }
    // Then a comment each quiet interval keeps it open.
    std::string quiet;
    while (quiet.find(": alive") == std::string::npos) {
      const ssize_t n = recv(fd, buffer, sizeof buffer, 0);
      ASSERT_GT(n, 0);
      quiet.append(buffer, static_cast<size_t>(n));
    }
  }
  close(watchers[0]);
  WaitWhile([&] { return server->Stats().open_streams > 2; });
  EXPECT_EQ(server->Stats().open_streams, 2u);
  for (size_t i = 1; i < watchers.size(); ++i) close(watchers[i]);
}

TEST(HttpServer, StreamsBeyondTheLimitAreRefusedAndOneNobodyReadsIsClosed) {
  Fixture f;
  HttpServerConfig config;
  config.max_streams = 2;
  config.max_stream_backlog_bytes = 64 << 10;
  auto server = Start(&f, config);
  const int reader = Connect(server->port());
  const int sleeper = Connect(server->port());  // never reads
  int buffer_size = 4096;
  setsockopt(sleeper, SOL_SOCKET, SO_RCVBUF, &buffer_size, sizeof buffer_size);
  Send(reader, Get("/stream"));
  Send(sleeper, Get("/stream"));
  WaitWhile([&] { return server->Stats().open_streams < 2; });
  const int third = Connect(server->port());
  Send(third, Get("/stream"));
  EXPECT_EQ(Status(ReadAnswer(third)), 503);
  close(third);
  const std::string chunk = "data: " + std::string(1000, 'x') + "\n\n";
  std::thread drain([&] {  // the reader keeps up
    char b[65536];
    while (recv(reader, b, sizeof b, 0) > 0) {
    }
  });
  for (int k = 0; k < 20000 && server->Stats().slow_streams == 0; ++k) {
    server->Publish(chunk);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  EXPECT_EQ(server->Stats().slow_streams, 1u);
  EXPECT_EQ(server->Stats().open_streams, 1u);  // the reader's stays
  shutdown(reader, SHUT_RDWR);
  drain.join();
  close(reader);
  close(sleeper);
}

TEST(HttpServer, ABusyAddressIsNamed) {
  Fixture f;
  auto server = Start(&f);
  HttpServerConfig config;
  config.port = server->port();
  try {
    HttpServer second(config, [](const HttpRequest&) { return HttpResponse{}; });
    FAIL() << "a second server listened on the same port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(config.port)),
              std::string::npos)
        << e.what();
  }
  config.host = "not-an-address";
  EXPECT_THROW(HttpServer(config, [](const HttpRequest&) { return HttpResponse{}; }),
               std::runtime_error);
}

}  // namespace
}  // namespace planegrip::net
