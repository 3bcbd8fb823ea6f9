// What a naowalk-sim run leaves behind (naowalk/sim/scenario.hpp): the trace CSV, metrics.json and the
// summary line. The figures are drawn from the trace by tools/sim/main.cpp.
#include "naowalk/sim/scenario.hpp"

#include "pace_recovery.hpp"

#include "naowalk/module/locomotion_module.hpp"

#include "walk_velocity.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>
#include <string>

namespace naowalk::sim {

// ============================================================================ outputs

namespace {

/// metrics.json "velocity" and "torso_velocity" are measured from here to the end (the speed sweep's steady_from).
constexpr double kSteadyFrom = 3.0;

void num(std::ostream& o, double v) {
  if (!std::isfinite(v)) {
    o << "nan";
    return;
  }
  char b[32];
  std::snprintf(b, sizeof(b), "%.9g", v);
  o << b;
}

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof(b), "%.9g", v);
  return b;
}

std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof(b), "\\u%04x", c);
      o += b;
    } else o += c;
  }
  return o + "\"";
}

/// velocityRecoveryTime(RunResult) for one component of the velocity error (walk_velocity.hpp VelocityComponent).
double componentRecoveryTime(const RunResult& r, VelocityComponent component) {
  if (r.pushes.empty() || r.fell) return -1.0;
  const double end = r.pushes.front().time + r.pushes.front().duration;
  // The request in force at the push's end: the latest event at or before it that sets one (balance changes
  // leave the request as it is; of two at the same time the later in the list is applied last).
  const ScenarioEvent* request = nullptr;
  for (const ScenarioEvent& e : r.scenario.events)
    if (e.time <= end + 1e-9 && e.action != ScenarioEvent::Action::Balance && (!request || e.time >= request->time))
      request = &e;
  if (!request || request->action != ScenarioEvent::Action::Move) return -1.0;
  return velocityRecoveryTime(r.trace, end, request->vx, request->vy, request->vtheta, component);
}

}  // namespace

void writeTraceCsv(const RunResult& r, std::ostream& o) {
  o << "time,com_x,com_y,com_z,com_vy,zmp_x,zmp_y,com_cmd_x,com_cmd_y,zmp_ref_x,zmp_ref_y,torso_roll,torso_pitch,"
       "torso_x,torso_y,torso_yaw,roll_rate,gyro_x,sole_roll_l,sole_roll_r,force_l,force_r,support,time_to_exchange,"
       "dt_s_min,delay,delay_reason,step_stretch,sole_angle,avc_offset,exchange,push_force,module_state,telemetry,"
       "fallen";
  for (std::size_t j = 0; j < kJointCount; ++j) o << ",q_" << jointName(static_cast<Joint>(j));
  o << ",sole_l_x,sole_l_y,sole_r_x,sole_r_y,clearance_l,clearance_r,com_meas_x,com_meas_y,com_meas_vy,"
       "sagittal_ankle,location_error_x,location_error_y,location_dx,location_dy,sole_yaw_l,sole_yaw_r,torso_yaw_cmd,"
       "swing_height_meas,lift_extra,play_error,joints_worn\n";
  for (const TraceRow& w : r.trace) {
    const double vals[] = {w.time, w.com.x(), w.com.y(), w.com.z(), w.com_velocity.y(), w.zmp.x(), w.zmp.y(),
                           w.com_cmd.x(), w.com_cmd.y(), w.zmp_ref.x(), w.zmp_ref.y(), w.torso_roll, w.torso_pitch,
                           w.torso.x, w.torso.y, w.torso.theta, w.roll_rate, w.gyro_x, w.sole_roll[0], w.sole_roll[1],
                           w.foot_force[0], w.foot_force[1]};
    bool first = true;
    for (double v : vals) {
      if (!first) o << ',';
      first = false;
      num(o, v);
    }
    o << ',' << w.support << ',';
    num(o, w.time_to_exchange < 1e3 ? w.time_to_exchange : std::numeric_limits<double>::quiet_NaN());
    o << ',';
    num(o, w.dt_s_min < 1e3 ? w.dt_s_min : std::numeric_limits<double>::quiet_NaN());
    o << ',';
    num(o, w.delay);
    o << ',' << w.delay_reason << ',';
    num(o, w.step_stretch);
    o << ',';
    num(o, w.sole_angle);
    o << ',';
    num(o, w.avc_offset);
    o << ',' << (w.exchange ? 1 : 0) << ',';
    num(o, w.push_force);
    o << ',' << w.module_state << ',' << (w.telemetry ? 1 : 0) << ',' << (w.fallen ? 1 : 0);
    for (double q : w.command) {
      o << ',';
      num(o, q);
    }
    for (double v : {w.sole_xy[0].x(), w.sole_xy[0].y(), w.sole_xy[1].x(), w.sole_xy[1].y(), w.sole_clearance[0],
                     w.sole_clearance[1], w.com_measured.x(), w.com_measured.y(), w.com_measured_vy, w.sagittal_ankle,
                     w.location_error.x(), w.location_error.y(), w.location_correction.x(),
                     w.location_correction.y(), w.sole_yaw[0], w.sole_yaw[1], w.torso_yaw_cmd, w.swing_height_measured,
                     w.lift_extra, w.play_error}) {
      o << ',';
      num(o, v);
    }
    o << ',' << (w.joints_worn ? 1 : 0);
    o << '\n';
  }
}

