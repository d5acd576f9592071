// Structured, levelled logs: one logfmt line per event on stderr, e.g.
//
//   ts=2024-05-01T12:00:00.123Z level=info event=model_activated name=dgn version=2
//
// Keys are fixed identifiers; values are quoted (with \" \\ \n escapes) when they hold a
// space, '=', a quote or a control character, so a line is always one line and parseable.
// Nothing is logged per request at the default level (info): request-level events use
// debug.
//
// Thread safety: every function may be called from any thread; a line is written with one
// write(2) so lines of concurrent events never interleave.
#ifndef UAVCR_SERVER_LOG_H_
#define UAVCR_SERVER_LOG_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "absl/strings/string_view.h"

namespace uavcr::server {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3 };

// "debug", "info", "warn" (or "warning"), "error".
std::optional<LogLevel> ParseLogLevel(std::string_view name);
std::string_view LogLevelName(LogLevel level);

void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();
bool LogEnabled(LogLevel level);

// Replaces the destination of finished lines (without the trailing newline); nullptr
// restores stderr. For tests.
void SetLogSink(std::function<void(std::string_view line)> sink);

// Routes gRPC's own log messages (gpr_log) through this logger as event=grpc_log.
void InstallGrpcLogBridge();

// One event; the line is emitted when the object is destroyed (at the end of the full
// expression in the usual `LogInfo("event").Kv("key", value);`). Disabled levels cost one
// comparison and no formatting.
class LogEvent {
 public:
  LogEvent(LogLevel level, std::string_view event);
  ~LogEvent();
  LogEvent(const LogEvent&) = delete;
  LogEvent& operator=(const LogEvent&) = delete;

  LogEvent& Kv(std::string_view key, std::string_view value);
  LogEvent& Kv(std::string_view key, const std::string& value) {
    return Kv(key, std::string_view(value));
  }
  // absl::string_view is its own type in this absl build (not std::string_view).
  LogEvent& Kv(std::string_view key, absl::string_view value) {
    return Kv(key, std::string_view(value.data(), value.size()));
  }
  LogEvent& Kv(std::string_view key, const char* value) { return Kv(key, std::string_view(value)); }
  LogEvent& Kv(std::string_view key, int64_t value);
  LogEvent& Kv(std::string_view key, int value) { return Kv(key, static_cast<int64_t>(value)); }
  LogEvent& Kv(std::string_view key, uint64_t value);
  LogEvent& Kv(std::string_view key, double value);
  LogEvent& Kv(std::string_view key, bool value);

 private:
  std::string& AppendKey(std::string_view key);  // " key=", returns the line

  bool enabled_;
  std::string line_;
};

inline LogEvent LogDebug(std::string_view event) { return LogEvent(LogLevel::kDebug, event); }
inline LogEvent LogInfo(std::string_view event) { return LogEvent(LogLevel::kInfo, event); }
inline LogEvent LogWarn(std::string_view event) { return LogEvent(LogLevel::kWarn, event); }
inline LogEvent LogError(std::string_view event) { return LogEvent(LogLevel::kError, event); }

// The logfmt form of one value (quoted and escaped when needed).
std::string LogfmtValue(std::string_view value);

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_LOG_H_
