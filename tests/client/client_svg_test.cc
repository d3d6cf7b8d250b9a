// The plot and the progress line of long missions (examples/missions/zigzag_100.json, and a
// 1000-waypoint zigzag written by scripts/zigzag_mission.py): waypoint labels thinned, the
// duration panel summarised over the segments, every text on the canvas
// (tests/client/check_svg.py), the terminal's progress line short.
#include <algorithm>
#include <regex>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "gtest/gtest.h"
#include "tests/client/cli_runner.h"
#include "tests/support/process_util.h"

namespace mspddp::client_test {
namespace {

using testing_util::ProcessResult;
using testing_util::ReadFile;
using testing_util::UniqueTempPath;

// Ticks, titles and axis labels of three panels, the labels, the key and the legend.
constexpr char kMaxTexts[] = "80";
constexpr int kMaxWaypointLabels = 18;  // 20 with start and goal

// The numbers of the waypoints labelled "WPn" in the SVG.
std::vector<int> WaypointLabels(const std::string& svg) {
  std::vector<int> numbers;
  const std::regex label(">WP([0-9]+)</text>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), label); it != std::sregex_iterator();
       ++it) {
    numbers.push_back(std::stoi((*it)[1]));
  }
  return numbers;
}

// Plots the mission (a few iterations: the plot's layout, not the optimum, is under test).
std::string PlotLongMission(const std::string& mission, const std::string& steps,
                            ProcessResult* run) {
  const std::string svg = UniqueTempPath(".svg");
  *run = Client({"plan", "--embedded", "--mission", mission, "--svg", svg, "--max-iterations", "3",
                 "--steps-per-segment", steps, "--progress", "line"});
  // 1: not converged in 3 iterations; the plot is written all the same.
  EXPECT_TRUE(run->exit_code == 0 || run->exit_code == 1 || run->exit_code == 6) << Describe(*run);
  return svg;
}

void ExpectReadablePlot(const std::string& svg_path, int waypoints) {
  const std::string svg = ReadFile(svg_path);
  ASSERT_NE(svg.find("</svg>"), std::string::npos) << svg_path;
  const std::vector<int> labels = WaypointLabels(svg);
  EXPECT_LE(labels.size(), static_cast<size_t>(kMaxWaypointLabels)) << svg_path;
  EXPECT_GE(labels.size(), 5u) << svg_path;
  // Spread over the whole mission, not bunched at its start.
  EXPECT_GE(*std::max_element(labels.begin(), labels.end()), waypoints * 3 / 4) << svg_path;
  // The summary panel: durations over the segment's index, no per-segment legend.
  EXPECT_NE(svg.find(">segment</text>"), std::string::npos) << svg_path;
  EXPECT_EQ(svg.find(">TS13</text>"), std::string::npos) << svg_path;
  const ProcessResult check = CheckSvg(svg_path, {"1", "--max-texts", kMaxTexts});
  EXPECT_EQ(check.exit_code, 0) << Describe(check);
}

// Each progress line the terminal sees (between the "\r\033[2K" that clears it) fits 100 columns.
void ExpectShortProgressLines(const std::string& out) {
  int lines = 0;
  for (absl::string_view chunk : absl::StrSplit(out, "\r\033[2K")) {
    if (!absl::StartsWith(chunk, "iter ")) continue;
    ++lines;
    EXPECT_LE(chunk.size(), 100u) << chunk.substr(0, 300);
    EXPECT_NE(chunk.find("median"), absl::string_view::npos) << chunk.substr(0, 300);
  }
  EXPECT_GE(lines, 1) << out.substr(0, 2000);
}

TEST(ClientSvgTest, HundredWaypointPlotIsReadable) {
  ProcessResult run;
  const std::string svg = PlotLongMission(Mission("zigzag_100.json"), "60", &run);
  ExpectReadablePlot(svg, 100);
  ExpectShortProgressLines(run.out);
}

TEST(ClientSvgTest, ThousandWaypointPlotIsReadable) {
  const std::string mission = UniqueTempPath(".json");
  ASSERT_EQ(testing_util::RunProcess({"/bin/sh", "-c",
                                      std::string(MSPDDP_PYTHON) + " " + MSPDDP_SOURCE_DIR +
                                          "/scripts/zigzag_mission.py 1000 > " + mission})
                .exit_code,
            0);
  ProcessResult run;
  const std::string svg = PlotLongMission(mission, "20", &run);
  ExpectReadablePlot(svg, 1000);
  ExpectShortProgressLines(run.out);
}

// Few segments keep the paper's panel: each segment's duration over the iterations, named TSn.
TEST(ClientSvgTest, ScenarioTwoKeepsTheDurationsOverTheIterations) {
  const std::string svg = UniqueTempPath(".svg");
  const ProcessResult r =
      Client({"plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--svg", svg,
              "--progress", "none"});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const std::string text = ReadFile(svg);
  for (const char* label : {">TS1</text>", ">TS3</text>", ">iteration</text>", ">WP1</text>",
                            ">WP2</text>", ">start</text>", ">goal</text>"}) {
    EXPECT_NE(text.find(label), std::string::npos) << label;
  }
  EXPECT_EQ(text.find("stretched"), std::string::npos);
  const ProcessResult check = CheckSvg(svg, {"1", "--max-texts", kMaxTexts});
  EXPECT_EQ(check.exit_code, 0) << Describe(check);
}

// The checker's text rules can fail: a label off the canvas, and too many texts.
TEST(ClientSvgTest, CheckerRejectsTextOutsideTheCanvasAndTooManyTexts) {
  const std::string svg = UniqueTempPath(".svg");
  std::string body =
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"100\" height=\"100\">"
      "<text x=\"10\" y=\"20\">(a) flight path (b) heading (c) segment durations WP1 goal</text>"
      "<polyline points=\"1,1 2,2\"/><polyline points=\"1,1 2,2\"/><polyline points=\"1,1 2,2\"/>"
      "<polyline points=\"1,1 2,2\"/><polygon/><polygon/><polygon/></svg>";
  ASSERT_EQ(
      testing_util::RunProcess({"/bin/sh", "-c", "cat > " + svg + " <<'EOF'\n" + body + "\nEOF"})
          .exit_code,
      0);
  const ProcessResult wide = CheckSvg(svg, {"1"});
  EXPECT_NE(wide.exit_code, 0) << Describe(wide);
  EXPECT_NE(wide.out.find("outside the 100x100 canvas"), std::string::npos) << wide.out;
  const ProcessResult many = CheckSvg(svg, {"1", "--max-texts", "0"});
  EXPECT_NE(many.out.find("more than 0"), std::string::npos) << many.out;
}

}  // namespace
}  // namespace mspddp::client_test
