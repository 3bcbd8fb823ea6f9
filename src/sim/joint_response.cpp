#include "joint_response.hpp"

#include "json_metric.hpp"

#include "naowalk/sim/sim_robot.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace naowalk::sim {
namespace {

struct LegJoint {
  const char* name;
  Joint command;  // the LoLA joint that drives it
  double sign;    // direction of the steps: toward the joint's outer side, away from its nearest limit
  // B-Human's fit of the real joint (src/sim/model/README.md §7.1): T [s], D, V [rad/s]
  double T, D, V;
  ServoGroup SimParameters::*group;
};

constexpr LegJoint kLeg[kLegJointCount] = {
    {"LHipYawPitch", Joint::LHipYawPitch, -1.0, 0.0271, 0.758, 4.08, &SimParameters::hip_yaw_pitch},
    {"LHipRoll", Joint::LHipRoll, 1.0, 0.0190, 0.939, 5.23, &SimParameters::hip_roll},
    {"LHipPitch", Joint::LHipPitch, 1.0, 0.0313, 0.638, 6.60, &SimParameters::hip_pitch},
    {"LKneePitch", Joint::LKneePitch, 1.0, 0.0209, 0.785, 7.25, &SimParameters::knee_pitch},
    {"LAnklePitch", Joint::LAnklePitch, 1.0, 0.0232, 0.817, 8.42, &SimParameters::ankle_pitch},
    {"LAnkleRoll", Joint::LAnkleRoll, 1.0, 0.0190, 0.973, 5.31, &SimParameters::ankle_roll},
    {"RHipYawPitch", Joint::LHipYawPitch, -1.0, 0.0271, 0.758, 4.08, &SimParameters::hip_yaw_pitch},
    {"RHipRoll", Joint::RHipRoll, -1.0, 0.0190, 0.942, 5.62, &SimParameters::hip_roll},
    {"RHipPitch", Joint::RHipPitch, 1.0, 0.0190, 0.885, 7.18, &SimParameters::hip_pitch},
    {"RKneePitch", Joint::RKneePitch, 1.0, 0.0190, 0.808, 7.58, &SimParameters::knee_pitch},
    {"RAnklePitch", Joint::RAnklePitch, 1.0, 0.0190, 0.928, 8.31, &SimParameters::ankle_pitch},
    {"RAnkleRoll", Joint::RAnkleRoll, -1.0, 0.0190, 0.872, 5.52, &SimParameters::ankle_roll},
};

// The six servo groups (sim_parameters.ini sections servo_<name>), in the order of kLeg's left joints.
constexpr const char* kLegGroupNames[6] = {"hip_yaw_pitch", "hip_roll", "hip_pitch", "knee_pitch", "ankle_pitch", "ankle_roll"};

constexpr double kRest = 0.3, kHold = 0.6, kTailRest = 0.4;
constexpr double kAirLift = 0.1, kAirSettle = 0.5;  // m, s

// --- the PT2 fit

struct Bounds {
  double lo, hi;
};
// Parameter vector of the fit: T, D, K, V, dead time.
constexpr int kParams = 5;
constexpr Bounds kBounds[kParams] = {{0.002, 0.5}, {0.05, 5.0}, {0.2, 1.5}, {0.2, 60.0}, {0.0, 0.1}};

Pt2Model modelOf(const std::array<double, kParams>& z) {
  Pt2Model m;
  m.T = std::clamp(z[0], kBounds[0].lo, kBounds[0].hi);
  m.D = std::clamp(z[1], kBounds[1].lo, kBounds[1].hi);
  m.K = std::clamp(z[2], kBounds[2].lo, kBounds[2].hi);
  m.V = std::clamp(z[3], kBounds[3].lo, kBounds[3].hi);
  m.dead_time = std::clamp(z[4], kBounds[4].lo, kBounds[4].hi);
  return m;
}

double outOfBounds(const std::array<double, kParams>& z) {
  double e = 0.0;
  for (int i = 0; i < kParams; ++i) {
    const double span = kBounds[i].hi - kBounds[i].lo;
    if (z[i] < kBounds[i].lo) e += (kBounds[i].lo - z[i]) / span;
    if (z[i] > kBounds[i].hi) e += (z[i] - kBounds[i].hi) / span;
  }
  return e;
}

double rms(const Pt2Model& m, const std::vector<double>& u, const std::vector<double>& y, double dt) {
  const std::vector<double> s = simulatePt2(m, u, dt);
  double sum = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) sum += (s[k] - y[k]) * (s[k] - y[k]);
  return std::sqrt(sum / static_cast<double>(y.size()));
}

