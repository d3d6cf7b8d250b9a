// The plot draws the request's zones (client/svg_plot.cc): exclusion zones filled red with an
// outline, fences dashed green, margins dotted, names as labels, a legend entry per kind, and the
// zones inside the path panel's extent; for the zone sample missions (local form) and a
// geographic request's zones (converted to the plane east/north of home). The planner does not
// plan around zones yet, so the result fed to RenderSvg is made up: straight legs between the
// targets, as the check of the picture needs (tests/client/check_svg.py still passes).
#include <cmath>
#include <regex>
#include <string>
#include <vector>

#include "client/geo_frame.h"
#include "client/output.h"
#include "client/svg_plot.h"
#include "gtest/gtest.h"
#include "tests/client/cli_runner.h"
#include "tests/support/process_util.h"

namespace mspddp::client_test {
namespace {

using planner::v1::PlanRequest;
using planner::v1::PlanResult;
using planner::v1::Progress;

// Straight legs between the targets at 15 m/s, a point every 2 m, each leg a segment; headings
// along the legs. Three progress events, so that the duration panel has its lines.
void MakeResult(const PlanRequest& request, PlanResult* result, std::vector<Progress>* progress) {
  const std::vector<planner::v1::Pose2D> targets = client::TargetsInPlane(request);
  double t_s = 0;
  for (size_t k = 0; k + 1 < targets.size(); ++k) {
    const double dx = targets[k + 1].x_m() - targets[k].x_m();
    const double dy = targets[k + 1].y_m() - targets[k].y_m();
    const double length_m = std::hypot(dx, dy);
    const int steps = std::max(1, static_cast<int>(length_m / 2));
    for (int i = 0; i < steps; ++i) {
      auto* p = result->add_trajectory();
      p->set_t_s(t_s + length_m / 15 * i / steps);
      p->set_x_m(targets[k].x_m() + dx * i / steps);
      p->set_y_m(targets[k].y_m() + dy * i / steps);
      p->set_heading_deg(std::atan2(dy, dx) * 180 / M_PI);
    }
    t_s += length_m / 15;
    auto* segment = result->add_segments();
    segment->set_duration_s(length_m / 15);
    segment->set_initial_duration_s(length_m / 14);
  }
  auto* last = result->add_trajectory();
  last->set_t_s(t_s);
  last->set_x_m(targets.back().x_m());
  last->set_y_m(targets.back().y_m());
  for (int it = 1; it <= 3; ++it) {
    Progress p;
    p.set_iteration(it);
    for (const auto& s : result->segments()) {
      p.add_segment_durations_s(s.duration_s() + (s.initial_duration_s() - s.duration_s()) / it);
    }
    progress->push_back(p);
  }
  result->set_status(planner::v1::PLAN_STATUS_CONVERGED);
}

std::string Render(const PlanRequest& request, const std::string& path) {
  PlanResult result;
  std::vector<Progress> progress;
  MakeResult(request, &result, &progress);
  const std::string svg = client::RenderSvg(request, {{"plan", &result, &progress}});
  EXPECT_TRUE(client::WriteTextFile(path, svg).ok()) << path;
  return svg;
}

int Count(const std::string& text, const std::string& pattern) {
  const std::regex re(pattern);
  return static_cast<int>(
      std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator()));
}

// The path panel's horizontal extent in data units, read from its tick labels is fragile; the
// zones' own pixel positions are checked instead: every zone element lies in the path panel.
void ExpectZonesInPanel(const std::string& svg) {
  const std::regex ellipse(
      "<ellipse class=\"zone\"[^>]*cx=\"([-0-9.]+)\" cy=\"([-0-9.]+)\" "
      "rx=\"([-0-9.]+)\" ry=\"([-0-9.]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), ellipse);
       it != std::sregex_iterator(); ++it) {
    const double cx = std::stod((*it)[1]), cy = std::stod((*it)[2]);
    const double rx = std::stod((*it)[3]), ry = std::stod((*it)[4]);
    EXPECT_GE(cx - rx, 60.0 - 0.5) << it->str();
    EXPECT_LE(cx + rx, 60.0 + 360 + 0.5) << it->str();
    EXPECT_GE(cy - ry, 50.0 - 0.5) << it->str();
    EXPECT_LE(cy + ry, 50.0 + 300 + 0.5) << it->str();
  }
  const std::regex path_point("<path class=\"zone[^\"]*\"[^>]*d=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), path_point);
       it != std::sregex_iterator(); ++it) {
    const std::string d = (*it)[1];
    const std::regex xy("([-0-9.]+),([-0-9.]+)");
    for (auto p = std::sregex_iterator(d.begin(), d.end(), xy); p != std::sregex_iterator(); ++p) {
      EXPECT_GE(std::stod((*p)[1]), 60.0 - 0.5) << d;
      EXPECT_LE(std::stod((*p)[1]), 420.0 + 0.5) << d;
      EXPECT_GE(std::stod((*p)[2]), 50.0 - 0.5) << d;
      EXPECT_LE(std::stod((*p)[2]), 350.0 + 0.5) << d;
    }
  }
}

TEST(ClientZonesSvgTest, SurveyDrawsTheFenceTheCirclesTheirMarginsAndNames) {
  const PlanRequest request =
      ParseJson<PlanRequest>(testing_util::ReadFile(Mission("zones_survey.json")));
  ASSERT_EQ(request.zones_size(), 3);
  const std::string path = testing_util::UniqueTempPath("_zones_survey.svg");
  const std::string svg = Render(request, path);
  // Two exclusion circles filled red; the fence a dashed green path.
  EXPECT_EQ(Count(svg, "<ellipse class=\"zone\"[^>]*fill=\"#d62728\" fill-opacity"), 2);
  EXPECT_EQ(Count(svg, "<path class=\"zone\"[^>]*stroke=\"#2ca02c\"[^>]*stroke-dasharray"), 1);
  // Margins: two circles outwards (radius + 10 m), the fence's inwards.
  EXPECT_EQ(Count(svg, "<ellipse class=\"zone-margin\""), 2);
  EXPECT_EQ(Count(svg, "<path class=\"zone-margin\""), 1);
  for (const char* name : {">tower</text>", ">antenna</text>", ">survey fence</text>"}) {
    EXPECT_NE(svg.find(name), std::string::npos) << name;
  }
  for (const char* key :
       {">exclusion zone</text>", ">inclusion zone (fence)</text>", ">zone margin</text>"}) {
    EXPECT_NE(svg.find(key), std::string::npos) << key;
  }
  ExpectZonesInPanel(svg);
  const testing_util::ProcessResult check = CheckSvg(path, {"1"});
  EXPECT_EQ(check.exit_code, 0) << Describe(check);
}

TEST(ClientZonesSvgTest, CorridorDrawsBothPolygonsInsideTheExtent) {
  const PlanRequest request =
      ParseJson<PlanRequest>(testing_util::ReadFile(Mission("zones_corridor.json")));
  ASSERT_EQ(request.zones_size(), 2);
  const std::string path = testing_util::UniqueTempPath("_zones_corridor.svg");
  const std::string svg = Render(request, path);
  EXPECT_EQ(Count(svg, "<path class=\"zone\"[^>]*fill=\"#d62728\""), 2);
  EXPECT_EQ(Count(svg, "<path class=\"zone-margin\""), 2);
  EXPECT_NE(svg.find(">north block</text>"), std::string::npos);
  EXPECT_NE(svg.find(">south block</text>"), std::string::npos);
  EXPECT_EQ(svg.find(">inclusion zone (fence)</text>"), std::string::npos);
  ExpectZonesInPanel(svg);
  const testing_util::ProcessResult check = CheckSvg(path, {"1"});
  EXPECT_EQ(check.exit_code, 0) << Describe(check);
}

// A geographic request's zones: converted to the plane east/north of home, where the targets
// (and the server's trajectory x/y) are.
TEST(ClientZonesSvgTest, GeographicZonesAreDrawnInThePlaneOfHome) {
  PlanRequest request =
      ParseJson<PlanRequest>(testing_util::ReadFile(Mission("survey_geographic.json")));
  const client::GeoFrame frame(request.home());
  auto* circle = request.add_zones();
  circle->set_name("mast");
  circle->set_margin_m(15);
  const client::GeoPoint center = frame.ToGeo(150, 100);
  circle->mutable_circle()->mutable_center_geo()->set_latitude_deg(center.latitude_deg);
  circle->mutable_circle()->mutable_center_geo()->set_longitude_deg(center.longitude_deg);
  circle->mutable_circle()->set_radius_m(40);
  auto* fence = request.add_zones();
  fence->set_name("fence");
  fence->set_inclusion(true);
  for (const auto& [x, y] :
       std::vector<std::pair<double, double>>{{-100, -100}, {700, -100}, {700, 650}, {-100, 650}}) {
    const client::GeoPoint g = frame.ToGeo(x, y);
    auto* v = fence->mutable_polygon()->add_vertices_geo();
    v->set_latitude_deg(g.latitude_deg);
    v->set_longitude_deg(g.longitude_deg);
  }
  const std::string path = testing_util::UniqueTempPath("_zones_geo.svg");
  const std::string svg = Render(request, path);
  EXPECT_EQ(Count(svg, "<ellipse class=\"zone\""), 1);
  EXPECT_EQ(Count(svg, "<path class=\"zone\""), 1);
  EXPECT_NE(svg.find(">mast</text>"), std::string::npos);
  // The circle's centre is where (150, 100) m is on the panel: between start (0, 0) and the
  // fence's corners, and its rx/ry 40 m at the panel's scale, not 0 (a missing conversion).
  const std::regex ellipse("<ellipse class=\"zone\"[^>]*rx=\"([-0-9.]+)\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, ellipse));
  EXPECT_GT(std::stod(m[1]), 5.0);
  ExpectZonesInPanel(svg);
  const testing_util::ProcessResult check = CheckSvg(path, {"1"});
  EXPECT_EQ(check.exit_code, 0) << Describe(check);
}

}  // namespace
}  // namespace mspddp::client_test
