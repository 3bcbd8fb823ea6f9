// Rendering never changes the simulation (issue 16): the same lock-step run with and without the recorder
// (video + frame sheet, or frames only when ffmpeg is missing) gives a bit-identical trace.csv and the same
// metrics.json except what measures the wall clock (wall/CPU time, real-time factors, memory, and the module's
// own packet-timing diagnostics: packet gaps, cycle microseconds, the measured period).
// Exits 77 (CTest: skipped) when this build has no rendering.
#include "check.hpp"
#include "render_test_main.hpp"

#include "naowalk/sim/run_recorder.hpp"
#include "naowalk/sim/scenario.hpp"
#include "naowalk/sim/sim_robot.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <regex>
#include <sstream>
#include <string>

using namespace naowalk;
using namespace naowalk::sim;
namespace fs = std::filesystem;

namespace {

Scenario scenario() {
  Scenario s = builtinScenario("walk-on-spot");
  s.seconds = 3.0;
  s.balance = BalanceMode::Both;
  PushSpec p;
  p.impulse = 1.0;
  p.time = 1.5;
  s.pushes = {p};
  return s;
}

RunOptions options() {
  RunOptions o;
  o.sim = loadSimParameters(defaultParametersPath());
  return o;
}

std::string traceCsv(const RunResult& r) {
  std::ostringstream os;
  writeTraceCsv(r, os);
  return os.str();
}

/// metrics.json without the wall-clock measurements (see the file comment).
std::string metricsWithoutWallClock(const RunResult& r) {
  std::ostringstream os;
  writeMetricsJson(r, os);
  std::string j = os.str();
  static const std::regex wall(
      R"re("(wall_seconds|cpu_seconds|setup_seconds|realtime_factor|cpu_realtime_factor|rss_start_kb|rss_end_kb)": [^,\n]*)re");
  static const std::regex timing(
      R"re("(packet_gaps|last_cycle_us|max_cycle_us|measured_period_ms|period_mismatch)":[^,}]*)re");
  j = std::regex_replace(j, wall, "\"$1\": (wall clock)");
  j = std::regex_replace(j, timing, "\"$1\":(wall clock)");
  return j;
}

}  // namespace

TEST_CASE(video_and_sheet_leave_trace_and_metrics_bit_identical) {
  const RunResult plain = runScenario(scenario(), options());

  const fs::path dir = fs::temp_directory_path() / ("naowalk-render-determinism-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  RecordOptions rec;
  rec.video_path = (dir / "run.mp4").string();
  rec.sheet_frames = 4;
  rec.sheet_path = (dir / "frames.png").string();
  rec.sheet_events = true;
  RunRecorder recorder(rec);
  RunOptions o = options();
  o.observer = recorder.observer();
  // Without ffmpeg the recorder renders nothing; then a bare renderer observes instead, so the run is still a
  // rendered one.
  std::unique_ptr<Renderer> bare;
  int cycles = 0, bare_frames = 0;
  const bool have_ffmpeg = std::system("command -v ffmpeg >/dev/null 2>&1") == 0;
  if (!have_ffmpeg) {
    std::printf("ffmpeg not found: rendering with a bare Renderer instead of the recorder\n");
    o.observer = [&](const CycleObservation& ob) {
      if (!bare) bare = std::make_unique<Renderer>(*ob.robot);
      if (cycles++ % 3 == 0) {
        FrameOverlay ov;
        ov.time = ob.row->time;
        ov.push_force = ob.push_force;
        bare->render(*ob.robot, ov);
        ++bare_frames;
      }
    };
  }
  const RunResult filmed = runScenario(scenario(), o);
  const RecordSummary s = recorder.finish();
  for (const std::string& m : s.messages) std::printf("  %s\n", m.c_str());
  if (have_ffmpeg) {
    CHECK(s.video_written);
    CHECK(s.sheet_written);
    CHECK_EQ(s.video_frames, 90);  // 3 s at 30 fps of simulated time
    CHECK(fs::exists(rec.video_path) && fs::file_size(rec.video_path) > 10000);
    CHECK(fs::exists(rec.sheet_path) && fs::file_size(rec.sheet_path) > 10000);
  } else {
    CHECK_GE(bare_frames, 90);
  }

  CHECK_EQ(plain.trace.size(), filmed.trace.size());
  CHECK(traceCsv(plain) == traceCsv(filmed));
  const std::string a = metricsWithoutWallClock(plain), b = metricsWithoutWallClock(filmed);
  CHECK(a == b);
  if (a != b) std::fprintf(stderr, "--- without\n%s\n--- with\n%s\n", a.c_str(), b.c_str());
  CHECK_EQ(plain.pushes.size(), 1u);
  CHECK_EQ(plain.exchanges.size(), filmed.exchanges.size());
  std::error_code ec;
  fs::remove_all(dir, ec);
}

NAOWALK_RENDER_TEST_MAIN()
