#include "client/cli_args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "client/vehicle_flags.h"
#include "google/protobuf/descriptor.h"

namespace mspddp::client {
namespace {

namespace pb = google::protobuf;
using planner::v1::PlanRequest;
using planner::v1::SolverOptions;

// SolverOptions fields settable from the command line: every field except the algorithm enum,
// which has its own --algorithm flag.
const pb::FieldDescriptor* OverridableField(const std::string& flag_name) {
  const std::string field_name = absl::StrReplaceAll(flag_name, {{"-", "_"}});
  const pb::FieldDescriptor* field = SolverOptions::descriptor()->FindFieldByName(field_name);
  if (field == nullptr || field->name() == "algorithm") return nullptr;
  return field;
}

absl::StatusOr<double> ParseDouble(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno != 0 || !std::isfinite(value)) {
    return absl::InvalidArgumentError(absl::StrCat(flag, ": '", text, "' is not a finite number"));
  }
  return value;
}

absl::StatusOr<uint32_t> ParseUint32(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long value = std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || text[0] == '-' || *end != '\0' || errno != 0 ||
      value > std::numeric_limits<uint32_t>::max()) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, ": '", text, "' is not a non-negative 32-bit integer"));
  }
  return static_cast<uint32_t>(value);
}

// --tls-* flag name -> the ClientTls field it sets; nullptr for any other name.
std::string* TlsField(const std::string& name, ClientTls* tls) {
  if (name == "tls-ca") return &tls->ca_file;
  if (name == "tls-cert") return &tls->cert_file;
  if (name == "tls-key") return &tls->key_file;
  if (name == "tls-server-name") return &tls->server_name;
  return nullptr;
}

absl::StatusOr<ProgressMode> ParseProgressMode(const std::string& text) {
  if (text == "auto") return ProgressMode::kAuto;
  if (text == "line") return ProgressMode::kLine;
  if (text == "json") return ProgressMode::kJson;
  if (text == "none") return ProgressMode::kNone;
  return absl::InvalidArgumentError(
      absl::StrCat("--progress: '", text, "' is not one of auto, line, json, none"));
}

// Splits "--name=value" / "--name value"; advances *i past a consumed value.
absl::StatusOr<std::string> TakeValue(const std::vector<std::string>& args, size_t* i,
                                      const std::string& flag,
                                      std::optional<std::string> inline_v) {
  if (inline_v.has_value()) return *inline_v;
  if (*i + 1 >= args.size()) return absl::InvalidArgumentError(flag + ": missing value");
  return args[++*i];
}

