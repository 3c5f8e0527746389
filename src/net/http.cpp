#include "planegrip/net/http.hpp"

#include <cctype>
#include <cstring>

namespace planegrip::net {
namespace {

bool IsTokenChar(char c) {  // RFC 9110's tchar
  return std::isalnum(static_cast<unsigned char>(c)) ||
         std::strchr("!#$%&'*+-.^_`|~", c) != nullptr;
}

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

HttpParse Error(int status, std::string why) {
  HttpParse p;
  p.status = HttpParse::Status::kError;
  p.error_status = status;
  p.error = std::move(why);
  return p;
}

// Whether `value` lists `token` (comma-separated, case-insensitive), as Connection does.
bool ListsToken(std::string_view value, std::string_view token) {
  while (!value.empty()) {
    const size_t comma = value.find(',');
    if (Lower(Trim(value.substr(0, comma))) == token) return true;
    if (comma == std::string_view::npos) break;
    value.remove_prefix(comma + 1);
  }
  return false;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::optional<std::string> Decode(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '+') {
      out += ' ';
    } else if (s[i] == '%') {
      if (i + 2 >= s.size()) return std::nullopt;  // a '%' needs two hex digits after it
      const int hi = HexDigit(s[i + 1]), lo = HexDigit(s[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

// Where the head ends: the first empty line (CRLF CRLF; a bare LF is taken for CRLF). The
// head is [0, *head_end), the body starts at *body_start. False while no end is in sight.
bool FindHeadEnd(std::string_view bytes, size_t limit, size_t* head_end, size_t* body_start) {
  for (size_t i = bytes.find('\n'); i != std::string_view::npos; i = bytes.find('\n', i + 1)) {
    const size_t gap = i + 1 < bytes.size() && bytes[i + 1] == '\n'                           ? 1
                       : i + 2 < bytes.size() && bytes[i + 1] == '\r' && bytes[i + 2] == '\n' ? 2
                                                                                              : 0;
    if (gap > 0) {
      *head_end = i + 1;
      *body_start = i + 1 + gap;
      return true;
    }
    if (i > limit) break;
  }
  return false;
}

// METHOD SP TARGET SP HTTP/1.x into `request`; an error, or kIncomplete when it is one.
HttpParse ParseRequestLine(std::string_view line, HttpRequest* request) {
  const size_t sp1 = line.find(' ');
  const size_t sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos || line.find(' ', sp2 + 1) != std::string_view::npos) {
    return Error(400, "a request line is METHOD TARGET HTTP/1.x");
  }
  const std::string_view method = line.substr(0, sp1);
  const std::string_view target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  const std::string_view version = line.substr(sp2 + 1);
  if (method.empty() || method.size() > 16) return Error(400, "no method");
  for (char c : method) {
    if (c < 'A' || c > 'Z') return Error(400, "a method is upper-case letters");
  }
  if (target.empty() || target.front() != '/') {
    return Error(400, "the request target must be a path (/...)");
  }
  if (version == "HTTP/1.1") {
    request->minor_version = 1;
  } else if (version == "HTTP/1.0") {
    request->minor_version = 0;
  } else if (version.substr(0, 5) == "HTTP/") {
    return Error(505, "HTTP/1.0 and HTTP/1.1 only");
  } else {
    return Error(400, "a request line ends in HTTP/1.x");
  }
  request->method = method;
  request->target = target;
  const size_t q = target.find('?');
  request->path = target.substr(0, q);
  if (q != std::string_view::npos) request->query = target.substr(q + 1);
  return HttpParse{};
}

// One header field line into `request` (and its Content-Length into *length, once seen).
HttpParse ParseHeaderLine(std::string_view line, const HttpLimits& limits, HttpRequest* request,
                          std::optional<size_t>* length) {
  if (line.empty()) return Error(400, "an empty header line");
  if (line.front() == ' ' || line.front() == '\t') {
    return Error(400, "a folded header line");  // obsolete (RFC 9112 5.2)
  }
  const size_t colon = line.find(':');
  if (colon == 0 || colon == std::string_view::npos) return Error(400, "a header without a name");
  const std::string_view name = line.substr(0, colon);
  for (char c : name) {
    if (!IsTokenChar(c)) return Error(400, "a header name with a character it may not hold");
  }
  if (request->headers.size() >= limits.max_header_fields) {
    return Error(431, "more than " + std::to_string(limits.max_header_fields) + " header fields");
  }
  request->headers.emplace_back(Lower(name), std::string(Trim(line.substr(colon + 1))));
  const auto& [key, value] = request->headers.back();
  if (key == "transfer-encoding") return Error(501, "no Transfer-Encoding: give Content-Length");
  if (key == "content-length") {
    if (value.empty() || value.size() > 18 ||
        value.find_first_not_of("0123456789") != std::string::npos) {
      return Error(400, "Content-Length is a number of bytes");
    }
    const size_t n = std::stoull(value);
    if (length->has_value() && **length != n) return Error(400, "two Content-Lengths");
    *length = n;
  }
  return HttpParse{};
}

}  // namespace

const std::string* HttpRequest::Header(std::string_view lower_case_name) const {
  for (const auto& [name, value] : headers) {
    if (name == lower_case_name) return &value;
  }
  return nullptr;
}

HttpParse ParseHttpRequest(std::string_view bytes, const HttpLimits& limits, HttpRequest* out) {
  size_t head_end = 0, body_start = 0;
  const bool ended = FindHeadEnd(bytes, limits.max_head_bytes, &head_end, &body_start);
  if (!ended || head_end > limits.max_head_bytes) {
    if (ended || bytes.size() > limits.max_head_bytes) {
      return Error(
          431, "the request's head is over " + std::to_string(limits.max_head_bytes) + " bytes");
    }
    return HttpParse{};
  }
  HttpRequest request;
  std::optional<size_t> length;
  std::string_view head = bytes.substr(0, head_end);
  for (bool first = true; !head.empty(); first = false) {
    const size_t nl = head.find('\n');
    std::string_view line = head.substr(0, nl);
    head.remove_prefix(nl == std::string_view::npos ? head.size() : nl + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    for (char c : line) {
      if (c == '\0' || c == '\r' || (static_cast<unsigned char>(c) < 0x20 && c != '\t') ||
          c == 0x7f) {
        return Error(400, "a control character in the request's head");
      }
    }
    const HttpParse field =
        first ? ParseRequestLine(line, &request) : ParseHeaderLine(line, limits, &request, &length);
    if (field.status == HttpParse::Status::kError) return field;
  }
  const size_t content_length = length.value_or(0);
  if (content_length > limits.max_body_bytes) {
    return Error(413, "a body is at most " + std::to_string(limits.max_body_bytes) + " bytes");
  }
  if (bytes.size() - body_start < content_length) return HttpParse{};
  request.body = bytes.substr(body_start, content_length);
  const std::string* connection = request.Header("connection");
  request.keep_alive = request.minor_version == 1
                           ? !(connection != nullptr && ListsToken(*connection, "close"))
                           : connection != nullptr && ListsToken(*connection, "keep-alive");
  *out = std::move(request);
  HttpParse done;
  done.status = HttpParse::Status::kComplete;
  done.consumed = body_start + content_length;
  return done;
}

std::optional<std::string> QueryValue(std::string_view query, std::string_view name) {
  while (!query.empty()) {
    const size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    const size_t eq = pair.find('=');
    const std::optional<std::string> key = Decode(pair.substr(0, eq));
    if (key && *key == name) {
      return Decode(eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1));
    }
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return std::nullopt;
}

std::optional<std::string> CookieValue(std::string_view cookie_header, std::string_view name) {
  while (!cookie_header.empty()) {
    const size_t semi = cookie_header.find(';');
    const std::string_view pair = Trim(cookie_header.substr(0, semi));
    const size_t eq = pair.find('=');
    if (eq != std::string_view::npos && Trim(pair.substr(0, eq)) == name) {
      std::string_view value = Trim(pair.substr(eq + 1));
      if (value.size() >= 2 && value.front() == '"' && value.back() == '"') {
        value = value.substr(1, value.size() - 2);
      }
      return std::string(value);
    }
    if (semi == std::string_view::npos) break;
    cookie_header.remove_prefix(semi + 1);
  }
  return std::nullopt;
}

const char* HttpReason(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 202:
      return "Accepted";
    case 400:
      return "Bad Request";
    case 401:
      return "Unauthorized";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 408:
      return "Request Timeout";
    case 409:
      return "Conflict";
    case 413:
      return "Content Too Large";
    case 415:
      return "Unsupported Media Type";
    case 421:
      return "Misdirected Request";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 501:
      return "Not Implemented";
    case 503:
      return "Service Unavailable";
    case 505:
      return "HTTP Version Not Supported";
    default:
      return "Unknown";
  }
}

std::string HttpResponseHead(const HttpResponse& response, bool keep_alive) {
  const bool stream = response.stream_id >= 0;
  std::string head =
      "HTTP/1.1 " + std::to_string(response.status) + " " + HttpReason(response.status) + "\r\n";
  if (!response.content_type.empty()) head += "Content-Type: " + response.content_type + "\r\n";
  for (const auto& [name, value] : response.headers) head += name + ": " + value + "\r\n";
  if (!stream) head += "Content-Length: " + std::to_string(response.body.size()) + "\r\n";
  head += keep_alive && !stream ? "Connection: keep-alive\r\n" : "Connection: close\r\n";
  head += "\r\n";
  return head;
}

}  // namespace planegrip::net
