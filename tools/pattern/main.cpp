// naowalk-pattern — run the walking engine open loop (no robot: the sensor frame echoes the commands) and
// write the pattern as CSV, or a one-line JSON summary of its tracking quality.
//
//   naowalk-pattern --walk-on-spot --seconds 10 [--out FILE]
//   naowalk-pattern --velocity 0.1 0 0 --seconds 10 --summary
#include "naowalk/walking_engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cerrno>
#include <exception>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: naowalk-pattern [--walk-on-spot | --velocity VX VY VTH] [--seconds S]\n"
               "                       [--out FILE] [--summary]\n"
               "  --walk-on-spot       step in place (default)\n"
               "  --velocity VX VY VTH walk at VX, VY [m/s] and VTH [rad/s]\n"
               "  --seconds S          duration of the pattern (default 10)\n"
               "  --out FILE           write the CSV there instead of stdout\n"
               "  --summary            print a one-line JSON summary instead of the CSV\n"
               "  --list-parameters    print the engine parameters (name, default, unit, meaning) as Markdown\n");
}

bool parseDouble(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(out);
}

struct Stats {
  double sum_sq = 0.0, max_abs = 0.0;
  long n = 0;
  void add(double e) {
    sum_sq += e * e;
    max_abs = std::max(max_abs, std::fabs(e));
    ++n;
  }
  double rms() const { return n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0; }
};

}  // namespace

