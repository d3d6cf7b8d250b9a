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

// One line: `message` then `fields` (an object), as key=value pairs in text mode (strings bare),
// as top-level keys in JSON mode.
void LogEvent(spdlog::level::level_enum level, absl::string_view message,
              const nlohmann::ordered_json& fields);

}  // namespace mspddp::server
