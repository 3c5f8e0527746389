// The console's HTTP parser: what it takes, what it refuses and with which status, and the
// query and cookie helpers.
#include "planegrip/net/http.hpp"

#include <gtest/gtest.h>

#include <string>

namespace planegrip::net {
namespace {

using Status = HttpParse::Status;
using namespace std::string_literals;

HttpParse Parse(const std::string& bytes, HttpRequest* request, HttpLimits limits = {}) {
  return ParseHttpRequest(bytes, limits, request);
}

TEST(HttpParse, TakesARequestWithHeadersAndABody) {
  const std::string raw =
      "POST /api/drive?x=1 HTTP/1.1\r\nHost: 127.0.0.1:8080\r\nContent-Type:  application/json "
      "\r\nContent-Length: 17\r\n\r\n{\"forward_m\":0.1}";
  HttpRequest r;
  const HttpParse p = Parse(raw, &r);
  ASSERT_EQ(p.status, Status::kComplete) << p.error;
  EXPECT_EQ(p.consumed, raw.size());
  EXPECT_EQ(r.method, "POST");
  EXPECT_EQ(r.target, "/api/drive?x=1");
  EXPECT_EQ(r.path, "/api/drive");
  EXPECT_EQ(r.query, "x=1");
  ASSERT_NE(r.Header("content-type"), nullptr);
  EXPECT_EQ(*r.Header("content-type"), "application/json");  // blanks around it gone
  EXPECT_EQ(*r.Header("host"), "127.0.0.1:8080");
  EXPECT_EQ(r.Header("Host"), nullptr);  // names are looked up lower-cased
  EXPECT_EQ(r.body, "{\"forward_m\":0.1}");
  EXPECT_TRUE(r.keep_alive);
}

TEST(HttpParse, WaitsForTheRestOfTheHeadAndTheBody) {
  const std::string raw = "POST /a HTTP/1.1\r\nContent-Length: 4\r\n\r\nabcd";
  for (size_t n = 0; n < raw.size(); ++n) {
    HttpRequest r;
    EXPECT_EQ(Parse(raw.substr(0, n), &r).status, Status::kIncomplete) << n;
  }
  HttpRequest r;
  EXPECT_EQ(Parse(raw, &r).status, Status::kComplete);
}

TEST(HttpParse, APipelinedRequestIsLeftForTheNextParse) {
  const std::string first = "GET /one HTTP/1.1\r\nHost: h\r\n\r\n";
  const std::string second = "GET /two HTTP/1.1\nHost: h\n\n";  // bare LF taken for CRLF
  HttpRequest r;
  const HttpParse p = Parse(first + second, &r);
  ASSERT_EQ(p.status, Status::kComplete);
  EXPECT_EQ(p.consumed, first.size());
  EXPECT_EQ(r.path, "/one");
  const HttpParse q = Parse(second, &r);
  ASSERT_EQ(q.status, Status::kComplete) << q.error;
  EXPECT_EQ(r.path, "/two");
  EXPECT_EQ(*r.Header("host"), "h");
}

TEST(HttpParse, KeepAliveFollowsTheVersionAndConnection) {
  struct Case {
    const char* raw;
    bool keep_alive;
  };
  for (const Case& c : {Case{"GET / HTTP/1.1\r\n\r\n", true},
                        Case{"GET / HTTP/1.1\r\nConnection: close\r\n\r\n", false},
                        Case{"GET / HTTP/1.1\r\nConnection: Upgrade, CLOSE\r\n\r\n", false},
                        Case{"GET / HTTP/1.0\r\n\r\n", false},
                        Case{"GET / HTTP/1.0\r\nConnection: keep-alive\r\n\r\n", true}}) {
    HttpRequest r;
    ASSERT_EQ(Parse(c.raw, &r).status, Status::kComplete) << c.raw;
    EXPECT_EQ(r.keep_alive, c.keep_alive) << c.raw;
  }
}

TEST(HttpParse, RefusesWhatItDoesNotTakeWithTheStatusToAnswer) {
  struct Case {
    std::string raw;
    int status;
  };
  const std::vector<Case> cases = {
      {"get / HTTP/1.1\r\n\r\n", 400},          // a method in lower case
      {"GET  / HTTP/1.1\r\n\r\n", 400},         // two spaces
      {"GET / HTTP/1.1 x\r\n\r\n", 400},        // three parts
      {"GET * HTTP/1.1\r\n\r\n", 400},          // not a path
      {"GET http://a/ HTTP/1.1\r\n\r\n", 400},  // absolute form: not ours
      {"GET / HTTP/2.0\r\n\r\n", 505},
      {"GET / FTP/1.0\r\n\r\n", 400},
      {"GET / HTTP/1.1\r\nX: a\0b\r\n\r\n"s, 400},  // a NUL in a value
      {"GET / HTTP/1.1\r\nX: a\x01b\r\n\r\n", 400},
      {"GET / HTTP/1.1\r\nX: a\r\n folded\r\n\r\n", 400},
      {"GET / HTTP/1.1\r\n: nameless\r\n\r\n", 400},
      {"GET / HTTP/1.1\r\nNo colon\r\n\r\n", 400},
      {"GET / HTTP/1.1\r\nBad(name): x\r\n\r\n", 400},
      {"POST / HTTP/1.1\r\nContent-Length: -1\r\n\r\n", 400},
      {"POST / HTTP/1.1\r\nContent-Length: 0x10\r\n\r\n", 400},
      {"POST / HTTP/1.1\r\nContent-Length: 99999999999999999999\r\n\r\n", 400},
      {"POST / HTTP/1.1\r\nContent-Length: 3\r\nContent-Length: 4\r\n\r\nabcd", 400},
      {"POST / HTTP/1.1\r\nContent-Length: 4097\r\n\r\n", 413},  // said: refused at once
      {"POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n", 501},
  };
  for (const Case& c : cases) {
    HttpRequest r;
    const HttpParse p = Parse(c.raw, &r);
    EXPECT_EQ(p.status, Status::kError) << c.raw;
    EXPECT_EQ(p.error_status, c.status) << c.raw << ": " << p.error;
    EXPECT_FALSE(p.error.empty());
  }
}

TEST(HttpParse, AHeadOverItsLimitIsRefusedBeforeItEnds) {
  HttpLimits limits;
  limits.max_head_bytes = 100;
  limits.max_header_fields = 3;
  HttpRequest r;
  const std::string start = "GET / HTTP/1.1\r\nX: ";
  // Exactly at the limit it is taken; a byte beyond, refused, even with no end in sight.
  std::string at = start + std::string(100 - start.size() - 3, 'a') + "\r\n\r\n";
  EXPECT_EQ(Parse(at, &r, limits).status, Status::kComplete) << at.size();
  EXPECT_EQ(Parse(start + std::string(100, 'a'), &r, limits).error_status, 431);
  EXPECT_EQ(Parse(start + std::string(100, 'a') + "\r\n\r\n", &r, limits).error_status, 431);
  EXPECT_EQ(Parse("GET / HTTP/1.1\r\nA: 1\r\nB: 2\r\nC: 3\r\n\r\n", &r, limits).status,
            Status::kComplete);
  EXPECT_EQ(
      Parse("GET / HTTP/1.1\r\nA: 1\r\nB: 2\r\nC: 3\r\nD: 4\r\n\r\n", &r, limits).error_status,
      431);
}

TEST(HttpParse, QueryValuesAreDecoded) {
  EXPECT_EQ(QueryValue("since=3&run=2", "run"), std::optional<std::string>("2"));
  EXPECT_EQ(QueryValue("token=a%2Bb+c&x", "token"), std::optional<std::string>("a+b c"));
  EXPECT_EQ(QueryValue("x&token=", "token"), std::optional<std::string>(""));
  EXPECT_EQ(QueryValue("x", "x"), std::optional<std::string>(""));
  EXPECT_EQ(QueryValue("tok%65n=1", "token"), std::optional<std::string>("1"));
  EXPECT_FALSE(QueryValue("tokens=1", "token").has_value());
  EXPECT_FALSE(QueryValue("token=%4", "token").has_value());  // a '%' without two digits
  EXPECT_FALSE(QueryValue("token=%zz", "token").has_value());
  EXPECT_FALSE(QueryValue("", "token").has_value());
}

TEST(HttpParse, CookiesAreFoundByName) {
  EXPECT_EQ(CookieValue("a=1; planegrip_token=abc; b=2", "planegrip_token"),
            std::optional<std::string>("abc"));
  EXPECT_EQ(CookieValue("planegrip_token=\"q\"", "planegrip_token"),
            std::optional<std::string>("q"));
  EXPECT_FALSE(CookieValue("xplanegrip_token=abc", "planegrip_token").has_value());
  EXPECT_FALSE(CookieValue("", "planegrip_token").has_value());
}

TEST(HttpParse, TheResponseHeadSaysItsLengthAndWhetherTheConnectionStays) {
  HttpResponse r;
  r.status = 409;
  r.headers = {{"Cache-Control", "no-store"}};
  r.body = "{}";
  EXPECT_EQ(HttpResponseHead(r, true),
            "HTTP/1.1 409 Conflict\r\nContent-Type: application/json\r\nCache-Control: "
            "no-store\r\nContent-Length: 2\r\nConnection: keep-alive\r\n\r\n");
  r.stream_id = 3;  // a stream has no length and ends with the connection
  const std::string stream = HttpResponseHead(r, true);
  EXPECT_EQ(stream.find("Content-Length"), std::string::npos);
  EXPECT_NE(stream.find("Connection: close\r\n"), std::string::npos);
}

}  // namespace
}  // namespace planegrip::net
