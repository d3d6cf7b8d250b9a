#include "server/log_format.h"

#include <atomic>
#include <chrono>
#include <ctime>
#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "grpc/support/log.h"
#include "spdlog/formatter.h"
#include "spdlog/spdlog.h"

namespace mspddp::server {
namespace {

std::atomic<LogFormat> g_format{LogFormat::kText};
// The fields of the LogEvent being formatted on this thread: spdlog's default logger formats in
// the caller's thread, so the formatter finds them here.
thread_local const nlohmann::ordered_json* t_fields = nullptr;

std::string IsoTime(spdlog::log_clock::time_point time) {
  const auto since_epoch = time.time_since_epoch();
  const std::time_t seconds = std::chrono::duration_cast<std::chrono::seconds>(since_epoch).count();
  const int64_t micros =
      std::chrono::duration_cast<std::chrono::microseconds>(since_epoch).count() % 1000000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%S", &utc);
  char micro_text[16];
  std::snprintf(micro_text, sizeof(micro_text), ".%06lldZ", static_cast<long long>(micros));
  return absl::StrCat(text, micro_text);
}

class JsonFormatter final : public spdlog::formatter {
 public:
  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override {
    nlohmann::ordered_json line = {
        {"time", IsoTime(msg.time)},
        {"level", std::string(spdlog::level::to_string_view(msg.level).data(),
                              spdlog::level::to_string_view(msg.level).size())},
        {"msg", std::string(msg.payload.data(), msg.payload.size())}};
    if (t_fields != nullptr && t_fields->is_object()) {
      for (const auto& [key, value] : t_fields->items()) line[key] = value;
    }
    // Peers and error messages are not ours: bytes that are not UTF-8 are replaced, never thrown.
    const std::string text =
        line.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
    dest.append(text.data(), text.data() + text.size());
    dest.push_back('\n');
  }
  std::unique_ptr<spdlog::formatter> clone() const override {
    return std::make_unique<JsonFormatter>();
  }
};

// gRPC's own lines (a failed bind, for one) would otherwise be its text on stderr.
void GrpcLogToSpdlog(gpr_log_func_args* args) {
  spdlog::level::level_enum level = spdlog::level::info;
  if (args->severity == GPR_LOG_SEVERITY_ERROR) level = spdlog::level::err;
  if (args->severity == GPR_LOG_SEVERITY_DEBUG) level = spdlog::level::debug;
  LogEvent(level, args->message, {{"source", "grpc"}, {"file", args->file}, {"line", args->line}});
}

std::string TextValue(const nlohmann::ordered_json& value) {
  return value.is_string()
             ? EscapeForTextLog(value.get<std::string>())
             : value.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

// The length of the well-formed UTF-8 sequence at the start of `s` that is not a control
// character, or 0 (a lone continuation byte, an overlong or truncated form, a surrogate, U+0080
// to U+009F).
size_t PrintableUtf8Length(absl::string_view s) {
  const auto byte = [&](size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned char lead = byte(0);
  size_t length = 0;
  uint32_t code = 0;
  if (lead >= 0xc2 && lead <= 0xdf) {
    length = 2, code = lead & 0x1f;
  } else if (lead >= 0xe0 && lead <= 0xef) {
    length = 3, code = lead & 0x0f;
  } else if (lead >= 0xf0 && lead <= 0xf4) {
    length = 4, code = lead & 0x07;
  } else {
    return 0;
  }
  if (s.size() < length) return 0;
  for (size_t i = 1; i < length; ++i) {
    if ((byte(i) & 0xc0) != 0x80) return 0;
    code = (code << 6) | (byte(i) & 0x3f);
  }
  const uint32_t smallest[] = {0, 0, 0x80, 0x800, 0x10000};
  if (code < smallest[length] || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) return 0;
  if (code <= 0x9f) return 0;  // a C1 control: some terminals act on them as on ESC
  return length;
}

std::string CutMarker(size_t cut_bytes) { return absl::StrCat("...[cut ", cut_bytes, " bytes]"); }

}  // namespace

std::string CutForLog(absl::string_view value) {
  if (value.size() <= kMaxLogValueBytes) return std::string(value);
  return absl::StrCat(value.substr(0, kMaxLogValueBytes),
                      CutMarker(value.size() - kMaxLogValueBytes));
}

std::string EscapeForTextLog(absl::string_view value) {
  const absl::string_view kept = value.substr(0, kMaxLogValueBytes);
  std::string out;
  out.reserve(kept.size());
  for (size_t i = 0; i < kept.size();) {
    const unsigned char c = static_cast<unsigned char>(kept[i]);
    if (c >= 0x20 && c < 0x7f) {
      if (c == '\\') out += '\\';
      out += static_cast<char>(c);
      ++i;
      continue;
    }
    if (const size_t length = c >= 0x80 ? PrintableUtf8Length(kept.substr(i)) : 0; length > 0) {
      out.append(kept.data() + i, length);
      i += length;
      continue;
    }
    switch (c) {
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
        absl::StrAppend(&out, "\\x", absl::Hex(c, absl::kZeroPad2));
    }
    ++i;
  }
  if (value.size() > kept.size()) out += CutMarker(value.size() - kept.size());
  return out;
}

std::string LogValue(absl::string_view value) {
  return CurrentLogFormat() == LogFormat::kJson ? CutForLog(value) : EscapeForTextLog(value);
}

absl::StatusOr<LogFormat> ParseLogFormat(absl::string_view name) {
  // "" too: an entrypoint's unset environment variable means the default.
  if (name == "text" || name.empty()) return LogFormat::kText;
  if (name == "json") return LogFormat::kJson;
  return absl::InvalidArgumentError(
      absl::StrCat("--log_format must be text or json (got '", name, "')"));
}

void UseLogFormat(LogFormat format) {
  g_format.store(format);
  if (format == LogFormat::kJson) {
    spdlog::set_formatter(std::make_unique<JsonFormatter>());
    gpr_set_log_function(GrpcLogToSpdlog);
  }
}

LogFormat CurrentLogFormat() { return g_format.load(); }

void LogEvent(spdlog::level::level_enum level, absl::string_view message,
              const nlohmann::ordered_json& fields) {
  if (!spdlog::should_log(level)) return;
  if (CurrentLogFormat() == LogFormat::kJson) {
    t_fields = &fields;
    spdlog::log(level, "{}", std::string_view(message.data(), message.size()));
    t_fields = nullptr;
    return;
  }
  std::string text(message);
  for (const auto& [key, value] : fields.items())
    absl::StrAppend(&text, " ", key, "=", TextValue(value));
  spdlog::log(level, "{}", text);
}

}  // namespace mspddp::server