absl::Status ParseFlag(const std::vector<std::string>& args, size_t* i, CliArgs* out) {
  std::string flag = args[*i];
  std::optional<std::string> inline_value;
  if (const size_t eq = flag.find('='); eq != std::string::npos) {
    inline_value = flag.substr(eq + 1);
    flag = flag.substr(0, eq);
  }
  const std::string name = absl::StrReplaceAll(flag.substr(2), {{"_", "-"}});
  auto value = [&]() { return TakeValue(args, i, flag, inline_value); };
  auto boolean = [&](bool* target) -> absl::Status {
    if (inline_value.has_value()) return absl::InvalidArgumentError(flag + " takes no value");
    *target = true;
    return absl::OkStatus();
  };
  absl::StatusOr<std::string> v;
  if (name == "embedded") return boolean(&out->embedded);
  if (name == "compare-paper") return boolean(&out->compare_paper);
  if (name == "mission" || name == "server" || name == "output" || name == "csv" || name == "svg" ||
      name == "export-plan" || name == "geojson" || name == "deadline" || name == "algorithm" ||
      name == "progress" || name == "progress-every" || name == "trajectory-stride" ||
      name == "request-id" || name == "service" || name == "wind" || name == "warm-start" ||
      TlsField(name, &out->tls) != nullptr || OverridableField(name) != nullptr ||
      FindVehicleFlag(name) != nullptr) {
    v = value();
    if (!v.ok()) return v.status();
  } else {
    return absl::InvalidArgumentError(absl::StrCat("unknown flag ", flag, " (see --help)"));
  }
  if (name == "mission") out->mission_path = *v;
  if (name == "server") out->server = *v;
  if (name == "output") out->output_path = *v;
  if (name == "csv") out->csv_path = *v;
  if (name == "svg") out->svg_path = *v;
  if (name == "export-plan") out->export_plan_path = *v;
  if (name == "geojson") out->geojson_path = *v;
  if (name == "warm-start") out->warm_start_path = *v;
  if (name == "request-id") out->request_id = *v;
  if (name == "service") out->health_service = *v;
  if (std::string* tls_field = TlsField(name, &out->tls)) *tls_field = *v;
  if (name == "algorithm") {
    if (*v != "mspddp" && *v != "msddp") {
      return absl::InvalidArgumentError(
          absl::StrCat("--algorithm: '", *v, "' is not one of mspddp, msddp"));
    }
    out->algorithm = *v;
  }
  if (name == "deadline") {
    absl::StatusOr<double> seconds = ParseDouble(flag, *v);
    if (!seconds.ok()) return seconds.status();
    if (*seconds <= 0) return absl::InvalidArgumentError(flag + ": must be positive (seconds)");
    out->deadline_s = *seconds;
  }
  if (name == "progress") {
    absl::StatusOr<ProgressMode> mode = ParseProgressMode(*v);
    if (!mode.ok()) return mode.status();
    out->progress = *mode;
  }
  if (name == "wind") {
    const std::vector<std::string> parts = absl::StrSplit(*v, ',');
    if (parts.size() != 2) {
      return absl::InvalidArgumentError(
          absl::StrCat(flag, ": '", *v, "' is not EAST,NORTH (two numbers, m/s)"));
    }
    absl::StatusOr<double> east = ParseDouble(flag, parts[0]);
    if (!east.ok()) return east.status();
    absl::StatusOr<double> north = ParseDouble(flag, parts[1]);
    if (!north.ok()) return north.status();
    out->wind_m_s = std::make_pair(*east, *north);
  }
  if (name == "progress-every") {
    absl::StatusOr<uint32_t> every = ParseUint32(flag, *v);
    if (!every.ok()) return every.status();
    out->progress_every = *every;
  }
  if (name == "trajectory-stride") {
    absl::StatusOr<uint32_t> stride = ParseUint32(flag, *v);
    if (!stride.ok()) return stride.status();
    out->trajectory_stride = *stride;
  }
  if (const pb::FieldDescriptor* field = OverridableField(name)) {
    out->option_overrides.emplace_back(field->name(), *v);
  }
  if (const VehicleFlag* vehicle_flag = FindVehicleFlag(name)) {
    absl::StatusOr<double> value = ParseVehicleValue(*vehicle_flag, *v);
    if (!value.ok()) return value.status();
    out->vehicle_values.emplace_back(vehicle_flag->field, *value);
  }
  return absl::OkStatus();
}

absl::Status CheckCommandArgs(const CliArgs& args) {
  if (args.command == "plan" || args.command == "demo") {
    if (args.mission_path.empty()) return absl::InvalidArgumentError("--mission FILE is required");
  }
  if (args.embedded && args.tls.enabled()) {
    return absl::InvalidArgumentError("--tls-*: not used with --embedded (no network)");
  }
  if (args.command == "demo" && args.algorithm.has_value()) {
    return absl::InvalidArgumentError("--algorithm: demo runs both algorithms; use plan instead");
  }
  return absl::OkStatus();
}

}  // namespace

std::vector<std::string> OverrideFlagNames() {
  std::vector<std::string> names;
  const pb::Descriptor* d = SolverOptions::descriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    if (d->field(i)->name() == "algorithm") continue;
    names.push_back("--" + absl::StrReplaceAll(d->field(i)->name(), {{"_", "-"}}));
  }
  return names;
}