// Nelder–Mead (standard coefficients) on the bounded parameters; out-of-bounds points cost extra.
std::array<double, kParams> nelderMead(std::array<double, kParams> start, const std::vector<double>& u,
                                       const std::vector<double>& y, double dt, int evaluations) {
  using P = std::array<double, kParams>;
  auto cost = [&](const P& z) { return rms(modelOf(z), u, y, dt) * (1.0 + 10.0 * outOfBounds(z)) + outOfBounds(z); };
  std::array<P, kParams + 1> x;
  std::array<double, kParams + 1> f;
  x[0] = start;
  for (int i = 0; i < kParams; ++i) {
    x[i + 1] = start;
    x[i + 1][i] += i == 4 ? 0.01 : 0.2 * std::max(std::fabs(start[i]), 1e-3);
  }
  for (int i = 0; i <= kParams; ++i) f[i] = cost(x[i]);
  int used = kParams + 1;
  while (used < evaluations) {
    std::array<int, kParams + 1> order;
    for (int i = 0; i <= kParams; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](int a, int b) { return f[a] < f[b]; });
    const int best = order[0], worst = order[kParams], second = order[kParams - 1];
    if (f[worst] - f[best] < 1e-12 * (1.0 + f[best])) break;
    P c{};
    for (int i = 0; i <= kParams; ++i)
      if (i != worst)
        for (int j = 0; j < kParams; ++j) c[j] += x[i][j] / kParams;
    auto along = [&](double t) {
      P p;
      for (int j = 0; j < kParams; ++j) p[j] = c[j] + t * (x[worst][j] - c[j]);
      return p;
    };
    const P r = along(-1.0);
    const double fr = cost(r);
    ++used;
    if (fr < f[best]) {
      const P e = along(-2.0);
      const double fe = cost(e);
      ++used;
      if (fe < fr) x[worst] = e, f[worst] = fe;
      else x[worst] = r, f[worst] = fr;
    } else if (fr < f[second]) {
      x[worst] = r, f[worst] = fr;
    } else {
      const P k = fr < f[worst] ? along(-0.5) : along(0.5);
      const double fk = cost(k);
      ++used;
      if (fk < std::min(fr, f[worst])) {
        x[worst] = k, f[worst] = fk;
      } else {  // shrink toward the best
        for (int i = 0; i <= kParams; ++i) {
          if (i == best) continue;
          for (int j = 0; j < kParams; ++j) x[i][j] = x[best][j] + 0.5 * (x[i][j] - x[best][j]);
          f[i] = cost(x[i]);
          ++used;
        }
      }
    }
  }
  int best = 0;
  for (int i = 1; i <= kParams; ++i)
    if (f[i] < f[best]) best = i;
  return x[best];
}

// --- the experiment

std::vector<double> chirp(const JointResponseOptions& o, double dt) {
  const int n = static_cast<int>(std::lround(o.chirp_seconds / dt));
  std::vector<double> s(n);
  const double rate = std::log(o.chirp_f1 / o.chirp_f0) / o.chirp_seconds;  // exponential sweep
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const double phase = 2.0 * M_PI * o.chirp_f0 * (std::exp(rate * t) - 1.0) / rate;
    s[k] = o.chirp_amplitude * std::sin(phase);
  }
  return s;
}

