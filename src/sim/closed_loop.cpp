#include "closed_loop.hpp"  // src/sim (not installed)

#include "naowalk/module/lola.hpp"
#include "naowalk/sim/device_server.hpp"

#include "torso_track.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <ostream>
#include <stdexcept>
#include <string>

namespace naowalk::sim {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("LoopConfig: " + what);
}

double rollOf(const Eigen::Matrix3d& R) { return std::atan2(R(2, 1), R(2, 2)); }
double pitchOf(const Eigen::Matrix3d& R) { return std::asin(std::clamp(-R(2, 0), -1.0, 1.0)); }
double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// The module's conversion path (prepare() in module_cycle.cpp): raw LoLA fields → packet → SI frame.
SensorFrame frameFrom(const RawSensors& s, double time) noexcept {
  module::LolaSensorPacket p;
  fillSensorPacket(s, p);
  return module::toSensorFrame(p, time);
}

// Engine command → actuator packet → command, float32 on the way like the wire.
MotorCommand throughWire(const MotorCommand& c) noexcept {
  module::LolaActuatorPacket a;
  module::toActuatorPacket(c, a);
  return module::toMotorCommand(a);
}

struct PendingPush {
  LoopPush spec;
  bool scheduled = false;
  double start = 0.0;  // scenario time, once known
  bool applied = false;
  double force_y = 0.0;  // N, world y, once applied
};

}  // namespace

const char* directionName(LoopPush::Direction d) noexcept {
  switch (d) {
    case LoopPush::Direction::Left: return "left";
    case LoopPush::Direction::Support: return "support";
    case LoopPush::Direction::Swing: return "swing";
    case LoopPush::Direction::Forward: return "forward";
    case LoopPush::Direction::Backward: return "backward";
  }
  return "?";
}

bool parsePushDirection(const std::string& name, LoopPush::Direction& d) noexcept {
  for (LoopPush::Direction c : {LoopPush::Direction::Left, LoopPush::Direction::Support, LoopPush::Direction::Swing,
                                LoopPush::Direction::Forward, LoopPush::Direction::Backward})
    if (name == directionName(c)) {
      d = c;
      return true;
    }
  return false;
}

void validate(const LoopConfig& c) {
  require(std::isfinite(c.warmup) && c.warmup >= 0.0 && c.warmup <= 10.0,
          "warmup must be in [0, 10] s, got " + std::to_string(c.warmup));
  require(std::isfinite(c.seconds) && c.seconds > 0.0 && c.seconds <= 120.0,
          "seconds must be in (0, 120] s, got " + std::to_string(c.seconds));
  require(std::isfinite(c.initial_roll) && std::fabs(c.initial_roll) <= 1.0,
          "initial_roll must be within ±1 rad, got " + std::to_string(c.initial_roll));
  require(std::isfinite(c.walk_start), "walk_start must be finite");
  require(c.walk.mode == WalkRequest::Mode::WalkOnSpot ||
              (c.walk.mode == WalkRequest::Mode::Velocity && std::isfinite(c.walk.vx) && std::isfinite(c.walk.vy) &&
               std::isfinite(c.walk.vtheta)),
          "walk must be walk on the spot or a finite velocity request");
  require(std::isfinite(c.stop_after_fall) && c.stop_after_fall >= 0.0 && c.stop_after_fall <= 10.0,
          "stop_after_fall must be in [0, 10] s, got " + std::to_string(c.stop_after_fall));
  require(static_cast<int>(c.pushes.size()) <= SimRobot::kMaxPushes,
          "at most " + std::to_string(SimRobot::kMaxPushes) + " pushes");
  for (const LoopPush& p : c.pushes) {
    require(std::isfinite(p.impulse) && std::fabs(p.impulse) <= 100.0,
            "push impulse must be within ±100 N·s, got " + std::to_string(p.impulse));
    require(std::isfinite(p.duration) && p.duration > 0.0 && p.duration <= 5.0,
            "push duration must be in (0, 5] s, got " + std::to_string(p.duration));
    require(std::isfinite(p.height) && std::fabs(p.height) <= 0.5,
            "push height must be within ±0.5 m, got " + std::to_string(p.height));
    require(std::isfinite(p.time) && p.time >= 0.0, "push time must be ≥ 0 s");
    require(std::isfinite(p.phase) && p.phase >= 0.0 && p.phase <= 5.0,
            "push phase must be in [0, 5] s, got " + std::to_string(p.phase));
  }
}