absl::StatusOr<CliArgs> ParseCliArgs(const std::vector<std::string>& args) {
  CliArgs out;
  if (args.empty()) return absl::InvalidArgumentError("missing command (plan, demo, info, health)");
  out.command = args[0];
  if (out.command == "--version" || out.command == "version") {
    out.command = "version";
    return out;
  }
  if (out.command == "--help" || out.command == "-h" || out.command == "help") {
    out.command = "help";
    if (args.size() > 1) out.help_topic = args[1];  // "help plan"
    return out;
  }
  if (out.command != "plan" && out.command != "demo" && out.command != "info" &&
      out.command != "health") {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown command '", out.command, "' (plan, demo, info, health)"));
  }
  for (size_t i = 1; i < args.size(); ++i) {
    if (args[i] == "--help" || args[i] == "-h") {
      out.help_topic = out.command;
      out.command = "help";
      return out;
    }
    if (args[i] == "--version") {
      out.command = "version";
      return out;
    }
    if (!absl::StartsWith(args[i], "--")) {
      return absl::InvalidArgumentError(absl::StrCat("unexpected argument '", args[i], "'"));
    }
    if (absl::Status s = ParseFlag(args, &i, &out); !s.ok()) return s;
  }
  if (absl::Status s = CheckCommandArgs(out); !s.ok()) return s;
  return out;
}

absl::Status ApplyOverrides(const CliArgs& args, PlanRequest* request) {
  SolverOptions* options = request->mutable_options();
  if (args.algorithm.has_value()) {
    options->set_algorithm(*args.algorithm == "msddp" ? planner::v1::ALGORITHM_MSDDP
                                                      : planner::v1::ALGORITHM_MSPDDP);
  }
  if (args.progress_every.has_value()) request->set_progress_every(*args.progress_every);
  if (args.trajectory_stride.has_value()) request->set_trajectory_stride(*args.trajectory_stride);
  if (args.request_id.has_value()) request->set_request_id(*args.request_id);
  if (absl::Status s = ApplyVehicleValues(args.vehicle_values, request); !s.ok()) return s;
  if (args.wind_m_s) {
    request->mutable_vehicle()->mutable_wind()->set_east_m_s(args.wind_m_s->first);
    request->mutable_vehicle()->mutable_wind()->set_north_m_s(args.wind_m_s->second);
  }
  const pb::Reflection* reflection = options->GetReflection();
  for (const auto& [field_name, text] : args.option_overrides) {
    const pb::FieldDescriptor* field = SolverOptions::descriptor()->FindFieldByName(field_name);
    const std::string flag = "--" + absl::StrReplaceAll(field_name, {{"_", "-"}});
    if (field->cpp_type() == pb::FieldDescriptor::CPPTYPE_DOUBLE) {
      absl::StatusOr<double> v = ParseDouble(flag, text);
      if (!v.ok()) return v.status();
      reflection->SetDouble(options, field, *v);
    } else if (field->cpp_type() == pb::FieldDescriptor::CPPTYPE_UINT32) {
      absl::StatusOr<uint32_t> v = ParseUint32(flag, text);
      if (!v.ok()) return v.status();
      reflection->SetUInt32(options, field, *v);
    } else if (field->cpp_type() == pb::FieldDescriptor::CPPTYPE_BOOL) {
      if (text != "true" && text != "false") {
        return absl::InvalidArgumentError(
            absl::StrCat(flag, ": '", text, "' is not one of true, false"));
      }
      reflection->SetBool(options, field, text == "true");
    } else if (field->cpp_type() == pb::FieldDescriptor::CPPTYPE_ENUM) {
      // The value's name, whole (SHOOTING_PINNED) or without the enum's prefix (pinned).
      const pb::EnumDescriptor* type = field->enum_type();
      const pb::EnumValueDescriptor* value = type->FindValueByName(text);
      if (value == nullptr) {
        const std::string prefix = absl::AsciiStrToUpper(type->name()) + "_";
        value = type->FindValueByName(prefix + absl::AsciiStrToUpper(text));
      }
      if (value == nullptr) {
        std::vector<std::string> names;
        for (int i = 0; i < type->value_count(); ++i) names.push_back(type->value(i)->name());
        return absl::InvalidArgumentError(
            absl::StrCat(flag, ": '", text, "' is not one of ", absl::StrJoin(names, ", ")));
      }
      reflection->SetEnum(options, field, value);
    } else {
      return absl::UnimplementedError(flag + ": field type not supported on the command line");
    }
  }
  return absl::OkStatus();
}

}  // namespace mspddp::client