void validateOptions(const JointResponseOptions& o) {
  if (o.conditions.empty() || o.stiffnesses.empty() || o.joints.empty())
    throw std::invalid_argument("joint-response: conditions, stiffnesses and joints must not be empty");
  for (const std::string& c : o.conditions)
    if (c != "air" && c != "standing")
      throw std::invalid_argument("joint-response: unknown condition \"" + c + "\" (air | standing)");
  for (double s : o.stiffnesses)
    if (!(s > 0.0 && s <= 1.0)) throw std::invalid_argument("joint-response: stiffness must be in (0, 1]");
  for (int j : o.joints)
    if (j < 0 || j >= kLegJointCount) throw std::invalid_argument("joint-response: joint index out of range");
  const double amps[] = {o.step_small, o.step_large, o.chirp_amplitude};
  for (double a : amps)
    if (!(a > 0.0 && a <= 0.5)) throw std::invalid_argument("joint-response: step and chirp amplitudes must be in (0, 0.5] rad");
  if (!(o.step_large_standing > 0.0 && o.step_large_standing <= 0.5))
    throw std::invalid_argument("joint-response: step_large_standing must be in (0, 0.5] rad");
  if (!(o.step_speed >= 0.0 && o.step_speed <= 0.5))
    throw std::invalid_argument("joint-response: step_speed must be in [0, 0.5] rad (0: none)");
  if (!(o.chirp_f0 > 0.0 && o.chirp_f1 > o.chirp_f0 && o.chirp_seconds > 0.0 && o.chirp_seconds <= 60.0))
    throw std::invalid_argument("joint-response: need 0 < chirp_f0 < chirp_f1 and chirp_seconds in (0, 60]");
}

JointRun runOne(SimRobot& robot, const JointResponseOptions& o, const std::string& condition, int joint,
                double stiffness) {
  const LegJoint& lj = kLeg[joint];
  const SimParameters& p = robot.parameters();
  const double dt = p.control_period;
  const JointArray pose = defaultStandingPose();
  robot.reset(pose);
  const bool air = condition == "air";
  if (air) {
    robot.holdInAir(kAirLift);
    for (int k = 0; k < static_cast<int>(std::lround(kAirSettle / dt)); ++k) robot.stepControlPeriod();
  }
  // RHipYawPitch is not a LoLA joint: read the model's joint, delayed and quantised like the encoders.
  const bool coupled = joint == 6;
  const mjModel* m = robot.model();
  const int r_hyp_adr = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "RHipYawPitch")];
  std::vector<double> coupled_history;
  auto measure = [&]() {
    if (!coupled) return robot.sensors().position[index(lj.command)];
    coupled_history.push_back(robot.data()->qpos[r_hyp_adr]);
    const std::size_t lag = static_cast<std::size_t>(p.sensor_delay_cycles);
    const double q = coupled_history[coupled_history.size() > lag ? coupled_history.size() - 1 - lag : 0];
    const double r = p.encoder_resolution;
    return r > 0.0 ? r * std::round(q / r) : q;
  };

  JointRun run;
  run.condition = condition;
  run.joint = joint;
  run.stiffness = stiffness;
  const double q0 = pose[index(lj.command)];
  const std::vector<double> u = jointResponseCommand(o, joint, q0, dt, air);
  JointArray stiff;
  stiff.fill(1.0);
  stiff[index(lj.command)] = stiffness;
  JointArray target = pose;
  for (std::size_t k = 0; k < u.size(); ++k) {
    run.t.push_back(static_cast<double>(k) * dt);
    run.measured.push_back(measure());
    run.command.push_back(u[k]);
    target[index(lj.command)] = u[k];
    robot.setCommand(target, stiff);
    robot.stepControlPeriod();
    if (!air && robot.truth().fallen) {
      run.fell = true;
      break;
    }
  }
  // Fit on deviations from the pose held during the first rest.
  const std::size_t n_rest = static_cast<std::size_t>(std::lround(kRest / dt));
  double y0 = 0.0;
  for (std::size_t k = 0; k < n_rest && k < run.measured.size(); ++k) y0 += run.measured[k];
  y0 /= static_cast<double>(std::min(n_rest, run.measured.size()));
  std::vector<double> du(run.command.size()), dy(run.measured.size());
  for (std::size_t k = 0; k < du.size(); ++k) du[k] = run.command[k] - q0, dy[k] = run.measured[k] - y0;
  if (du.size() >= 10) run.fit = fitPt2(du, dy, dt);
  return run;
}