int main(int argc, char** argv) {
  using namespace naowalk;
  WalkRequest request = WalkRequest::walkOnSpot();
  const char* mode = "walk-on-spot";
  double seconds = 10.0;
  const char* out_path = nullptr;
  bool summary = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--walk-on-spot") {
      request = WalkRequest::walkOnSpot();
      mode = "walk-on-spot";
    } else if (a == "--velocity" && i + 3 < argc) {
      double vx, vy, vth;
      if (!parseDouble(argv[i + 1], vx) || !parseDouble(argv[i + 2], vy) || !parseDouble(argv[i + 3], vth)) {
        std::fprintf(stderr, "naowalk-pattern: --velocity needs three finite numbers\n");
        return 2;
      }
      request = WalkRequest::velocity(vx, vy, vth);
      mode = "velocity";
      i += 3;
    } else if (a == "--seconds" && i + 1 < argc) {
      if (!parseDouble(argv[++i], seconds) || seconds <= 0.0 || seconds > 3600.0) {
        std::fprintf(stderr, "naowalk-pattern: --seconds must be in (0, 3600]\n");
        return 2;
      }
    } else if (a == "--out" && i + 1 < argc) {
      out_path = argv[++i];
    } else if (a == "--summary") {
      summary = true;
    } else if (a == "--list-parameters") {
      WalkingEngine::Parameters defaults;
      std::printf("| name | default | unit | meaning |\n|---|---|---|---|\n");
      visitParameters(defaults, [](const char* name, auto& value, const char* unit, const char* meaning) {
        using V = std::decay_t<decltype(value)>;
        if constexpr (std::is_same_v<V, double>)
          std::printf("| `%s` | %g | %s | %s |\n", name, value, unit, meaning);
        else
          std::printf("| `%s` | %d | %s | %s |\n", name, static_cast<int>(value), unit, meaning);
      });
      return 0;
    } else if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else {
      std::fprintf(stderr, "naowalk-pattern: unknown or incomplete argument '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }

  WalkingEngine::Parameters params;
  std::unique_ptr<WalkingEngine> engine;
  try {
    engine = std::make_unique<WalkingEngine>(params);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "naowalk-pattern: %s\n", e.what());
    return 1;
  }

  std::FILE* out = stdout;
  if (!summary && out_path) {
    out = std::fopen(out_path, "w");
    if (!out) {
      std::fprintf(stderr, "naowalk-pattern: cannot write %s: %s\n", out_path, std::strerror(errno));
      return 1;
    }
  }
  if (!summary) {
    std::fprintf(out, "t,support,zmp_ref_x,zmp_ref_y,zmp_x,zmp_y,com_x,com_y,com_z,"
                      "lfoot_x,lfoot_y,lfoot_z,rfoot_x,rfoot_y,rfoot_z");
    for (std::size_t j = 0; j < kJointCount; ++j) std::fprintf(out, ",%s", jointName(static_cast<Joint>(j)));
    std::fprintf(out, ",lfoot_yaw,rfoot_yaw,torso_x,torso_y,torso_yaw\n");
  }

  const double T = params.cycle_time;
  const long cycles = std::lround(seconds / T);
  const double settle = std::min(2.0, 0.3 * seconds);  // transient excluded from the statistics
  const double ss = (1.0 - params.planner.double_support_share) * params.planner.step_duration;
  Stats all, mid;
  double com_y_min = 1e9, com_y_max = -1e9, max_residual = 0.0;
  long unreachable = 0, out_of_limits = 0, exchanges = 0;
  std::vector<double> cycle_us;
  cycle_us.reserve(static_cast<std::size_t>(cycles));
  Support last_support = Support::Double;

  SensorFrame sensors;
  for (long k = 0; k < cycles; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const MotorCommand cmd = engine->step(sensors, request);
    cycle_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    sensors.position = cmd.position;  // open loop: the "robot" follows the command exactly
    sensors.time = static_cast<double>(k + 1) * T;
    const Telemetry& tm = engine->telemetry();

    for (std::size_t j = 0; j < kJointCount; ++j) {
      const JointLimit& lim = jointLimit(static_cast<Joint>(j));
      out_of_limits += (cmd.position[j] < lim.min || cmd.position[j] > lim.max) ? 1 : 0;
    }
    unreachable += tm.ik_unreachable ? 1 : 0;
    max_residual = std::max(max_residual, tm.com_placement_residual);
    if (tm.support != Support::Double && tm.support != last_support) ++exchanges;
    if (tm.support != Support::Double) last_support = tm.support;
    if (tm.time > settle) {
      const double e = tm.zmp.y() - tm.zmp_reference.y();
      all.add(e);
      if (tm.support != Support::Double && tm.time_to_exchange > 0.25 * ss && tm.time_to_exchange < 0.75 * ss)
        mid.add(e);
      com_y_min = std::min(com_y_min, tm.com_y.x());
      com_y_max = std::max(com_y_max, tm.com_y.x());
    }
    if (!summary) {
      std::fprintf(out, "%.3f,%c,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f", tm.time,
                   supportLetter(tm.support), tm.zmp_reference.x(), tm.zmp_reference.y(), tm.zmp.x(),
                   tm.zmp.y(), tm.com_x.x(), tm.com_y.x(), tm.com_z, tm.left_foot.x(), tm.left_foot.y(),
                   tm.left_foot.z(), tm.right_foot.x(), tm.right_foot.y(), tm.right_foot.z());
      for (double q : cmd.position) std::fprintf(out, ",%.6f", q);
      std::fprintf(out, ",%.6f,%.6f,%.6f,%.6f,%.6f\n", tm.left_yaw, tm.right_yaw, tm.torso.x, tm.torso.y, tm.torso.theta);
    }
  }

  if (summary) {
    std::sort(cycle_us.begin(), cycle_us.end());
    const Telemetry& tm = engine->telemetry();
    std::printf(
        "{\"mode\":\"%s\",\"seconds\":%.3f,\"cycles\":%ld,\"support_exchanges\":%ld,"
        "\"zmp_lateral_rms_m\":%.6f,\"zmp_lateral_max_error_m\":%.6f,\"zmp_lateral_midstep_rms_m\":%.6f,"
        "\"com_lateral_amplitude_m\":%.6f,\"com_distance_m\":%.4f,\"heading_rad\":%.4f,"
        "\"max_com_placement_residual_m\":%.3g,\"ik_unreachable_cycles\":%ld,\"joint_limit_violations\":%ld,"
        "\"cycle_us_median\":%.2f,\"horizon\":%d}\n",
        mode, seconds, cycles, exchanges, all.rms(), all.max_abs, mid.rms(), 0.5 * (com_y_max - com_y_min),
        std::hypot(tm.com_x.x() - params.zmp.forward_offset, tm.com_y.x()), tm.torso.theta, max_residual, unreachable, out_of_limits,
        cycle_us.empty() ? 0.0 : cycle_us[cycle_us.size() / 2], engine->mpcY().horizon());
  } else if (out != stdout) {
    std::fclose(out);
  }
  return 0;
}
