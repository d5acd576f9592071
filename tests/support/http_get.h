// A minimal HTTP/1.1 GET client over a plain TCP socket, for tests that talk to local HTTP
// servers (the service's /metrics, Prometheus' API) without an HTTP library. Header-only,
// test use only.
//
// One request per connection ("Connection: close"); the body is read until the server
// closes, and a chunked body is decoded. IPv4 literal hosts only (tests use loopback).
// Every socket operation is bounded by `timeout`.
#ifndef UAVCR_TESTS_SUPPORT_HTTP_GET_H_
#define UAVCR_TESTS_SUPPORT_HTTP_GET_H_

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/time.h"

namespace uavcr::test_support {

struct HttpResponse {
  int status = 0;       // e.g. 200
  std::string headers;  // the header block, status line excluded
  std::string body;
};

// Percent-encodes everything but RFC 3986 unreserved characters (for query strings).
inline std::string UrlEncode(std::string_view text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : text) {
    if (absl::ascii_isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out.push_back(static_cast<char>(c));
    } else {
      out.push_back('%');
      out.push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 15]);
    }
  }
  return out;
}

namespace http_internal {

// Decodes a chunked body; false when it is malformed.
inline bool Dechunk(std::string_view in, std::string* out) {
  out->clear();
  while (true) {
    const size_t eol = in.find("\r\n");
    if (eol == std::string_view::npos) return false;
    const std::string size_text(in.substr(0, in.find_first_of(";\r")));
    char* end = nullptr;
    const unsigned long size = std::strtoul(size_text.c_str(), &end, 16);
    if (end == size_text.c_str()) return false;
    in.remove_prefix(eol + 2);
    if (size == 0) return true;
    if (in.size() < size + 2) return false;
    out->append(in.substr(0, size));
    in.remove_prefix(size + 2);
  }
}

}  // namespace http_internal

// GET http://host:port<path>. An error status when the connection fails, times out, or the
// reply is not HTTP; any HTTP status (404, 500, ...) is returned as a response.
inline absl::StatusOr<HttpResponse> HttpGet(const std::string& host, int port,
                                            const std::string& path,
                                            absl::Duration timeout = absl::Seconds(5)) {
  const std::string where = absl::StrCat("http://", host, ":", port, path);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": host is not an IPv4 literal"));
  }
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return absl::InternalError(absl::StrCat(where, ": socket: ", std::strerror(errno)));
  struct Closer {
    int fd;
    ~Closer() { close(fd); }
  } closer{fd};
  timeval tv = absl::ToTimeval(timeout);
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof(tv));
  if (connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    return absl::UnavailableError(absl::StrCat(where, ": connect: ", std::strerror(errno)));
  }
  const std::string request = absl::StrCat("GET ", path, " HTTP/1.1\r\nHost: ", host, ":", port,
                                           "\r\nAccept: */*\r\nConnection: close\r\n\r\n");
  for (size_t sent = 0; sent < request.size();) {
    const ssize_t n = send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) {
      return absl::UnavailableError(absl::StrCat(where, ": send: ", std::strerror(errno)));
    }
    sent += static_cast<size_t>(n);
  }
  std::string reply;
  char buffer[16384];
  while (true) {
    const ssize_t n = recv(fd, buffer, sizeof(buffer), 0);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      return absl::DeadlineExceededError(
          absl::StrCat(where, ": recv: ", std::strerror(errno), " after ", reply.size(), " bytes"));
    }
    reply.append(buffer, static_cast<size_t>(n));
  }
  const size_t header_end = reply.find("\r\n\r\n");
  const size_t line_end = reply.find("\r\n");
  if (!absl::StartsWith(reply, "HTTP/1.") || header_end == std::string::npos ||
      line_end == std::string::npos || line_end < 12) {
    return absl::DataLossError(
        absl::StrCat(where, ": not an HTTP reply: \"", reply.substr(0, 64), "\""));
  }
  HttpResponse response;
  response.status = std::atoi(reply.c_str() + 9);
  response.headers = reply.substr(line_end + 2, header_end - line_end - 2);
  std::string_view body = std::string_view(reply).substr(header_end + 4);
  if (absl::StrContains(absl::AsciiStrToLower(response.headers), "transfer-encoding: chunked")) {
    if (!http_internal::Dechunk(body, &response.body)) {
      return absl::DataLossError(absl::StrCat(where, ": malformed chunked body"));
    }
  } else {
    response.body = std::string(body);
  }
  return response;
}

}  // namespace uavcr::test_support

#endif  // UAVCR_TESTS_SUPPORT_HTTP_GET_H_