std::string fitJson(const Pt2Model& m, double rms_error, bool with_fit) {
  std::ostringstream s;
  s << "{\"T\": " << jsonMetric(m.T) << ", \"D\": " << jsonMetric(m.D);
  if (with_fit) s << ", \"K\": " << jsonMetric(m.K);
  s << ", \"V\": " << jsonMetric(m.V);
  if (with_fit) s << ", \"dead_time_s\": " << jsonMetric(m.dead_time) << ", \"rms_fit_error_rad\": " << jsonMetric(rms_error);
  s << "}";
  return s.str();
}

std::string stiffnessKey(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "stiffness_%.1f", s);
  return b;
}

}  // namespace

std::vector<double> simulatePt2(const Pt2Model& m, const std::vector<double>& u, double dt) {
  std::vector<double> y(u.size(), 0.0);
  const double a = dt / m.T;
  const double delay = m.dead_time / dt;
  const long whole = static_cast<long>(std::floor(delay));
  const double frac = delay - static_cast<double>(whole);
  auto input = [&](long k) { return k >= 0 ? u[static_cast<std::size_t>(k)] : 0.0; };
  double yk = 0.0, x = 0.0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    y[k] = yk;
    const long i = static_cast<long>(k) - whole;
    const double uk = (1.0 - frac) * input(i) + frac * input(i - 1);
    const double dy = std::clamp(a * x, -dt * m.V, dt * m.V);
    x += a * (m.K * uk - yk - 2.0 * m.D * x);
    x = std::clamp(x / m.T, -m.V, m.V) * m.T;
    yk += dy;
  }
  return y;
}

Pt2Fit fitPt2(const std::vector<double>& u, const std::vector<double>& y, double dt) {
  if (u.size() != y.size() || u.size() < 10 || !(dt > 0.0))
    throw std::invalid_argument("fitPt2: u and y need the same length >= 10 and dt > 0");
  Pt2Fit best;
  best.rms_error = INFINITY;
  // Several dead-time starts: the cost is not convex in the dead time (whole frames of shift).
  for (double d0 : {0.0, 0.01, 0.02, 0.03, 0.04, 0.06}) {
    std::array<double, kParams> z = {0.025, 0.8, 1.0, 6.0, d0};
    for (int round = 0; round < 3; ++round) z = nelderMead(z, u, y, dt, 1500);  // restarts leave local stalls
    const Pt2Model m = modelOf(z);
    const double e = rms(m, u, y, dt);
    if (e < best.rms_error) best.model = m, best.rms_error = e;
  }
  // V is identified only where the response runs into it; above the largest speed the data shows, every V
  // fits equally well and the optimiser's value is arbitrary. Report the smallest V that fits within 1 % of
  // the best: the speed limit the data supports (bisection, the other parameters kept).
  double lo = kBounds[3].lo, hi = best.model.V;
  const double limit = 1.01 * best.rms_error;
  for (int i = 0; i < 40; ++i) {
    Pt2Model m = best.model;
    m.V = 0.5 * (lo + hi);
    (rms(m, u, y, dt) <= limit ? hi : lo) = m.V;
  }
  best.model.V = hi;
  best.rms_error = rms(best.model, u, y, dt);
  return best;
}

const char* legJointName(int j) { return kLeg[j].name; }

Pt2Model realJointFit(int j) {
  Pt2Model m;
  m.T = kLeg[j].T;
  m.D = kLeg[j].D;
  m.V = kLeg[j].V;
  m.K = 1.0;
  m.dead_time = 0.0;
  return m;
}

