#pragma once

// How mspddp-server's log lines look: spdlog's text lines (the default), or one JSON object a line
// for log pipelines (--log_format=json). In JSON mode every line is an object with time, level and
// msg; a line logged with LogEvent carries its fields as top-level keys, and gRPC's own log lines
// go through the same formatter.

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "nlohmann/json.hpp"
#include "spdlog/common.h"

namespace mspddp::server {

enum class LogFormat { kText, kJson };

// "text" (or "", the default) or "json"; InvalidArgument naming --log_format otherwise.
absl::StatusOr<LogFormat> ParseLogFormat(absl::string_view name);

// Installs the format on spdlog's default logger (and, for JSON, routes gRPC's log through it).
// Call once, before any thread logs.
void UseLogFormat(LogFormat format);
LogFormat CurrentLogFormat();

// A value a client controls (its request_id, its peer address, a message quoting its request)
// made fit for one log line: at most kMaxLogValueBytes of it, the rest replaced by
// "...[cut N bytes]". In text mode every control character (newline, ESC, NUL, DEL, the C1
// controls), every byte that is not UTF-8, and the backslash itself are written escaped (\n,
// \x1b, \\), so that a value can neither start a forged line nor reach a terminal raw; in JSON
// mode the JSON writer escapes them (and replaces bytes that are not UTF-8).
inline constexpr size_t kMaxLogValueBytes = 256;
std::string LogValue(absl::string_view value);          // for the current format
std::string EscapeForTextLog(absl::string_view value);  // the text mode's form, cut too
std::string CutForLog(absl::string_view value);         // only cut (JSON mode)

// One line: `message` then `fields` (an object), as key=value pairs in text mode (strings bare,
// escaped as EscapeForTextLog), as top-level keys in JSON mode (strings cut as CutForLog).
void LogEvent(spdlog::level::level_enum level, absl::string_view message,
              const nlohmann::ordered_json& fields);

}  // namespace mspddp::server