double velocityRecoveryTime(const RunResult& r) { return componentRecoveryTime(r, VelocityComponent::Translation); }

double paceRecoveryTime(const RunResult& r) {
  if (r.pushes.empty()) return -1.0;
  const double push = r.pushes.front().time;
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 1; i < r.exchanges.size(); ++i)
    if (r.exchanges[i - 1] >= 1.0 && r.exchanges[i] <= push) {
      sum += r.exchanges[i] - r.exchanges[i - 1];
      ++n;
    }
  if (n == 0) return -1.0;
  return paceRecovery(r.exchanges, r.trace, push, sum / n, r.fell).recovery_time_s;
}

void writeMetricsJson(const RunResult& r, std::ostream& o) {
  const Scenario& s = r.scenario;
  // Scenario metrics from the trace.
  double max_com_y = 0.0, max_roll_rate = 0.0, max_tilt = 0.0;
  std::array<double, 2> max_sole_roll{0.0, 0.0};
  for (const TraceRow& w : r.trace) {
    max_com_y = std::max(max_com_y, std::fabs(w.com.y()));
    max_roll_rate = std::max(max_roll_rate, std::fabs(w.roll_rate));
    max_tilt = std::max(max_tilt, std::fabs(w.torso_roll));
    for (int f = 0; f < 2; ++f) max_sole_roll[f] = std::max(max_sole_roll[f], std::fabs(w.sole_roll[f]));
  }
  // Lateral CoM amplitude (half peak-to-peak) over the second before the first push (or the last second).
  const double t_ref = r.pushes.empty() ? (r.trace.empty() ? 0.0 : r.trace.back().time) : r.pushes.front().time;
  double lo = 1e9, hi = -1e9;
  for (const TraceRow& w : r.trace)
    if (w.time >= t_ref - 1.0 && w.time < t_ref) lo = std::min(lo, w.com.y()), hi = std::max(hi, w.com.y());
  const double amplitude = hi >= lo ? 0.5 * (hi - lo) : std::numeric_limits<double>::quiet_NaN();
  double mean_step = std::numeric_limits<double>::quiet_NaN();
  if (r.exchanges.size() >= 2)
    mean_step = (r.exchanges.back() - r.exchanges.front()) / static_cast<double>(r.exchanges.size() - 1);

  o << "{\n";
  o << "  \"scenario\": " << jsonString(s.name) << ",\n";
  o << "  \"description\": " << jsonString(s.description) << ",\n";
  o << "  \"configuration\": " << jsonString(balanceModeName(s.balance)) << ",\n";
  o << "  \"controller\": " << jsonString(s.controller == Scenario::Controller::Module ? "module" : "fixed") << ",\n";
  o << "  \"fell\": " << (r.fell ? "true" : "false") << ",\n";
  o << "  \"fall_time_s\": " << (r.fell ? jsonNumber(r.fall_time) : "null") << ",\n";
  o << "  \"sim_seconds\": " << jsonNumber(r.sim_seconds) << ",\n";
  o << "  \"wall_seconds\": " << jsonNumber(r.wall_seconds) << ",\n";
  o << "  \"cpu_seconds\": " << jsonNumber(r.cpu_seconds) << ",\n";
  o << "  \"setup_seconds\": " << jsonNumber(r.setup_seconds) << ",\n";
  o << "  \"realtime_factor\": " << jsonNumber(r.realtimeFactor()) << ",\n";
  o << "  \"cpu_realtime_factor\": " << jsonNumber(r.cpu_seconds > 0.0 ? r.sim_seconds / r.cpu_seconds : 0.0)
    << ",\n";
  o << "  \"missed_answers\": " << r.missed_answers << ",\n";
  o << "  \"bad_answers\": " << r.bad_answers << ",\n";
  o << "  \"cycles\": " << r.cycles << ",\n";
  o << "  \"module_cycles\": " << r.module_cycles << ",\n";
  o << "  \"module_watchdog_holds\": " << r.module_watchdog << ",\n";
  o << "  \"module_final_state\": " << jsonString(r.final_state) << ",\n";
  o << "  \"requests\": " << r.requests << ",\n";
  o << "  \"applied_request\": {\"vx\": " << jsonNumber(r.applied_request.vx)
    << ", \"vy\": " << jsonNumber(r.applied_request.vy) << ", \"vtheta\": " << jsonNumber(r.applied_request.vtheta)
    << "},\n";
  o << "  \"falls\": " << (r.fell ? 1 : 0) << ",\n";
  // Odometry against ground truth (issue 13): the module's pose since t = 0 minus the simulated torso's.
  o << "  \"torso_end\": {\"x\": " << jsonNumber(r.torso_end.x) << ", \"y\": " << jsonNumber(r.torso_end.y)
    << ", \"yaw\": " << jsonNumber(r.torso_end.theta) << "},\n";
  auto pose = [](const Pose2& p) {
    return "{\"x\": " + jsonNumber(p.x) + ", \"y\": " + jsonNumber(p.y) + ", \"theta\": " + jsonNumber(p.theta) + "}";
  };
  o << "  \"odometry_start\": " << (r.has_odometry ? pose(r.odometry_start) : "null") << ",\n";
  o << "  \"odometry_end\": " << (r.has_odometry ? pose(r.odometry_end) : "null") << ",\n";
  if (r.has_odometry) {
    const Pose2 moved = r.odometry_start.relative(r.odometry_end);
    const double ex = moved.x - r.torso_end.x, ey = moved.y - r.torso_end.y;
    o << "  \"odometry_error_end\": {\"x\": " << jsonNumber(ex) << ", \"y\": " << jsonNumber(ey)
      << ", \"theta\": " << jsonNumber(wrapAngle(moved.theta - r.torso_end.theta))
      << ", \"distance\": " << jsonNumber(std::hypot(ex, ey)) << "},\n";
  } else {
    o << "  \"odometry_error_end\": null,\n";
  }
  // Fault injection and robustness (issue 7): what the device injected, what the module counted.
  o << "  \"faults\": {";
  for (std::size_t i = 0; i < kFaultKindCount; ++i)
    o << (i ? ", " : "") << jsonString(faultKindName(static_cast<FaultKind>(i))) << ": " << r.faults[i];
  o << "},\n";
  o << "  \"well_formed_sent\": " << r.well_formed_sent << ",\n";
  o << "  \"answers\": " << r.answers << ",\n";
  o << "  \"stale_answers\": " << r.stale_answers << ",\n";
  o << "  \"accepts\": " << r.accepts << ",\n";
  // What the device side saw of its client (issue 15): lost connections, connections after a loss, and the
  // stretches of missed answers (a client that exits and does not come back leaves one to the end of the run).
  o << "  \"client_disconnects\": " << r.client_disconnects << ",\n";
  o << "  \"client_reconnects\": " << r.client_reconnects << ",\n";
  o << "  \"answer_gaps\": " << r.answer_gaps << ",\n";
  o << "  \"longest_answer_gap_cycles\": " << r.longest_answer_gap << ",\n";
  o << "  \"module_status\": " << module::statusJson(r.module_status) << ",\n";
  o << "  \"log_records\": " << r.log_records << ",\n";
  o << "  \"control_lines\": " << r.control_lines << ",\n";
  o << "  \"control_failures\": " << r.control_failures << ",\n";
  o << "  \"rss_start_kb\": " << r.rss_start_kb << ",\n";
  o << "  \"rss_end_kb\": " << r.rss_end_kb << ",\n";
  o << "  \"records_kb\": " << r.records_kb << ",\n";
  o << "  \"lock_step\": " << (r.lock_step ? "true" : "false") << ",\n";
  o << "  \"physics_dt\": " << jsonNumber(r.physics_dt) << ",\n";
  o << "  \"period\": " << jsonNumber(r.period) << ",\n";
  o << "  \"seed\": " << r.seed << ",\n";
  o << "  \"initial_roll_rad\": " << jsonNumber(s.initial_roll) << ",\n";
  o << "  \"push_impulse_ns\": " << jsonNumber(r.pushes.empty() ? 0.0 : r.pushes.front().impulse) << ",\n";
  o << "  \"pushes\": [";
  for (std::size_t i = 0; i < r.pushes.size(); ++i) {
    const PushRecord& p = r.pushes[i];
    o << (i ? ", " : "") << "{\"time_s\": " << jsonNumber(p.time) << ", \"impulse_ns\": " << jsonNumber(p.impulse)
      << ", \"force_n\": " << jsonNumber(p.force) << ", \"duration_s\": " << jsonNumber(p.duration)
      << ", \"height_m\": " << jsonNumber(p.height) << ", \"direction\": " << jsonString(p.direction) << "}";
  }
  o << "],\n";
  o << "  \"delays\": [";
  for (std::size_t i = 0; i < r.delays.size(); ++i) {
    const DelayRecord& d = r.delays[i];
    o << (i ? ", " : "") << "{\"time_s\": " << jsonNumber(d.time) << ", \"cycles\": " << d.cycles
      << ", \"reason\": " << jsonString(d.reason) << "}";
  }
  o << "],\n";
  const double pace_recovery = paceRecoveryTime(r);
  o << "  \"pace_recovery_time_s\": " << (pace_recovery < 0.0 ? "null" : jsonNumber(pace_recovery)) << ",\n";
  const auto recovery = [&o, &r](const char* name, VelocityComponent component) {
    const double t = componentRecoveryTime(r, component);
    o << "  \"" << name << "\": " << (t < 0.0 ? "null" : jsonNumber(t)) << ",\n";
  };
  recovery("velocity_recovery_time_s", VelocityComponent::Translation);
  recovery("forward_velocity_recovery_time_s", VelocityComponent::Forward);
  recovery("sideways_velocity_recovery_time_s", VelocityComponent::Sideways);
  // The velocity reached from 3 s on (the speed sweep's steady part), the robot frame's and the torso's.
  const auto velocity = [&o](const char* name, const WalkVelocity& v) {
    o << "  \"" << name << "\": ";
    if (!v.valid) o << "null,\n";
    else
      o << "{\"vx\": " << jsonNumber(v.vx) << ", \"vy\": " << jsonNumber(v.vy) << ", \"vtheta\": " << jsonNumber(v.vtheta)
        << ", \"from_s\": " << jsonNumber(kSteadyFrom) << ", \"seconds\": " << jsonNumber(v.seconds) << "},\n";
  };
  const double to = r.trace.empty() ? 0.0 : r.trace.back().time;
  velocity("velocity", strideVelocity(r.trace, kSteadyFrom, to));
  velocity("torso_velocity", achievedVelocity(r.trace, kSteadyFrom, to));
  o << "  \"support_exchanges\": " << r.exchanges.size() << ",\n";
  o << "  \"mean_step_duration_s\": " << jsonNumber(mean_step) << ",\n";
  o << "  \"com_lateral_amplitude_before_push_m\": " << jsonNumber(amplitude) << ",\n";
  o << "  \"max_abs_com_y_m\": " << jsonNumber(max_com_y) << ",\n";
  o << "  \"max_abs_roll_rate_rad_s\": " << jsonNumber(max_roll_rate) << ",\n";
  o << "  \"max_abs_torso_roll_rad\": " << jsonNumber(max_tilt) << ",\n";
  o << "  \"max_abs_sole_roll_rad\": [" << jsonNumber(max_sole_roll[0]) << ", " << jsonNumber(max_sole_roll[1])
    << "]\n";
  o << "}\n";
}

std::string summaryLine(const RunResult& r) {
  char b[512];
  std::snprintf(b, sizeof(b),
                "naowalk-sim: %s [%s%s] %.2f s simulated in %.2f s (%.1fx real time), %s%s, %llu cycles, "
                "%llu missed answers, %zu push(es), %zu exchanges",
                r.scenario.name.c_str(), balanceModeName(r.scenario.balance),
                r.scenario.controller == Scenario::Controller::Fixed ? ", fixed pose" : "", r.sim_seconds,
                r.wall_seconds, r.realtimeFactor(), r.fell ? "FELL at " : "stayed up",
                r.fell ? (jsonNumber(r.fall_time) + " s").c_str() : "", static_cast<unsigned long long>(r.cycles),
                static_cast<unsigned long long>(r.missed_answers), r.pushes.size(), r.exchanges.size());
  return b;
}

}  // namespace naowalk::sim