Pt2Model calibrationTarget(int j) {
  const int left = j % 6, right = left + 6;
  Pt2Model m = realJointFit(left);
  m.T = 0.5 * (kLeg[left].T + kLeg[right].T);
  m.D = 0.5 * (kLeg[left].D + kLeg[right].D);
  m.V = 0.5 * (kLeg[left].V + kLeg[right].V);
  return m;
}

bool meetsCalibrationTarget(const JointRun& r) {
  const Pt2Model t = calibrationTarget(r.joint), f = r.fit.model;
  return std::fabs(f.T - t.T) <= 0.2 * t.T && std::fabs(f.D - t.D) <= 0.1 && std::fabs(f.V - t.V) <= 0.2 * t.V;
}

std::vector<double> jointResponseCommand(const JointResponseOptions& o, int leg_joint, double q0, double dt,
                                         bool air) {
  const double s = kLeg[leg_joint].sign;
  std::vector<double> u;
  auto hold = [&](double value, double seconds) {
    for (long k = 0; k < std::lround(seconds / dt); ++k) u.push_back(q0 + s * value);
  };
  hold(0.0, kRest);
  hold(o.step_small, kHold);
  hold(0.0, kHold);
  hold(air ? o.step_large : o.step_large_standing, kHold);
  hold(0.0, kHold);
  if (air && o.step_speed > 0.0) {
    hold(o.step_speed, kHold);
    hold(0.0, kHold);
  }
  for (double c : chirp(o, dt)) u.push_back(q0 + s * c);
  hold(0.0, kTailRest);
  return u;
}

