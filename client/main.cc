// mspddp-client: plans a mission file against an mspddp-server (or an embedded one), shows
// progress, writes the result as JSON/CSV/SVG and exits 0 only when the plan converged and meets
// every waypoint and the goal.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "client/cli_args.h"
#include "client/export_plan.h"
#include "client/geojson.h"
#include "client/help_text.h"
#include "client/output.h"
#include "client/rpc.h"
#include "client/svg_plot.h"
#include "client/warm_start_file.h"
#include "server/planner_server.h"
#include "spdlog/spdlog.h"

namespace mspddp::client {
namespace {

using planner::v1::PlanRequest;
using planner::v1::PlanResult;

enum ExitCode {
  kExitOk = 0,
  kExitNotConverged = 1,
  kExitUsage = 2,
  kExitInvalidRequest = 3,
  kExitUnreachable = 4,
  kExitRpcError = 5,
  // Converged, but a waypoint or the goal is missed (PLAN_STATUS_WAYPOINTS_MISSED): not 1, so a
  // script can tell "solve again with more iterations" from "this mission cannot be met so".
  kExitWaypointsMissed = 6,
  // An --output, --csv, --svg, --export-plan or --geojson file could not be written (each named;
  // the others still are): decides over 1 and 6, since the file asked for is missing whatever the
  // plan's outcome.
  kExitWriteFailed = 7,
  // No path keeps the zones, or the plan does not (PLAN_STATUS_INFEASIBLE): not to be flown.
  kExitInfeasible = 8,
  // The server's time limit on a solve ran out (PLAN_STATUS_TIME_LIMIT, ServerInfo's
  // limits.max_solve_s): not 1, since more iterations would not help; a looser tolerance, fewer
  // steps or a server with a longer limit would.
  kExitTimeLimit = 9,
};

constexpr double kInfoDeadline_s = 5.0;

int Fail(int code, const std::string& reason) {
  std::cerr << "mspddp-client: " << reason << "\n";
  return code;
}

int ExitCodeFor(const absl::Status& status) {
  switch (status.code()) {
    case absl::StatusCode::kInvalidArgument:
      return kExitInvalidRequest;
    case absl::StatusCode::kUnavailable:
      return kExitUnreachable;
    default:
      return kExitRpcError;
  }
}

// A failed call, prefixed with the target so "unreachable" says which server.
int RpcFail(const std::string& target, const absl::Status& status) {
  return Fail(ExitCodeFor(status), absl::StrCat(target, ": ", status.message()));
}

// The planner to talk to: a remote target, or the real service started in-process.
struct Connection {
  std::unique_ptr<server::PlannerServer> embedded;
  std::shared_ptr<grpc::Channel> channel;
  std::string target;
  ~Connection() {
    channel.reset();
    if (embedded) embedded->Shutdown();
  }
};

absl::Status Connect(const CliArgs& args, Connection* connection) {
  if (!args.embedded) {
    connection->target = args.server;
    absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = MakeChannel(args.server, args.tls);
    if (!channel.ok()) return channel.status();
    connection->channel = std::move(*channel);
    return absl::OkStatus();
  }
  // The service's per-call log lines would interleave with the client's own output.
  spdlog::set_level(spdlog::level::warn);
  server::ServerConfig config;
  config.listen_address = "";  // in-process only, no port
  absl::StatusOr<std::unique_ptr<server::PlannerServer>> started =
      server::PlannerServer::Start(config);
  if (!started.ok()) return started.status();
  connection->embedded = std::move(*started);
  connection->channel = connection->embedded->InProcessChannel();
  connection->target = "embedded";
  return absl::OkStatus();
}

ProgressMode ResolveProgress(const CliArgs& args) {
  if (args.progress != ProgressMode::kAuto) return args.progress;
  if (isatty(STDOUT_FILENO)) return ProgressMode::kLine;
  // The demo is for people; plan output off a terminal is for programs.
  return args.command == "demo" ? ProgressMode::kNone : ProgressMode::kJson;
}

ProgressCallback MakeProgressPrinter(ProgressMode mode) {
  if (mode == ProgressMode::kLine) {
    return [](const planner::v1::Progress& p) {
      std::cout << "\r\033[2K" << ProgressLine(p) << std::flush;
    };
  }
  if (mode == ProgressMode::kJson) {
    return [](const planner::v1::Progress& p) {
      planner::v1::PlanEvent event;
      *event.mutable_progress() = p;
      std::cout << ToJson(event, false) << "\n" << std::flush;
    };
  }
  return nullptr;
}

// One plan through the connection; progress shown as the mode says.
absl::StatusOr<PlanRun> Plan(const Connection& connection, const PlanRequest& request,
                             const CliArgs& args, ProgressMode mode) {
  absl::StatusOr<PlanRun> run =
      RunPlan(connection.channel, request, args.deadline_s, MakeProgressPrinter(mode));
  if (mode == ProgressMode::kLine) std::cout << "\r\033[2K" << std::flush;
  return run;
}

void PrintResult(const PlanResult& result, ProgressMode mode) {
  if (mode == ProgressMode::kJson) {
    // The closing JSON line: the result event without the (long) trajectory; --output has it all.
    planner::v1::PlanEvent event;
    *event.mutable_result() = result;
    event.mutable_result()->clear_trajectory();
    std::cout << ToJson(event, false) << "\n";
  } else {
    std::cout << ResultSummary(result);
  }
}

// Writes every file asked for; each one that cannot be written is named on stderr. false if any.
bool WriteOutputs(const CliArgs& args, const PlanRequest& request,
                  const std::vector<PlotSeries>& series) {
  const PlanResult& first = *series.front().result;
  bool all_written = true;
  auto write = [&](const char* flag, const std::string& path, auto render) {
    if (path.empty()) return;
    if (absl::Status s = WriteTextFile(path, render()); !s.ok()) {
      Fail(kExitWriteFailed, absl::StrCat(flag, ": ", s.message()));
      all_written = false;
    }
  };
  write("--output", args.output_path, [&] { return ToJson(first, true) + "\n"; });
  write("--csv", args.csv_path, [&] { return TrajectoryCsv(first); });
  write("--svg", args.svg_path, [&] { return RenderSvg(request, series); });
  // The exports can fail before writing (a result without latitude/longitude): named the same.
  auto export_to = [&](const char* flag, const std::string& path, auto render) {
    if (path.empty()) return;
    absl::StatusOr<std::string> text = render();
    absl::Status s = text.ok() ? WriteTextFile(path, *text)
                               : absl::Status(text.status().code(),
                                              absl::StrCat(path, ": ", text.status().message()));
    if (!s.ok()) {
      Fail(kExitWriteFailed, absl::StrCat(flag, ": ", s.message()));
      all_written = false;
    }
  };
  export_to("--export-plan", args.export_plan_path, [&] { return QgcPlanJson(request, first); });
  export_to("--geojson", args.geojson_path, [&] { return PlanGeoJson(request, first); });
  return all_written;
}

// Before a plan that may take long: each output's folder can be made and the file opened.
int CheckOutputsWritable(const CliArgs& args) {
  bool ok = true;
  for (const auto& [flag, path] :
       {std::pair<const char*, const std::string&>{"--output", args.output_path},
        {"--csv", args.csv_path},
        {"--svg", args.svg_path},
        {"--export-plan", args.export_plan_path},
        {"--geojson", args.geojson_path}}) {
    if (path.empty()) continue;
    if (absl::Status s = CheckWritable(path); !s.ok()) {
      Fail(kExitWriteFailed, absl::StrCat(flag, ": ", s.message()));
      ok = false;
    }
  }
  return ok ? kExitOk : kExitWriteFailed;
}

// The first result that is not a converged plan meeting its mission decides the exit code.
int NotConvergedExit(const std::vector<const PlanResult*>& results) {
  for (const PlanResult* r : results) {
    if (r->status() == planner::v1::PLAN_STATUS_WAYPOINTS_MISSED) {
      return Fail(kExitWaypointsMissed, absl::StrCat("waypoints missed: ", r->message()));
    }
    if (r->status() == planner::v1::PLAN_STATUS_INFEASIBLE) {
      return Fail(kExitInfeasible, absl::StrCat("infeasible: ", r->message()));
    }
    if (r->status() == planner::v1::PLAN_STATUS_TIME_LIMIT) {
      return Fail(kExitTimeLimit, absl::StrCat("time limit: ", r->message()));
    }
    if (r->status() != planner::v1::PLAN_STATUS_CONVERGED) {
      return Fail(kExitNotConverged,
                  absl::StrCat("not converged: ", planner::v1::PlanStatus_Name(r->status()),
                               " after ", r->iterations(), " iterations",
                               r->message().empty() ? "" : absl::StrCat(" (", r->message(), ")")));
    }
  }
  return kExitOk;
}

absl::StatusOr<PlanRequest> MissionFromArgs(const CliArgs& args) {
  absl::StatusOr<PlanRequest> request = LoadMission(args.mission_path);
  if (!request.ok()) return request.status();
  if (absl::Status s = ApplyOverrides(args, &*request); !s.ok()) return s;
  if (!args.warm_start_path.empty()) {
    absl::StatusOr<planner::v1::WarmStart> warm = ReadWarmStart(args.warm_start_path);
    if (!warm.ok()) return warm.status();
    *request->mutable_warm_start() = std::move(*warm);
  }
  // An --output file can start the next plan (--warm-start).
  if (!args.output_path.empty()) request->set_return_warm_start(true);
  return request;
}

int RunPlanCommand(const CliArgs& args, const Connection& connection, const PlanRequest& request) {
  const ProgressMode mode = ResolveProgress(args);
  absl::StatusOr<PlanRun> run = Plan(connection, request, args, mode);
  if (!run.ok()) return RpcFail(connection.target, run.status());
  PrintResult(run->result, mode);
  if (args.compare_paper) {
    std::cout << PaperComparison({{request.options().algorithm(), &run->result}});
  }
  const bool written = WriteOutputs(args, request, {{"plan", &run->result, &run->progress}});
  const int plan_exit = NotConvergedExit({&run->result});
  return written ? plan_exit : kExitWriteFailed;
}

// Scenario 2 as in the paper's section 5.3: the same mission with MSPDDP and with MSDDP.
int RunDemoCommand(const CliArgs& args, const Connection& connection, const PlanRequest& mission) {
  const ProgressMode mode = ResolveProgress(args);
  std::vector<PlanRun> runs;
  std::vector<planner::v1::Algorithm> algorithms = {planner::v1::ALGORITHM_MSPDDP,
                                                    planner::v1::ALGORITHM_MSDDP};
  for (planner::v1::Algorithm algorithm : algorithms) {
    PlanRequest request = mission;
    request.mutable_options()->set_algorithm(algorithm);
    request.set_request_id(
        absl::StrCat(mission.request_id(), "-", planner::v1::Algorithm_Name(algorithm)));
    absl::StatusOr<PlanRun> run = Plan(connection, request, args, mode);
    if (!run.ok()) return RpcFail(connection.target, run.status());
    runs.push_back(std::move(*run));
  }
  std::cout << PaperComparison(
      {{algorithms[0], &runs[0].result}, {algorithms[1], &runs[1].result}});
  std::vector<PlotSeries> series = {{"MSPDDP", &runs[0].result, &runs[0].progress},
                                    {"MSDDP (fixed 18 s)", &runs[1].result, &runs[1].progress}};
  const bool written = WriteOutputs(args, mission, series);
  if (written && !args.svg_path.empty()) std::cout << "plot written to " << args.svg_path << "\n";
  const int plan_exit = NotConvergedExit({&runs[0].result, &runs[1].result});
  return written ? plan_exit : kExitWriteFailed;
}

int RunInfoCommand(const Connection& connection) {
  absl::StatusOr<planner::v1::ServerInfo> info =
      FetchServerInfo(connection.channel, kInfoDeadline_s);
  if (!info.ok()) return RpcFail(connection.target, info.status());
  std::cout << ToJson(*info, true) << "\n";
  return kExitOk;
}

int RunHealthCommand(const CliArgs& args, const Connection& connection) {
  absl::StatusOr<std::string> status =
      CheckHealth(connection.channel, args.health_service, kInfoDeadline_s);
  if (!status.ok()) return RpcFail(connection.target, status.status());
  std::cout << *status << "\n";
  if (*status != "SERVING") return Fail(kExitNotConverged, "health: " + *status);
  return kExitOk;
}

int Main(int argc, char** argv) {
  absl::StatusOr<CliArgs> args = ParseCliArgs(std::vector<std::string>(argv + 1, argv + argc));
  if (!args.ok()) return Fail(kExitUsage, absl::StrCat(args.status().message(), "\n", UsageText()));
  if (args->command == "version") {
    std::cout << VersionText();
    return kExitOk;
  }
  if (args->command == "help") {
    if (args->help_topic.empty()) {
      std::cout << UsageText();
      return kExitOk;
    }
    absl::StatusOr<std::string> help = CommandHelp(args->help_topic);
    if (!help.ok()) return Fail(kExitUsage, std::string(help.status().message()));
    std::cout << *help;
    return kExitOk;
  }
  PlanRequest request;
  if (args->command == "plan" || args->command == "demo") {
    absl::StatusOr<PlanRequest> loaded = MissionFromArgs(*args);
    if (!loaded.ok()) return Fail(kExitUsage, std::string(loaded.status().message()));
    request = std::move(*loaded);
    // A local mission has no latitude/longitude to export: a usage error, before planning.
    for (const auto& [flag, path] :
         {std::pair<const char*, const std::string&>{"--export-plan", args->export_plan_path},
          {"--geojson", args->geojson_path}}) {
      if (path.empty()) continue;
      if (absl::Status s = CheckPlanExportable(request); !s.ok()) {
        return Fail(kExitUsage, absl::StrCat(flag, ": ", s.message()));
      }
    }
    if (int code = CheckOutputsWritable(*args); code != kExitOk) return code;
  }
  Connection connection;
  if (absl::Status s = Connect(*args, &connection); !s.ok()) {
    // Remote: only the TLS files can fail here, a usage error.
    if (!args->embedded) return Fail(kExitUsage, std::string(s.message()));
    return Fail(kExitRpcError, absl::StrCat("cannot start the embedded planner: ", s.message()));
  }
  if (args->command == "plan") return RunPlanCommand(*args, connection, request);
  if (args->command == "demo") return RunDemoCommand(*args, connection, request);
  if (args->command == "info") return RunInfoCommand(connection);
  return RunHealthCommand(*args, connection);
}

}  // namespace
}  // namespace mspddp::client

int main(int argc, char** argv) { return mspddp::client::Main(argc, argv); }
