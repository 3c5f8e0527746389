// libFuzzer target for the console's HTTP request parser (make fuzz): whatever bytes a client
// sends, the parser must not crash, and a request it takes must hold together: it took no
// more bytes than there were, its path and query are its target split at '?', its body is
// as long as it said, and parsing the bytes it took alone gives the same request. Whatever
// it refuses, it refuses with a status a client can be sent and a reason.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "planegrip/net/http.hpp"

using namespace planegrip::net;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  HttpLimits limits;
  limits.max_head_bytes = 2048;  // the limits' edges within the fuzzer's inputs
  limits.max_body_bytes = 512;
  HttpRequest r;
  const HttpParse p = ParseHttpRequest(bytes, limits, &r);
  if (p.status == HttpParse::Status::kError) {
    if (p.error_status < 400 || p.error_status > 505 || p.error.empty()) std::abort();
    return 0;
  }
  if (p.status == HttpParse::Status::kIncomplete) {
    // Beyond a head and a body at their limits, more bytes cannot still be awaited.
    if (size > limits.max_head_bytes + limits.max_body_bytes + 4) std::abort();
    return 0;
  }
  if (p.consumed > size || r.body.size() > limits.max_body_bytes) std::abort();
  if (r.target.empty() || r.target[0] != '/') std::abort();
  if (r.path + (r.target.find('?') != std::string::npos ? "?" + r.query : "") != r.target) {
    std::abort();
  }
  for (const auto& [name, value] : r.headers) {
    if (name.empty() || value.find('\r') != std::string::npos ||
        value.find('\n') != std::string::npos) {
      std::abort();
    }
  }
  HttpRequest again;
  const HttpParse q = ParseHttpRequest(bytes.substr(0, p.consumed), limits, &again);
  if (q.status != HttpParse::Status::kComplete || q.consumed != p.consumed ||
      again.target != r.target || again.body != r.body || again.headers != r.headers) {
    std::abort();
  }
  // The helpers on what a client controls.
  (void)QueryValue(r.query, "token");
  if (const std::string* cookie = r.Header("cookie")) (void)CookieValue(*cookie, "planegrip_token");
  return 0;
}
