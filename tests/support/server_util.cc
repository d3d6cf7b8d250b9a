#include "tests/support/server_util.h"

#include <algorithm>
#include <thread>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/support/error_details.h"
#include "server/geo.h"

namespace mspddp::server::testing {

std::unique_ptr<PlannerServer> StartLoopbackServer(ServerConfig config) {
  config.listen_address = "127.0.0.1:0";
  auto server = PlannerServer::Start(config);
  if (!server.ok()) return nullptr;
  return std::move(*server);
}

std::shared_ptr<grpc::Channel> LoopbackChannel(int port) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  return grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(port),
                                   grpc::InsecureChannelCredentials(), args);
}

namespace {
void SetPose(pb::Pose2D* pose, double x_m, double y_m, double heading_deg) {
  pose->set_x_m(x_m);
  pose->set_y_m(y_m);
  pose->set_heading_deg(heading_deg);
}
}  // namespace

pb::PlanRequest Scenario2Request() {
  pb::PlanRequest request;
  request.set_request_id("scenario2");
  SetPose(request.mutable_start(), 0, 0, 0);
  SetPose(request.add_waypoints()->mutable_pose(), 8, 12, 60);
  SetPose(request.add_waypoints()->mutable_pose(), 23, 18, 30);
  SetPose(request.mutable_goal(), 28, 33, 90);
  request.mutable_options()->set_algorithm(pb::ALGORITHM_MSPDDP);
  request.mutable_options()->set_shooting(pb::SHOOTING_PINNED);  // the paper's formulation
  return request;
}

namespace {
void SetGeoPose(const LocalFrame& frame, const pb::Pose2D& local, double height_above_home_m,
                pb::GeoPose* geo) {
  const LatLon lat_lon = frame.ToLatLon(local.x_m(), local.y_m(), height_above_home_m);
  geo->set_latitude_deg(lat_lon.latitude_deg);
  geo->set_longitude_deg(lat_lon.longitude_deg);
  geo->set_altitude_m(height_above_home_m);
  geo->set_heading_deg(LocalToCompassHeadingDeg(local.heading_deg()));
}
}  // namespace

pb::PlanRequest ToGeographicRequest(const pb::PlanRequest& local,
                                    const std::vector<double>& heights_above_home_m) {
  const LocalFrame frame(kHomeLatitude_deg, kHomeLongitude_deg, kHomeAltitude_m);
  auto height = [&](size_t i) {
    return i < heights_above_home_m.size() ? heights_above_home_m[i] : 0.0;
  };
  pb::PlanRequest geo = local;
  // The same vehicle: a geographic request without one would fly a fixed-wing's defaults.
  if (geo.vehicle().speed_m_s() == 0) geo.mutable_vehicle()->set_speed_m_s(1.0);
  if (geo.vehicle().max_lateral_accel_deg_s2() == 0 &&
      !geo.vehicle().has_max_lateral_accel_m_s2() && !geo.vehicle().has_max_bank_angle_deg() &&
      !geo.vehicle().has_min_turn_radius_m()) {
    geo.mutable_vehicle()->set_max_lateral_accel_deg_s2(30.0);
  }
  geo.mutable_home()->set_latitude_deg(kHomeLatitude_deg);
  geo.mutable_home()->set_longitude_deg(kHomeLongitude_deg);
  geo.mutable_home()->set_altitude_m(kHomeAltitude_m);
  geo.set_altitude_reference(pb::ALTITUDE_REFERENCE_HOME);
  SetGeoPose(frame, local.start(), height(0), geo.mutable_start_geo());
  geo.clear_start();
  for (int i = 0; i < geo.waypoints_size(); ++i) {
    SetGeoPose(frame, local.waypoints(i).pose(), height(i + 1),
               geo.mutable_waypoints(i)->mutable_geo_pose());
    geo.mutable_waypoints(i)->clear_pose();
  }
  SetGeoPose(frame, local.goal(), height(local.waypoints_size() + 1), geo.mutable_goal_geo());
  geo.clear_goal();
  return geo;
}

uint32_t ScaledSteps(uint32_t steps_per_segment) {
  return std::max<uint32_t>(1, steps_per_segment / kSanitizerSlowdown);
}

pb::PlanRequest SlowRequest(uint32_t max_iterations, uint32_t steps_per_segment,
                            int extra_waypoints) {
  pb::PlanRequest request = Scenario2Request();
  request.set_request_id("slow");
  // Further waypoints 10 m apart beyond scenario 2's goal, then the goal past them.
  for (int i = 0; i < extra_waypoints; ++i) {
    SetPose(request.add_waypoints()->mutable_pose(), 28.0 + 10 * (i + 1), 33.0 + 5 * (i % 2), 0);
  }
  if (extra_waypoints > 0)
    SetPose(request.mutable_goal(), 28.0 + 10 * (extra_waypoints + 1), 40, 90);
  request.mutable_options()->set_steps_per_segment(ScaledSteps(steps_per_segment));
  request.mutable_options()->set_max_iterations(max_iterations);
  // The paper's 18 s start, far from these legs' optimum: the default start, from each segment's
  // biarc, converges within the iteration limits these tests rely on reaching.
  request.mutable_options()->set_initial_segment_duration_s(18);
  request.set_progress_every(1);
  return request;
}

const pb::PlanResult* CallOutcome::result() const {
  if (events.empty() || !events.back().has_result()) return nullptr;
  return &events.back().result();
}

CallOutcome Plan(pb::TrajectoryPlanner::Stub* stub, const pb::PlanRequest& request,
                 std::optional<std::chrono::milliseconds> timeout) {
  grpc::ClientContext context;
  if (timeout) context.set_deadline(std::chrono::system_clock::now() + *timeout);
  CallOutcome outcome;
  auto reader = stub->PlanTrajectory(&context, request);
  pb::PlanEvent event;
  while (reader->Read(&event)) outcome.events.push_back(event);
  outcome.status = reader->Finish();
  return outcome;
}

StreamingCall::StreamingCall(pb::TrajectoryPlanner::Stub* stub, const pb::PlanRequest& request,
                             std::chrono::milliseconds timeout) {
  context_.set_deadline(std::chrono::system_clock::now() + timeout);
  reader_ = stub->PlanTrajectory(&context_, request);
}

bool StreamingCall::ReadUntil(bool (pb::PlanEvent::*has)() const) {
  pb::PlanEvent event;
  while (reader_->Read(&event)) {
    events_.push_back(event);
    if ((event.*has)()) return true;
  }
  return false;
}

CallOutcome StreamingCall::Finish() {
  pb::PlanEvent event;
  while (reader_->Read(&event)) events_.push_back(event);
  CallOutcome outcome;
  outcome.status = reader_->Finish();
  outcome.events = events_;
  return outcome;
}

bool WaitForQueued(pb::TrajectoryPlanner::Stub* stub, uint32_t queued, int tries) {
  for (int i = 0; i < tries; ++i) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    pb::ServerInfo info;
    if (stub->GetServerInfo(&context, pb::GetServerInfoRequest(), &info).ok() &&
        info.queued_calls() == queued) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

std::vector<std::string> BadRequestFields(const grpc::Status& status) {
  google::rpc::Status details;
  google::rpc::BadRequest bad;
  std::vector<std::string> fields;
  if (grpc::ExtractErrorDetails(status, &details).ok() && details.details_size() == 1 &&
      details.details(0).UnpackTo(&bad)) {
    for (const auto& v : bad.field_violations()) fields.push_back(v.field());
  }
  return fields;
}

}  // namespace mspddp::server::testing