// Everything a run carries from one cycle to the next, besides the robot: copied whole into a resume point.
struct ClosedLoop::RunState {
  explicit RunState(const WalkingEngine::Parameters& ep) : engine(ep) {}
  WalkingEngine engine;
  LoopResult result;
  std::vector<PendingPush> pushes;
  std::uint64_t k = 0;  // engine cycle = the connection's cycle count (module convention)
  MotorCommand command;
  double t0 = 0.0;
  int c = 0;  // next scenario cycle
  double last_tte = 0.0;
  Side support_side = Side::Left;
  bool fell = false;
  double fall_time = -1.0;
  TorsoTrack torso;  // started at scenario time 0
};

struct ClosedLoop::ResumePoint {
  std::string key;
  SimRobot::State robot;
  std::unique_ptr<RunState> run;
};

ClosedLoop::ClosedLoop(const SimParameters& sim, const std::string& model_path)
    : sim_(sim), model_path_(model_path), robot_(std::make_unique<SimRobot>(sim, model_path)) {}

ClosedLoop::~ClosedLoop() = default;

namespace {

void appendNumber(std::string& key, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%a,", v);
  key += buf;
}

}  // namespace

// What a run's start depends on, as text: everything in the config but the pushes' impulse, direction,
// duration and height (they act only from the push on) and the run length (a resume point inside the run
// is the same whatever comes after it); without_phase also leaves out the pushes' phase, which acts only
// from the triggering support exchange on.
std::string ClosedLoop::prefixKey(const LoopConfig& c, bool without_phase) const {
  std::string key = without_phase ? "A:" : "B:";
  WalkingEngine::Parameters ep = c.engine;
  visitParameters(ep, [&](const char* name, auto& ref, const char*, const char*) {
    key += name;
    key += '=';
    appendNumber(key, static_cast<double>(ref));
  });
  key += std::to_string(static_cast<int>(c.balance)) + (c.fixed_pose ? "F" : "f") + (c.hold_open_loop ? "H" : "h") +
         (c.record_trace ? "R" : "r");
  for (double v : {c.warmup, c.initial_roll, c.walk_start, c.stop_after_fall}) appendNumber(key, v);
  key += std::to_string(static_cast<int>(c.walk.mode));
  for (double v : {c.walk.vx, c.walk.vy, c.walk.vtheta}) appendNumber(key, v);
  for (const LoopPush& p : c.pushes) {
    key += p.after_exchange ? "X" : "x";
    appendNumber(key, p.time);
    if (!without_phase || !p.after_exchange) appendNumber(key, p.phase);
  }
  return key;
}

void ClosedLoop::remember(const std::string& key, const SimRobot::State& robot, const RunState& run) {
  for (const ResumePoint& r : resume_)
    if (r.key == key) return;
  constexpr std::size_t kCapacity = 16;  // a sweep worker needs one per configuration and the current task
  if (resume_.size() >= kCapacity) resume_.erase(resume_.begin());
  resume_.push_back(ResumePoint{key, robot, std::make_unique<RunState>(run)});
}

