#include "tests/reliability/reliability_util.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "tests/support/server_util.h"

namespace mspddp::reliability {
namespace {

namespace gp = google::protobuf;

bool FiniteValue(const gp::Message& m, const gp::Reflection* r, const gp::FieldDescriptor* f,
                 int index) {
  const bool repeated = f->is_repeated();
  if (f->cpp_type() == gp::FieldDescriptor::CPPTYPE_DOUBLE) {
    return std::isfinite(repeated ? r->GetRepeatedDouble(m, f, index) : r->GetDouble(m, f));
  }
  if (f->cpp_type() == gp::FieldDescriptor::CPPTYPE_FLOAT) {
    return std::isfinite(repeated ? r->GetRepeatedFloat(m, f, index) : r->GetFloat(m, f));
  }
  return true;
}

bool AllFiniteAt(const gp::Message& m, const std::string& prefix, std::string* bad_field) {
  const gp::Reflection* r = m.GetReflection();
  std::vector<const gp::FieldDescriptor*> fields;
  r->ListFields(m, &fields);
  for (const gp::FieldDescriptor* f : fields) {
    const int count = f->is_repeated() ? r->FieldSize(m, f) : 1;
    for (int i = 0; i < count; ++i) {
      const std::string path =
          f->is_repeated() ? absl::StrCat(prefix, f->name(), "[", i, "]") : prefix + f->name();
      if (f->cpp_type() == gp::FieldDescriptor::CPPTYPE_MESSAGE) {
        const gp::Message& child =
            f->is_repeated() ? r->GetRepeatedMessage(m, f, i) : r->GetMessage(m, f);
        if (!AllFiniteAt(child, path + ".", bad_field)) return false;
      } else if (!FiniteValue(m, r, f, i)) {
        *bad_field = path;
        return false;
      }
    }
  }
  return true;
}

int Run(const std::string& command, std::string* log) {
  const std::string full = command + " 2>&1";
  FILE* pipe = popen(full.c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[512];
  while (fgets(buffer, sizeof(buffer), pipe) != nullptr) log->append(buffer);
  return pclose(pipe);
}

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace

int64_t ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  int64_t size_pages = 0, resident_pages = 0;
  if (!(statm >> size_pages >> resident_pages)) return 0;
  return resident_pages * sysconf(_SC_PAGESIZE);
}

std::optional<pb::ServerInfo> FetchInfo(pb::TrajectoryPlanner::Stub* stub) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  pb::ServerInfo info;
  if (!stub->GetServerInfo(&context, pb::GetServerInfoRequest(), &info).ok()) return std::nullopt;
  return info;
}

bool WaitReachable(pb::TrajectoryPlanner::Stub* stub, int tries) {
  for (int i = 0; i < tries; ++i) {
    if (FetchInfo(stub).has_value()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

bool WaitIdle(pb::TrajectoryPlanner::Stub* stub, int tries) {
  for (int i = 0; i < tries; ++i) {
    const std::optional<pb::ServerInfo> info = FetchInfo(stub);
    if (info && info->running_calls() == 0 && info->queued_calls() == 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

bool WaitRunning(pb::TrajectoryPlanner::Stub* stub, uint32_t running, int tries) {
  for (int i = 0; i < tries; ++i) {
    const std::optional<pb::ServerInfo> info = FetchInfo(stub);
    if (info && info->running_calls() >= running) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

bool AllFinite(const gp::Message& message, std::string* bad_field) {
  return AllFiniteAt(message, "", bad_field);
}

pb::PlanRequest FarWaypointRequest(uint32_t steps_per_segment, uint32_t max_iterations) {
  pb::PlanRequest request = server::testing::Scenario2Request();
  request.set_request_id("far-waypoint");
  pb::Pose2D* far = request.mutable_waypoints(1)->mutable_pose();
  far->set_x_m(1e6);
  far->set_y_m(1e6);
  far->set_heading_deg(45);
  request.mutable_options()->set_steps_per_segment(server::testing::ScaledSteps(steps_per_segment));
  request.mutable_options()->set_max_iterations(max_iterations);
  request.set_progress_every(1);
  return request;
}

std::optional<TestCerts> MakeTestCerts(std::string* log) {
  static std::atomic<int> counter{0};
  TestCerts c;
  c.dir = absl::StrCat(::testing::TempDir(), "mspddp_certs_", getpid(), "_", counter++);
  const std::string d = c.dir + "/";
  c.ca_cert = d + "ca.pem";
  c.server_cert = d + "server.pem";
  c.server_key = d + "server.key";
  c.client_cert = d + "client.pem";
  c.client_key = d + "client.key";
  c.rogue_ca_cert = d + "rogue_ca.pem";
  c.rogue_client_cert = d + "rogue_client.pem";
  c.rogue_client_key = d + "rogue_client.key";
  if (Run("mkdir -p '" + c.dir + "'", log) != 0) return std::nullopt;
  WriteText(d + "server.ext",
            "subjectAltName=DNS:localhost,IP:127.0.0.1\n"
            "extendedKeyUsage=serverAuth\nbasicConstraints=CA:FALSE\n");
  WriteText(d + "client.ext", "extendedKeyUsage=clientAuth\nbasicConstraints=CA:FALSE\n");
  // P-256 keys: quick to make, and every TLS stack takes them.
  const std::string key = "-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes";
  const std::string ca = "openssl req -x509 " + key + " -days 2 -subj ";
  auto leaf = [&](const std::string& name, const std::string& cn, const std::string& ca_name,
                  const std::string& ext) {
    return absl::StrCat("openssl req ", key, " -subj /CN=", cn, " -keyout ", d, name, ".key -out ",
                        d, name, ".csr && openssl x509 -req -days 2 -in ", d, name, ".csr -CA ", d,
                        ca_name, ".pem -CAkey ", d, ca_name, ".key -CAcreateserial -out ", d, name,
                        ".pem -extfile ", d, ext);
  };
  const std::string script =
      absl::StrCat("set -e; ", ca, "/CN=mspddp-test-ca -keyout ", d, "ca.key -out ", d, "ca.pem; ",
                   ca, "/CN=mspddp-rogue-ca -keyout ", d, "rogue_ca.key -out ", d, "rogue_ca.pem; ",
                   leaf("server", "localhost", "ca", "server.ext"), "; ",
                   leaf("client", "ground-station", "ca", "client.ext"), "; ",
                   leaf("rogue_client", "ground-station", "rogue_ca", "client.ext"));
  if (Run("sh -c '" + script + "'", log) != 0) return std::nullopt;
  return c;
}

}  // namespace mspddp::reliability