std::vector<JointRun> runJointResponse(const SimParameters& p, const JointResponseOptions& o) {
  validateOptions(o);
  validate(p);
  struct Task {
    std::string condition;
    int joint;
    double stiffness;
  };
  std::vector<Task> tasks;
  for (const std::string& c : o.conditions)
    for (int j : o.joints)
      for (double s : o.stiffnesses) tasks.push_back({c, j, s});
  std::vector<JointRun> runs(tasks.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::string error;
  auto worker = [&]() {
    try {
      SimRobot robot(p);
      for (std::size_t i = next++; i < tasks.size() && !failed; i = next++)
        runs[i] = runOne(robot, o, tasks[i].condition, tasks[i].joint, tasks[i].stiffness);
    } catch (const std::exception& e) {
      if (!failed.exchange(true)) error = e.what();
    }
  };
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t n = std::min<std::size_t>(o.threads > 0 ? static_cast<std::size_t>(o.threads) : hw, tasks.size());
  std::vector<std::thread> pool;
  for (std::size_t i = 0; i < n; ++i) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (failed) throw std::runtime_error("joint-response: " + error);
  return runs;
}

void writeJointResponse(const std::vector<JointRun>& runs, const SimParameters& p, const std::string& dir_name,
                        bool figures) {
  namespace fs = std::filesystem;
  const fs::path dir(dir_name);
  fs::create_directories(dir);
  // joint-response.json: {condition: {joint: {stiffness_s: fit, pt2_target, real_fit}}}, plus the check of the
  // calibration targets (air, stiffness 0.8: T within 20 %, D within ±0.1, V within 20 %).
  std::ostringstream j;
  j << "{\n";
  bool first_condition = true;
  for (const char* condition : {"air", "standing"}) {
    std::vector<const JointRun*> of;
    for (const JointRun& r : runs)
      if (r.condition == condition) of.push_back(&r);
    if (of.empty()) continue;
    j << (first_condition ? "" : ",\n") << "  \"" << condition << "\": {\n";
    first_condition = false;
    bool first_joint = true;
    for (int lj = 0; lj < kLegJointCount; ++lj) {
      std::vector<const JointRun*> mine;
      for (const JointRun* r : of)
        if (r->joint == lj) mine.push_back(r);
      if (mine.empty()) continue;
      j << (first_joint ? "" : ",\n") << "    \"" << kLeg[lj].name << "\": {";
      first_joint = false;
      for (const JointRun* r : mine) {
        j << "\"" << stiffnessKey(r->stiffness) << "\": " << fitJson(r->fit.model, r->fit.rms_error, true);
        if (r->fell) j << ", \"" << stiffnessKey(r->stiffness) << "_fell\": true";
        j << ", ";
      }
      j << "\"pt2_target\": " << fitJson(calibrationTarget(lj), 0.0, false)
        << ", \"real_fit\": " << fitJson(realJointFit(lj), 0.0, false) << "}";
    }
    j << "\n  }";
  }
  // The calibration check (item 2 of issue 12).
  int checked = 0, met = 0;
  std::ostringstream misses;
  for (const JointRun& r : runs) {
    if (r.condition != "air" || std::fabs(r.stiffness - 0.8) > 1e-9) continue;
    ++checked;
    if (meetsCalibrationTarget(r)) ++met;
    else misses << (misses.tellp() > 0 ? ", " : "") << "\"" << kLeg[r.joint].name << "\"";
  }
  j << ",\n  \"calibration_check\": {\"condition\": \"air\", \"stiffness\": 0.8, \"rule\": \"T within 20 %, D within 0.1, V within 20 % of pt2_target\", \"joints\": "
    << checked << ", \"met\": " << met << ", \"missed\": [" << misses.str() << "]},\n";
  j << "  \"control_period_s\": " << jsonMetric(p.control_period) << ", \"delay_cycles\": " << p.delay_cycles << "\n}\n";
  {
    std::ofstream f(dir / "joint-response.json");
    f << j.str();
    if (!f) throw std::runtime_error("cannot write " + (dir / "joint-response.json").string());
  }
  {
    std::ofstream f(dir / "joint-response_trace.csv");
    f << "t,condition,joint,stiffness,command,measured\n";
    char line[160];
    for (const JointRun& r : runs)
      for (std::size_t k = 0; k < r.t.size(); ++k) {
        std::snprintf(line, sizeof line, "%.3f,%s,%s,%.1f,%.6f,%.6f\n", r.t[k], r.condition.c_str(),
                      kLeg[r.joint].name, r.stiffness, r.command[k], r.measured[k]);
        f << line;
      }
    if (!f) throw std::runtime_error("cannot write " + (dir / "joint-response_trace.csv").string());
  }
  if (!figures || std::system("command -v gnuplot >/dev/null 2>&1") != 0) return;
  // A figure per joint group (hip yaw-pitch, hip roll, …; left joints): the first 3 s (the two steps) of the
  // simulated joint (air and standing, stiffness 0.8) and the real joint's PT2 fed with the same command.
  for (int g = 0; g < 6; ++g) {
    const fs::path data = dir / (std::string("joint-response_") + kLegGroupNames[g] + ".dat");
    std::ofstream d(data);
    int blocks = 0;
    std::string titles;
    for (const char* condition : {"air", "standing"}) {
      const JointRun* r = nullptr;
      for (const JointRun& x : runs)
        if (x.condition == condition && x.joint == g && std::fabs(x.stiffness - 0.8) < 1e-9) r = &x;
      if (!r) continue;
      const double q0 = r->command.front(), y0 = r->measured.front();
      std::vector<double> du(r->command.size());
      for (std::size_t k = 0; k < du.size(); ++k) du[k] = r->command[k] - q0;
      Pt2Model real = calibrationTarget(g);
      real.dead_time = r->fit.model.dead_time;  // the PT2 has no dead time: show it with the sim's
      const std::vector<double> pt2 = simulatePt2(real, du, p.control_period);
      d << "# " << condition << "\n";
      for (std::size_t k = 0; k < r->t.size() && r->t[k] < 3.0; ++k)
        d << r->t[k] << " " << du[k] << " " << r->measured[k] - y0 << " " << pt2[k] << "\n";
      d << "\n\n";
      titles += std::string(condition) + " ";
      ++blocks;
    }
    if (blocks == 0) continue;
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,420 font ',10'\nset output '"
       << (dir / (std::string("joint-response_") + kLegGroupNames[g] + ".png")).string() << "'\nset grid\nset xlabel 't [s]'\n"
       << "set ylabel 'deviation from the pose [rad]'\nset title '" << kLeg[g].name
       << ": simulated joint (stiffness 0.8) vs the real joint PT2 fit (B-Human), same command'\nset key top right\n"
       << "plot '" << data.string() << "' index 0 using 1:2 with steps lc rgb '#999999' title 'command', "
       << "'' index 0 using 1:4 with lines lw 2 lc rgb '#d62728' title 'real-joint PT2 (+ sim dead time)', "
       << "'' index 0 using 1:3 with lines lw 2 lc rgb '#1f77b4' title 'sim, air'";
    if (blocks > 1) gp << ", '' index 1 using 1:3 with lines lw 2 lc rgb '#2ca02c' title 'sim, standing'";
    gp << "\n";
    const fs::path script = dir / (std::string("joint-response_") + kLegGroupNames[g] + ".gp");
    std::ofstream(script) << gp.str();
    const std::string cmd = "gnuplot '" + script.string() + "' 1>&2";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "joint-response: gnuplot failed for %s\n", kLegGroupNames[g]);
  }
}

