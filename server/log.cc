#include "server/log.h"

#include <grpc/support/log.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include "absl/base/attributes.h"
#include "absl/base/thread_annotations.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "core/mutex.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace uavcr::server {
namespace {

std::atomic<int> g_level{static_cast<int>(LogLevel::kInfo)};

// Constructed before main (nothing logs from a static initializer).
Mutex g_sink_mu;
std::function<void(std::string_view)>& Sink() ABSL_EXCLUSIVE_LOCKS_REQUIRED(g_sink_mu) {
  static std::function<void(std::string_view)> sink;
  return sink;
}

void WriteAll(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return;  // stderr is gone; nothing better to do with a log line
    }
    data += n;
    size -= static_cast<size_t>(n);
  }
}

void Emit(std::string& line) {
  {
    MutexLock lock(&g_sink_mu);
    if (Sink()) {
      Sink()(line);
      return;
    }
  }
  line.push_back('\n');
  WriteAll(STDERR_FILENO, line.data(), line.size());
}

bool NeedsQuotes(std::string_view value) {
  if (value.empty()) return true;
  for (const char c : value) {
    const auto u = static_cast<unsigned char>(c);
    if (u <= ' ' || c == '=' || c == '"' || c == '\\' || u == 0x7f) return true;
  }
  return false;
}

void GrpcLogFunction(gpr_log_func_args* args) {
  // gRPC's INFO lines are internals (epoll fds, pollers): debug for us.
  const LogLevel level =
      args->severity == GPR_LOG_SEVERITY_ERROR ? LogLevel::kError : LogLevel::kDebug;
  LogEvent(level, "grpc_log")
      .Kv("file", args->file != nullptr ? args->file : "")
      .Kv("line", args->line)
      .Kv("msg", args->message != nullptr ? args->message : "");
}

}  // namespace

std::optional<LogLevel> ParseLogLevel(std::string_view name) {
  const std::string lower = absl::AsciiStrToLower(std::string(name));
  if (lower == "debug") return LogLevel::kDebug;
  if (lower == "info") return LogLevel::kInfo;
  if (lower == "warn" || lower == "warning") return LogLevel::kWarn;
  if (lower == "error") return LogLevel::kError;
  return std::nullopt;
}

std::string_view LogLevelName(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return "debug";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kWarn:
      return "warn";
    case LogLevel::kError:
      return "error";
  }
  return "info";
}

void SetLogLevel(LogLevel level) { g_level.store(static_cast<int>(level)); }
LogLevel GetLogLevel() { return static_cast<LogLevel>(g_level.load()); }
bool LogEnabled(LogLevel level) { return static_cast<int>(level) >= g_level.load(); }

void SetLogSink(std::function<void(std::string_view line)> sink) {
  MutexLock lock(&g_sink_mu);
  Sink() = std::move(sink);
}

void InstallGrpcLogBridge() {
  gpr_set_log_function(GrpcLogFunction);
  // gRPC filters before calling the function; let through what our level would print.
  gpr_set_log_verbosity(LogEnabled(LogLevel::kDebug) ? GPR_LOG_SEVERITY_DEBUG
                                                     : GPR_LOG_SEVERITY_ERROR);
}

std::string LogfmtValue(std::string_view value) {
  if (!NeedsQuotes(value)) return std::string(value);
  std::string out;
  out.reserve(value.size() + 2);
  out.push_back('"');
  for (const char c : value) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (u < ' ' || u == 0x7f) {
          static constexpr char kHex[] = "0123456789abcdef";
          out += "\\x";
          out.push_back(kHex[u >> 4]);
          out.push_back(kHex[u & 0xf]);
        } else {
          out.push_back(c);
        }
    }
  }
  out.push_back('"');
  return out;
}

LogEvent::LogEvent(LogLevel level, std::string_view event) : enabled_(LogEnabled(level)) {
  if (!enabled_) return;
  line_ = "ts=";
  line_ += absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", absl::Now(), absl::UTCTimeZone());
  line_ += " level=";
  line_ += LogLevelName(level);
  line_ += " event=";
  line_ += LogfmtValue(event);
}

std::string& LogEvent::AppendKey(std::string_view key) {
  line_ += ' ';
  line_ += key;
  line_ += '=';
  return line_;
}

LogEvent::~LogEvent() {
  if (enabled_) Emit(line_);
}

LogEvent& LogEvent::Kv(std::string_view key, std::string_view value) {
  if (enabled_) AppendKey(key) += LogfmtValue(value);
  return *this;
}

LogEvent& LogEvent::Kv(std::string_view key, int64_t value) {
  if (enabled_) absl::StrAppend(&AppendKey(key), value);
  return *this;
}

LogEvent& LogEvent::Kv(std::string_view key, uint64_t value) {
  if (enabled_) absl::StrAppend(&AppendKey(key), value);
  return *this;
}

LogEvent& LogEvent::Kv(std::string_view key, double value) {
  if (enabled_) absl::StrAppend(&AppendKey(key), value);
  return *this;
}

LogEvent& LogEvent::Kv(std::string_view key, bool value) {
  if (enabled_) AppendKey(key) += value ? "true" : "false";
  return *this;
}

}  // namespace uavcr::server
