#pragma once

// HTTP/1.1 messages as the operator's console needs them (RFC 9112): a request parsed from
// the bytes a connection has received so far, and a response written out. Only what the
// console uses is accepted: a request line, header fields, and a body of Content-Length bytes
// (no chunked bodies, no folded headers). Everything else is refused with the status a client
// should see. Pure functions: the fuzzer and the tests call them without a socket.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace planegrip::net {

struct HttpRequest {
  std::string method;     // e.g. "GET", as sent (upper-case letters only)
  std::string target;     // the request target as sent, e.g. "/api/events?since=3"
  std::string path;       // the target before '?'
  std::string query;      // after '?', undecoded ("" when none)
  int minor_version = 1;  // HTTP/1.0 or HTTP/1.1
  /// Header fields in order, names lower-cased, values without surrounding blanks.
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
  /// Whether the connection stays open after the answer (HTTP/1.1 unless "Connection: close";
  /// HTTP/1.0 only with "Connection: keep-alive").
  bool keep_alive = true;

  /// The first field named `lower_case_name`, or nullptr.
  const std::string* Header(std::string_view lower_case_name) const;
};

struct HttpLimits {
  size_t max_head_bytes = 16384;  // the request line and the header fields: 431 beyond
  size_t max_body_bytes = 4096;   // 413 beyond
  size_t max_header_fields = 64;  // 431 beyond
};

struct HttpParse {
  enum class Status { kIncomplete, kComplete, kError };
  Status status = Status::kIncomplete;
  /// kComplete: how many bytes the request took (a pipelined next one follows).
  size_t consumed = 0;
  /// kError: the status to answer with (400, 413, 431, 501, 505) and why.
  int error_status = 0;
  std::string error;
};

/// Parses one request from the start of `bytes`. kIncomplete while more bytes may complete it
/// (and the head is within its limit); kError as soon as the bytes cannot be a request we take.
HttpParse ParseHttpRequest(std::string_view bytes, const HttpLimits& limits, HttpRequest* out);

/// The value of `name` in a query string ("a=1&b=x%20y"), percent- and '+'-decoded; nullopt
/// when absent or badly encoded.
std::optional<std::string> QueryValue(std::string_view query, std::string_view name);

/// The value of cookie `name` in a Cookie header ("a=1; b=2"); nullopt when absent.
std::optional<std::string> CookieValue(std::string_view cookie_header, std::string_view name);

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  /// Further fields (name, value); values must hold no CR or LF.
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
  /// An event stream: after the body the connection stays open, and the chunks published to
  /// stream `stream_id` (HttpServer::OpenStream) follow. No Content-Length; ends with the
  /// connection.
  int stream_id = -1;
};

/// The reason phrase of a status code ("OK", "Not Found"; "Unknown" for ones not used here).
const char* HttpReason(int status);

/// The response's status line and header fields (ending in the blank line). `keep_alive`
/// says whether the connection stays open after it; a stream always ends with the connection.
std::string HttpResponseHead(const HttpResponse& response, bool keep_alive);

}  // namespace planegrip::net