SimParameters calibrateServos(SimParameters p, int iterations, std::ostream& log) {
  JointResponseOptions o;
  o.conditions = {"air"};
  o.stiffnesses = {0.8};
  o.joints = {0, 1, 2, 3, 4, 5};
  for (int g = 0; g < 6; ++g) {  // start from the targets themselves where the filter is off
    ServoGroup& s = p.*kLeg[g].group;
    const Pt2Model t = calibrationTarget(g);
    if (s.filter_time <= 0.0) s.filter_time = t.T, s.filter_damping = t.D;
    if (s.velocity_max <= 0.0) s.velocity_max = t.V;
  }
  for (int it = 0; it <= iterations; ++it) {
    const std::vector<JointRun> runs = runJointResponse(p, o);
    log << "iteration " << it << ":";
    for (const JointRun& r : runs) {
      const Pt2Model t = calibrationTarget(r.joint), f = r.fit.model;
      log << "  " << kLeg[r.joint].name << " T " << jsonMetric(f.T) << "/" << jsonMetric(t.T) << " D " << jsonMetric(f.D) << "/"
          << jsonMetric(t.D) << " V " << jsonMetric(f.V) << "/" << jsonMetric(t.V);
      if (it == iterations) continue;
      // Fixed-point steps on the filter, damped (exponent 0.7) against overshoot: the servo behind the
      // filter adds its own lag, so the filter's T_f, D_f and speed limit end a little off the targets.
      ServoGroup& s = p.*kLeg[r.joint].group;
      s.filter_time = std::clamp(s.filter_time * std::pow(t.T / f.T, 0.7), 0.002, 0.2);
      s.filter_damping = std::clamp(s.filter_damping * std::pow(t.D / f.D, 0.7), 0.1, 5.0);
      s.velocity_max = std::clamp(s.velocity_max * std::pow(t.V / f.V, 0.7), 0.5, 60.0);
    }
    log << "\n";
  }
  return p;
}

void writeLegServoSections(const SimParameters& p, std::ostream& out) {
  for (int g = 0; g < 6; ++g) {
    const ServoGroup& s = p.*kLeg[g].group;
    out << "[servo_" << kLegGroupNames[g] << "]\nkp = " << jsonMetric(s.kp) << "\nkd = " << jsonMetric(s.kd) << "\ntorque_max = "
        << jsonMetric(s.torque_max) << "\ndamping = " << jsonMetric(s.damping) << "\narmature = " << jsonMetric(s.armature)
        << "\nfrictionloss = " << jsonMetric(s.frictionloss) << "\nvelocity_max = " << jsonMetric(s.velocity_max)
        << "\nplay = " << jsonMetric(s.play) << "\nfilter_time = " << jsonMetric(s.filter_time) << "\nfilter_damping = "
        << jsonMetric(s.filter_damping) << "\n\n";
  }
}

}  // namespace naowalk::sim