LoopResult ClosedLoop::run(const LoopConfig& config) {
  validate(config);
  SimRobot& robot = *robot_;
  const double T = sim_.control_period;
  WalkingEngine::Parameters ep = config.engine;
  ep.cycle_time = T;  // one clock: the device's
  ep.balance = config.balance;
  const int cycles = static_cast<int>(std::lround(config.seconds / T));
  const auto wall0 = std::chrono::steady_clock::now();

  // Resume points: runs that differ only in their pushes share the cycles before the first push acts. With
  // snapshots on, the state at the start of the cycle where a push is scheduled (A: after the triggering
  // exchange; the phase still open) and where the first push is applied (B) is kept, and a later run with
  // the same key continues from it instead of starting over — bit-identical (test_sim_resume). Only runs
  // without a trace (the sweeps'), which would otherwise copy it every cycle.
  const bool resumable = sim_.snapshots && !config.pushes.empty() && !config.record_trace;
  const std::string key_a = resumable ? prefixKey(config, true) : std::string();
  const std::string key_b = resumable ? prefixKey(config, false) : std::string();
  const ResumePoint* from = nullptr;
  if (resumable) {
    for (const std::string* key : {&key_b, &key_a}) {
      for (const ResumePoint& r : resume_)
        if (r.key == *key && r.run->c < cycles) from = &r;
      if (from) break;
    }
  }

  std::unique_ptr<RunState> owned;
  if (from) {
    robot.restoreState(from->robot);
    owned = std::make_unique<RunState>(*from->run);
    ++resumed_runs_;
    // The pushes' own parameters are this run's; what the prefix computed (scheduled, start) is kept.
    for (std::size_t i = 0; i < owned->pushes.size(); ++i) owned->pushes[i].spec = config.pushes[i];
  } else {
    owned = std::make_unique<RunState>(ep);
  }
  RunState& st = *owned;
  WalkingEngine& engine = st.engine;
  LoopResult& result = st.result;
  std::vector<PendingPush>& pushes = st.pushes;
  const JointArray pose = engine.standingPose();
  if (config.record_trace) result.trace.reserve(static_cast<std::size_t>(cycles) + 1);

  // One engine cycle on the latest frame; the command goes out to the robot.
  auto engineCycle = [&](const WalkRequest& request) {
    const SensorFrame frame = frameFrom(robot.sensors(), static_cast<double>(st.k) * T);
    ++st.k;
    st.command = throughWire(engine.step(frame, request));
    robot.setCommand(st.command);
  };

  if (!from) {
    result.exchanges.reserve(static_cast<std::size_t>(config.seconds / 0.05) + 8);
    result.applied_pushes.reserve(config.pushes.size());
    pushes.reserve(config.pushes.size());
    for (const LoopPush& p : config.pushes) pushes.push_back({p, !p.after_exchange, p.time});

    robot.reset(pose);
    st.command.position = pose;

    const int warm = static_cast<int>(std::lround(config.warmup / T));
    if (!config.fixed_pose && config.initial_roll == 0.0) {
      for (int i = 0; i < warm; ++i) {
        engineCycle(WalkRequest::stand());
        robot.stepControlPeriod();
      }
    } else {
      JointArray stiff;
      stiff.fill(1.0);
      robot.setCommand(pose, stiff);
    }
    if (config.initial_roll != 0.0) {
      // Released from a sole edge, as in the paper's experiment: the robot stands with the engine running,
      // a hand tilts it onto the edge, holds it and lets go. SimRobot::reset(pose, roll) settles the tilted
      // robot held (contacts loaded); the hand keeps holding it while the engine warms up on the real
      // sensor frames (estimator initialised from resting frames, gyro bias averaged, and — unless
      // hold_open_loop — the configuration already acting, as it would while the experimenter holds the
      // robot); then it lets go at scenario time 0. (The engine is not warmed up on the flat robot and then
      // tilted: an instantaneous reset would be invisible to its gyro integration.)
      robot.reset(pose, config.initial_roll);
      robot.setHeld(true);
      if (!config.fixed_pose) {
        if (config.hold_open_loop) engine.setBalanceMode(BalanceMode::Open);
        for (int i = 0; i < warm; ++i) {
          engineCycle(WalkRequest::stand());
          robot.stepControlPeriod();
        }
        engine.setBalanceMode(config.balance);
      }
      robot.setHeld(false);
    }
    st.t0 = robot.time();
    st.last_tte = engine.telemetry().time_to_exchange;
    st.torso.start(robot.truth().torso);
  }
  const double t0 = st.t0;

  // The start of the current cycle, kept while a resume point may still be taken in it.
  SimRobot::State cycle_robot;
  std::unique_ptr<RunState> cycle_run;
  auto firstPushApplied = [&] {
    for (const PendingPush& p : pushes)
      if (p.applied) return true;
    return false;
  };

  for (; st.c < cycles; ++st.c) {
    const int c = st.c;
    const double now = robot.time() - t0;  // scenario time of the frame
    const bool capture = resumable && !firstPushApplied();
    if (capture) {
      robot.saveState(cycle_robot);
      if (cycle_run) *cycle_run = st;
      else cycle_run = std::make_unique<RunState>(st);
    }
    const bool walk = config.walk_start >= 0.0 && now + 1e-9 >= config.walk_start;
    if (!config.fixed_pose) engineCycle(walk ? config.walk : WalkRequest::stand());
    const Telemetry& tm = engine.telemetry();

    // Support exchange: a new step began (time to exchange jumps up).
    bool exchange = false;
    if (!config.fixed_pose) {
      exchange = tm.time_to_exchange > st.last_tte + 0.5 * T && tm.time_to_exchange < 100.0 && c > 0;
      st.last_tte = tm.time_to_exchange;
      const StepPlan& plan = engine.planner().plan();
      const Step& step = plan[plan.indexAt(tm.time)];
      if (step.support == Support::Left) st.support_side = Side::Left;
      else if (step.support == Support::Right) st.support_side = Side::Right;
      else st.support_side = tm.com_y.x() >= 0.0 ? Side::Left : Side::Right;
      if (exchange) {
        bool scheduling = false;
        for (const PendingPush& p : pushes)
          if (!p.scheduled && now + 1e-9 >= p.spec.time) scheduling = true;
        if (scheduling && capture) remember(key_a, cycle_robot, *cycle_run);
        result.exchanges.push_back(now);
        for (PendingPush& p : pushes)
          if (!p.scheduled && now + 1e-9 >= p.spec.time) {
            p.scheduled = true;
            p.start = now + p.spec.phase;
          }
      }
    }

    // Pushes due this period (the period that starts now).
    double push_fy = 0.0;
    for (PendingPush& p : pushes) {
      if (p.scheduled && !p.applied && p.start < now + T - 1e-9) {
        if (capture && !firstPushApplied()) remember(key_b, cycle_robot, *cycle_run);
        const GroundTruth g = robot.truth();
        const double yaw = yawOf(g.torso.linear());
        const Eigen::Vector3d left(-std::sin(yaw), std::cos(yaw), 0.0);
        const Eigen::Vector3d ahead(std::cos(yaw), std::sin(yaw), 0.0);
        const LoopPush::Direction d = p.spec.direction;
        const bool sagittal = d == LoopPush::Direction::Forward || d == LoopPush::Direction::Backward;
        double sign = p.spec.impulse >= 0.0 ? 1.0 : -1.0;
        if (sagittal) {
          sign = d == LoopPush::Direction::Forward ? 1.0 : -1.0;
        } else if (d != LoopPush::Direction::Left) {
          const double toward_support = st.support_side == Side::Left ? 1.0 : -1.0;
          sign = d == LoopPush::Direction::Support ? toward_support : -toward_support;
        }
        const Eigen::Vector3d force = (sagittal ? ahead : left) * (sign * std::fabs(p.spec.impulse) / p.spec.duration);
        p.start = std::max(p.start, now);
        robot.push(force, p.spec.height, p.start + t0, p.spec.duration);
        p.applied = true;
        p.force_y = force.y();
        result.applied_pushes.emplace_back(p.start, force.y());
      }
      if (p.applied && now + T > p.start + 1e-9 && now < p.start + p.spec.duration - 1e-9) push_fy += p.force_y;
    }

    robot.stepControlPeriod();
    const GroundTruth g = robot.truth();
    const Pose2 torso = st.torso.update(g.torso);  // every cycle: the yaw unwraps from one cycle to the next
    if (g.fallen && !st.fell) {
      st.fell = true;
      st.fall_time = now + T;
    }
    if (config.record_trace) {
      LoopRow r;
      r.time = now + T;
      r.com = g.com;
      r.com_velocity = g.com_velocity;
      r.zmp = g.zmp;
      r.torso_roll = rollOf(g.torso.linear());
      r.torso_pitch = pitchOf(g.torso.linear());
      r.torso = torso;
      r.roll_rate = g.torso_angular_velocity.x();
      r.gyro_x = robot.sensors().gyroscope[0];
      r.sole_roll = g.sole_roll;
      r.foot_force = g.foot_force;
      for (int f = 0; f < 2; ++f) r.sole_z[static_cast<std::size_t>(f)] = g.sole[static_cast<std::size_t>(f)].translation().z();
      r.feet = st.torso.feet(g.torso, g.sole, &r.feet_spread);
      r.fallen = g.fallen;
      r.push_force_y = push_fy;
      if (!config.fixed_pose) {
        r.com_cmd = Eigen::Vector2d(tm.com_x.x(), tm.com_y.x());
        r.zmp_ref = tm.zmp_reference;
        r.support = static_cast<int>(tm.support);
        r.exchange = exchange;
        r.time_to_exchange = tm.time_to_exchange;
        r.dt_s = tm.timing.dt_s;
        r.dt_s_min = tm.timing.dt_s_min;
        r.delay = tm.timing_active ? tm.timing.delay : 0.0;
        r.delay_reason = tm.timing_active ? static_cast<int>(tm.timing.reason) : 0;
        r.step_stretch = tm.step_stretch;
        r.sole_angle = tm.estimate.sole_angle;
        r.avc_offset = tm.avc.offset;
        r.foot_cmd_z = {tm.left_foot.z(), tm.right_foot.z()};
        // Servo deflection of the lateral chain (hip roll + ankle roll), from the command sent this
        // cycle and the latest measurement (the measurement lags by the delay: only for diagnosis).
        const RawSensors& s = robot.sensors();
        const MotorCommand& command = st.command;
        r.roll_error = {command.position[index(Joint::LHipRoll)] + command.position[index(Joint::LAnkleRoll)] -
                            s.position[index(Joint::LHipRoll)] - s.position[index(Joint::LAnkleRoll)],
                        command.position[index(Joint::RHipRoll)] + command.position[index(Joint::RAnkleRoll)] -
                            s.position[index(Joint::RHipRoll)] - s.position[index(Joint::RAnkleRoll)]};
      }
      result.trace.push_back(r);
    }
    if (st.fell && now + T >= st.fall_time + config.stop_after_fall - 1e-9) break;
    result.sim_seconds = now + T;
  }
  result.fell = st.fell;
  result.fall_time = st.fall_time;
  if (!result.trace.empty()) result.sim_seconds = result.trace.back().time;
  result.target_energy = engine.telemetry().target_energy;
  result.target_energy_calibrated = engine.telemetry().target_energy_calibrated;
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return std::move(result);
}

