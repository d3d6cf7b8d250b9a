#include "client/help_text.h"

#include <map>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/cli_args.h"
#include "client/vehicle_flags.h"

#ifndef MSPDDP_VERSION
#define MSPDDP_VERSION "0.0.0"
#endif

namespace mspddp::client {
namespace {

constexpr char kConnectionFlags[] =
    "  --server TARGET        gRPC target (default localhost:50051); dns:///host:port balances\n"
    "                         calls over every address with round_robin\n"
    "  --embedded             run the planner service in-process (no server needed)\n"
    "  --tls-ca FILE          use TLS; the server's certificate must chain to this PEM CA\n"
    "                         (without it, but with another --tls-* flag: the system's roots)\n"
    "  --tls-cert FILE --tls-key FILE   client certificate for mutual TLS\n"
    "  --tls-server-name NAME name the server's certificate must carry, if not the host\n";

constexpr char kPlanFlags[] =
    "  --mission FILE         the mission: a PlanRequest in protobuf JSON (required)\n"
    "  --output FILE          PlanResult as protobuf JSON (proto field names), with the plan's\n"
    "                         warm_start for a later --warm-start\n"
    "  --warm-start FILE      re-plan from an earlier --output: legs the edit did not change\n"
    "                         are kept as they were (pinned mode, no zones), the rest start\n"
    "                         from the earlier plan (matched by leg after an insert or\n"
    "                         delete); it must have as many steps per segment\n"
    "  --csv FILE             trajectory as CSV: t_s,x_m,y_m,heading_deg,lateral_accel,z_m,\n"
    "                         climb_rate_m_s,ground_speed_m_s,course_deg\n"
    "  --svg FILE             plot: path, heading over time, segment durations; zones;\n"
    "                         altitude over time (3D plans)\n"
    "  --export-plan FILE     QGroundControl .plan (geographic missions only, else exit 2):\n"
    "                         NAV_WAYPOINT items along the path, a point where the heading\n"
    "                         turned 15 deg, the path left the chord by 2 m, or after 200 m;\n"
    "                         acceptance radius half the shorter chord, 1-255 m; altitudes\n"
    "                         in the mission's reference; zones as the geofence\n"
    "  --geojson FILE         GeoJSON (RFC 7946, WGS84; geographic missions only, else exit\n"
    "                         2): trajectory with times, waypoints with met/missed, zones\n"
    "                         (a missing parent folder is created; a file that cannot be\n"
    "                         written is an error naming it, exit 7)\n"
    "  --deadline SECONDS     RPC deadline (default: none)\n"
    "  --progress MODE        auto (default: line on a terminal, JSON lines otherwise), line,\n"
    "                         json, none\n"
    "  --progress-every N     a progress event every N iterations (default: the server's, 1)\n"
    "  --trajectory-stride N  every N-th trajectory point of each segment, and the last\n"
    "                         (default 1: every point)\n"
    "  --request-id ID        the request's id (default: the mission file's)\n";

// Units and defaults of the SolverOptions flags, as planner.proto documents them; a field not
// listed here still gets its flag (from the descriptor), shown with its type.
const std::map<std::string, std::string>& SolverOptionNotes() {
  static const std::map<std::string, std::string> kNotes = {
      {"steps_per_segment", "steps per segment (default 180)"},
      {"initial_segment_duration_s",
       "s (default: MSPDDP the leg's flight time along its biarc; MSDDP 18)"},
      {"min_segment_duration_s", "seconds (default 5)"},
      {"max_segment_duration_s", "seconds (default 38)"},
      {"max_iterations", "of the whole plan (default: 200 a solve, 5000 a plan)"},
      {"tolerance", "convergence tolerance on the cost change (default 1e-5)"},
      {"waypoint_weight", "endpoint weight per segment (default 20)"},
      {"control_weight", "R, weight of the control effort (default 0.01)"},
      {"hard_waypoints", "true|false: every waypoint a hard constraint (default false)"},
      {"continuous_path", "true|false: the same as --shooting continuous (default false)"},
      {"waypoint_tolerance_m", "metres: a waypoint counts as met within this (default 1)"},
      {"heading_tolerance_deg", "degrees: ... and its heading within this (default 5)"},
      {"time_weight", "cost per second of flight (default 0)"},
      {"climb_weight", "R on the climb rate, 3D plans (default 1)"},
      {"shooting", "pinned|continuous (default continuous)"},
  };
  return kNotes;
}

std::string SolverOptionLines() {
  std::string out;
  for (const std::string& flag : OverrideFlagNames()) {
    std::string field = flag.substr(2);
    for (char& c : field) c = c == '-' ? '_' : c;
    const auto note = SolverOptionNotes().find(field);
    absl::StrAppendFormat(&out, "  %-30s %s\n", absl::StrCat(flag, " V"),
                          note == SolverOptionNotes().end() ? "see planner.proto" : note->second);
  }
  return out;
}

std::string VehicleFlagLines() {
  std::string out;
  for (const VehicleFlag& f : VehicleFlags()) {
    absl::StrAppendFormat(&out, "  %-30s %s: %s\n", absl::StrCat("--", f.flag, " V"), f.unit,
                          f.help);
  }
  absl::StrAppendFormat(&out,
                        "  %-30s m/s: the air over the ground, east and north (default: calm)\n",
                        "--wind EAST,NORTH");
  return out;
}

std::vector<std::string> VehicleFlagNames() {
  std::vector<std::string> names;
  for (const VehicleFlag& f : VehicleFlags()) names.push_back(absl::StrCat("--", f.flag));
  names.push_back("--wind");
  return names;
}

// "title  word word ..." in lines of at most 100 columns, the words from column 25.
std::string Wrapped(const std::string& title, const std::vector<std::string>& words) {
  std::string out = absl::StrFormat("  %-23s", title), line_start = std::string(25, ' ');
  size_t column = out.size();
  for (size_t i = 0; i < words.size(); ++i) {
    if (i > 0 && column + 1 + words[i].size() > 100) {
      absl::StrAppend(&out, "\n", line_start);
      column = line_start.size();
    } else if (i > 0) {
      out += ' ';
      ++column;
    }
    out += words[i];
    column += words[i].size();
  }
  return out + "\n";
}

constexpr char kExitStatus[] =
    "exit status: 0 converged (or healthy), 1 not converged (or not serving), 2 usage or\n"
    "mission file error, 3 invalid request, 4 server unreachable, 5 other RPC error,\n"
    "6 converged but a waypoint or the goal missed (see --waypoint-tolerance-m,\n"
    "--heading-tolerance-deg), 7 an --output, --csv, --svg, --export-plan or --geojson file\n"
    "could not be written (each one named on stderr; the others are still written),\n"
    "8 infeasible: no path keeps the zones, or the plan does not (the leg or zone named),\n"
    "9 the server's time limit on a solve ran out (the plan so far is written; see info)\n";

std::string PlanHelp() {
  return absl::StrCat(
      "usage: mspddp-client plan --mission FILE [--server HOST:PORT | --embedded] [options]\n"
      "Plans the mission, shows progress, prints a summary and writes the files asked for.\n\n",
      kPlanFlags,
      "  --algorithm NAME       mspddp (segment durations optimised) or msddp (fixed)\n"
      "                         (default: the mission file's, else mspddp)\n"
      "  --compare-paper        print the result next to the paper's scenario 2 (Table 4)\n\n"
      "vehicle (override the mission file's vehicle):\n",
      VehicleFlagLines(), "\nsolver options (override the mission file's options):\n",
      SolverOptionLines(), "\nconnection:\n", kConnectionFlags, "\n", kExitStatus);
}

std::string DemoHelp() {
  return absl::StrCat(
      "usage: mspddp-client demo --mission FILE [--server HOST:PORT | --embedded] [options]\n"
      "Plans FILE twice, with MSPDDP and with MSDDP, and prints both next to the paper's\n"
      "scenario 2 (Table 4); --svg plots both.\n\n",
      kPlanFlags, "\nvehicle (override the mission file's vehicle):\n", VehicleFlagLines(),
      "\nsolver options (override the mission file's options):\n", SolverOptionLines(),
      "\nconnection:\n", kConnectionFlags, "\n", kExitStatus);
}

std::string InfoHelp() {
  return absl::StrCat(
      "usage: mspddp-client info [--server HOST:PORT | --embedded]\n"
      "Prints the server's GetServerInfo (version, algorithms, limits, workers, instance id,\n"
      "load) as JSON; waits at most 5 s.\n\n",
      kConnectionFlags,
      "\nexit status: 0 printed, 4 server unreachable, 5 other RPC error, 2 usage error\n");
}

std::string HealthHelp() {
  return absl::StrCat(
      "usage: mspddp-client health [--server HOST:PORT | --embedded] [--service NAME]\n"
      "Asks grpc.health.v1 and prints the status (SERVING, NOT_SERVING ...); waits at most 5 s.\n"
      "\n"
      "  --service NAME         the service asked about (default \"\": the whole server)\n",
      kConnectionFlags,
      "\nexit status: 0 SERVING, 1 any other status, 4 server unreachable, 5 other RPC error,\n"
      "2 usage error\n");
}

}  // namespace

std::string UsageText() {
  return absl::StrCat(
      "usage:\n"
      "  mspddp-client plan   --mission FILE [--server HOST:PORT | --embedded] [options]\n"
      "  mspddp-client demo   --mission FILE [--server HOST:PORT | --embedded] [options]\n"
      "                       (plans FILE with MSPDDP and MSDDP, prints both next to the paper)\n"
      "  mspddp-client info   [--server HOST:PORT | --embedded]\n"
      "  mspddp-client health [--server HOST:PORT | --embedded] [--service NAME]\n"
      "  mspddp-client --version\n"
      "\n"
      "mspddp-client COMMAND --help (or: help COMMAND) shows a command's flags with their units\n"
      "and defaults.\n\n",
      kConnectionFlags, kPlanFlags,
      "  --algorithm NAME       mspddp or msddp   --compare-paper: next to the paper's Table 4\n",
      Wrapped("vehicle:", VehicleFlagNames()), Wrapped("solver options:", OverrideFlagNames()),
      "\n", kExitStatus);
}

absl::StatusOr<std::string> CommandHelp(const std::string& command) {
  if (command == "plan") return PlanHelp();
  if (command == "demo") return DemoHelp();
  if (command == "info") return InfoHelp();
  if (command == "health") return HealthHelp();
  return absl::InvalidArgumentError(
      absl::StrCat("help: unknown command '", command, "' (plan, demo, info, health)"));
}

std::string VersionText() { return absl::StrCat("mspddp-client ", MSPDDP_VERSION, "\n"); }

}  // namespace mspddp::client
