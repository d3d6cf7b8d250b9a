#pragma once

// Command-line parsing for mspddp-client (hand-written: subcommands, --name value and --name=value,
// and one override flag per SolverOptions field derived from the proto, so new fields get a flag).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/tls.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::client {

enum class ProgressMode { kAuto, kLine, kJson, kNone };

struct CliArgs {
  std::string command;     // plan | demo | info | health | help | version
  std::string help_topic;  // with help: the command asked about ("plan --help"), or empty
  std::string mission_path;
  std::string server = "localhost:50051";
  bool embedded = false;
  std::string output_path;
  std::string csv_path;
  std::string svg_path;
  std::string export_plan_path;  // --export-plan: QGroundControl .plan (client/export_plan.h)
  std::string geojson_path;      // --geojson: GeoJSON FeatureCollection (client/geojson.h)
  std::string warm_start_path;   // --warm-start: an earlier --output (client/warm_start_file.h)
  std::optional<double> deadline_s;
  bool compare_paper = false;
  ProgressMode progress = ProgressMode::kAuto;
  std::optional<std::string> algorithm;  // mspddp | msddp
  std::optional<uint32_t> progress_every;
  std::optional<uint32_t> trajectory_stride;  // PlanRequest.trajectory_stride
  std::optional<std::string> request_id;
  std::string health_service;
  ClientTls tls;  // --tls-ca, --tls-cert, --tls-key, --tls-server-name
  // SolverOptions field name -> text value, applied by ApplyOverrides.
  std::vector<std::pair<std::string, std::string>> option_overrides;
  // Vehicle field name -> value, from the vehicle flags (client/vehicle_flags.h).
  std::vector<std::pair<std::string, double>> vehicle_values;
  // --wind EAST,NORTH (m/s): Vehicle.wind, replacing the file's.
  std::optional<std::pair<double, double>> wind_m_s;
};

// Parses argv[1..]; errors name the offending flag.
absl::StatusOr<CliArgs> ParseCliArgs(const std::vector<std::string>& args);

// Applies --algorithm, --progress-every, --request-id, the vehicle flags and the SolverOptions
// overrides to request.
absl::Status ApplyOverrides(const CliArgs& args, planner::v1::PlanRequest* request);

// The SolverOptions flags (--steps-per-segment ...), for the help.
std::vector<std::string> OverrideFlagNames();

}  // namespace mspddp::client