void writeTraceCsv(std::ostream& out, const std::vector<LoopRow>& trace) {
  out << "time,com_x,com_y,com_z,com_vy,zmp_x,zmp_y,com_cmd_x,com_cmd_y,zmp_ref_x,zmp_ref_y,torso_roll,"
         "torso_pitch,torso_x,torso_y,torso_yaw,roll_rate,gyro_x,sole_roll_l,sole_roll_r,force_l,force_r,support,exchange,"
         "time_to_exchange,dt_s,dt_s_min,delay,delay_reason,step_stretch,sole_angle,avc_offset,"
         "push_force_y,fallen,sole_z_l,sole_z_r,foot_cmd_z_l,foot_cmd_z_r,roll_err_l,roll_err_r\n";
  for (const LoopRow& r : trace) {
    out << r.time << ',' << r.com.x() << ',' << r.com.y() << ',' << r.com.z() << ',' << r.com_velocity.y()
        << ',' << r.zmp.x() << ',' << r.zmp.y() << ',' << r.com_cmd.x() << ',' << r.com_cmd.y() << ','
        << r.zmp_ref.x() << ',' << r.zmp_ref.y() << ',' << r.torso_roll << ',' << r.torso_pitch << ','
        << r.torso.x << ',' << r.torso.y << ',' << r.torso.theta << ','
        << r.roll_rate << ',' << r.gyro_x << ',' << r.sole_roll[0] << ',' << r.sole_roll[1] << ','
        << r.foot_force[0] << ',' << r.foot_force[1] << ',' << r.support << ',' << (r.exchange ? 1 : 0)
        << ',' << std::min(r.time_to_exchange, 1e3) << ',' << std::min(r.dt_s, 1e3) << ','
        << std::min(r.dt_s_min, 1e3) << ',' << r.delay << ',' << r.delay_reason << ',' << r.step_stretch
        << ',' << r.sole_angle << ',' << r.avc_offset << ',' << r.push_force_y << ','
        << (r.fallen ? 1 : 0) << ',' << r.sole_z[0] << ',' << r.sole_z[1] << ',' << r.foot_cmd_z[0] << ','
        << r.foot_cmd_z[1] << ',' << r.roll_error[0] << ',' << r.roll_error[1] << '\n';
  }
}

}  // namespace naowalk::sim
