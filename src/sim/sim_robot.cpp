#include "naowalk/sim/sim_robot.hpp"

#include "naowalk/sim/servo_model.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

#ifndef NAOWALK_SIM_MODEL_PATH
#define NAOWALK_SIM_MODEL_PATH "nao.xml"
#endif

namespace naowalk::sim {
namespace {

// The XML compiler is not documented as re-entrant; loading is rare, so serialise it.
std::mutex& loadMutex() {
  static std::mutex m;
  return m;
}

Eigen::Isometry3d poseFrom(const mjtNum* pos, const mjtNum* mat) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = mat[3 * r + c];  // MuJoCo: row-major
  T.linear() = R;
  T.translation() = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  return T;
}

int requireId(const mjModel* m, int type, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) throw std::runtime_error(std::string("SimRobot: model lacks \"") + name + "\"");
  return id;
}

const ServoGroup& groupOf(const SimParameters& p, Joint j) {
  switch (j) {
    case Joint::HeadYaw:
    case Joint::HeadPitch: return p.head;
    case Joint::LShoulderPitch:
    case Joint::LShoulderRoll:
    case Joint::RShoulderPitch:
    case Joint::RShoulderRoll: return p.shoulder;
    case Joint::LElbowYaw:
    case Joint::LElbowRoll:
    case Joint::RElbowYaw:
    case Joint::RElbowRoll: return p.elbow;
    case Joint::LWristYaw:
    case Joint::RWristYaw: return p.wrist;
    case Joint::LHand:
    case Joint::RHand: return p.hand;
    case Joint::LHipYawPitch: return p.hip_yaw_pitch;
    case Joint::LHipRoll:
    case Joint::RHipRoll: return p.hip_roll;
    case Joint::LHipPitch:
    case Joint::RHipPitch: return p.hip_pitch;
    case Joint::LKneePitch:
    case Joint::RKneePitch: return p.knee_pitch;
    case Joint::LAnklePitch:
    case Joint::RAnklePitch: return p.ankle_pitch;
    case Joint::LAnkleRoll:
    case Joint::RAnkleRoll: return p.ankle_roll;
  }
  return p.hip_pitch;
}

// FSR positions in the sole frame [m] (src/sim/model/README.md §3.2): FL, FR, RL, RR per foot.
constexpr double kFsr[2][4][2] = {
    {{0.07025, 0.0299}, {0.07025, -0.0231}, {-0.03025, 0.0299}, {-0.02965, -0.0191}},
    {{0.07025, 0.0231}, {0.07025, -0.0299}, {-0.03025, 0.0191}, {-0.02965, -0.0299}},
};

}  // namespace

// ---------------------------------------------------------------- snapshots

struct SimRobot::State::Data {
  // MuJoCo: the state and the inputs of mj_forward (everything else in mjData is computed from them)
  int nq = 0, nv = 0, na = 0, nu = 0, nmocap = 0;
  double time = 0.0;
  std::vector<mjtNum> qpos, qvel, act, ctrl, qfrc_applied, xfrc_applied, qacc_warmstart, mocap_pos, mocap_quat;
  std::array<mjWarningStat, mjNWARNING> warning{};
  // SimRobot
  Command pending{};
  std::array<Command, kMaxDelay + 1> commands{};
  int command_head = 0;
  std::array<RawSensors, kMaxDelay + 1> samples{};
  int sample_head = 0;
  std::array<Push, kMaxPushes> pushes{};
  int push_count = 0;
  bool fallen = false, warning_flag = false, held = false;
  Eigen::Matrix3d held_orientation = Eigen::Matrix3d::Identity();
  Eigen::Vector2d held_position = Eigen::Vector2d::Zero();
  Eigen::Vector3d hold_pivot = Eigen::Vector3d::Zero();
  double held_height = 0.0;
  bool held_in_air = false;
  std::array<ServoState, kJointCount> servo_state{};
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
};

SimRobot::State::State() = default;
SimRobot::State::~State() = default;
SimRobot::State::State(const State& o) : data_(o.data_ ? std::make_unique<Data>(*o.data_) : nullptr) {}
SimRobot::State& SimRobot::State::operator=(const State& o) {
  if (this != &o) data_ = o.data_ ? std::make_unique<Data>(*o.data_) : nullptr;
  return *this;
}
bool SimRobot::State::empty() const noexcept { return !data_; }

struct SimRobot::SettledEntry {
  JointArray pose{};
  double roll = 0.0;
  State state;
};

void SimRobot::saveState(State& out) const {
  const mjModel* m = model_;
  const mjData* d = data_;
  if (!out.data_) out.data_ = std::make_unique<State::Data>();
  State::Data& s = *out.data_;
  s.nq = m->nq;
  s.nv = m->nv;
  s.na = m->na;
  s.nu = m->nu;
  s.nmocap = m->nmocap;
  s.time = d->time;
  s.qpos = forward_qpos_;  // before the last mj_forward normalised its quaternion
  s.qvel.assign(d->qvel, d->qvel + m->nv);
  s.act.assign(d->act, d->act + m->na);
  s.ctrl.assign(d->ctrl, d->ctrl + m->nu);
  s.qfrc_applied.assign(d->qfrc_applied, d->qfrc_applied + m->nv);
  s.xfrc_applied.assign(d->xfrc_applied, d->xfrc_applied + 6 * m->nbody);
  s.qacc_warmstart = forward_warmstart_;  // what the last mj_forward started from
  s.mocap_pos.assign(d->mocap_pos, d->mocap_pos + 3 * m->nmocap);
  s.mocap_quat.assign(d->mocap_quat, d->mocap_quat + 4 * m->nmocap);
  std::copy(d->warning, d->warning + mjNWARNING, s.warning.begin());
  s.pending = pending_;
  s.commands = commands_;
  s.command_head = command_head_;
  s.samples = samples_;
  s.sample_head = sample_head_;
  s.pushes = pushes_;
  s.push_count = push_count_;
  s.fallen = fallen_;
  s.warning_flag = warning_;
  s.held = held_;
  s.held_orientation = held_orientation_;
  s.held_position = held_position_;
  s.hold_pivot = hold_pivot_;
  s.held_height = held_height_;
  s.held_in_air = held_in_air_;
  s.servo_state = servo_state_;
  s.rng = rng_;
  s.normal = normal_;
}

void SimRobot::restoreState(const State& st) {
  const mjModel* m = model_;
  mjData* d = data_;
  if (!st.data_) throw std::invalid_argument("SimRobot::restoreState: empty state");
  const State::Data& s = *st.data_;
  if (s.nq != m->nq || s.nv != m->nv || s.na != m->na || s.nu != m->nu || s.nmocap != m->nmocap ||
      s.xfrc_applied.size() != static_cast<std::size_t>(6 * m->nbody))
    throw std::invalid_argument("SimRobot::restoreState: state of another model");
  d->time = s.time;
  std::copy(s.qpos.begin(), s.qpos.end(), d->qpos);
  std::copy(s.qvel.begin(), s.qvel.end(), d->qvel);
  std::copy(s.act.begin(), s.act.end(), d->act);
  std::copy(s.ctrl.begin(), s.ctrl.end(), d->ctrl);
  std::copy(s.qfrc_applied.begin(), s.qfrc_applied.end(), d->qfrc_applied);
  std::copy(s.xfrc_applied.begin(), s.xfrc_applied.end(), d->xfrc_applied);
  std::copy(s.qacc_warmstart.begin(), s.qacc_warmstart.end(), d->qacc_warmstart);
  std::copy(s.mocap_pos.begin(), s.mocap_pos.end(), d->mocap_pos);
  std::copy(s.mocap_quat.begin(), s.mocap_quat.end(), d->mocap_quat);
  std::copy(s.warning.begin(), s.warning.end(), d->warning);
  // The hand in the air damps through the free joint's dof_damping (holdInAir), part of the model.
  setFreeJointDamping(s.held_in_air ? kHandLinearDamping : 0.0, s.held_in_air ? kHandAngularDamping : 0.0);
  // What the end of a period (and of reset) computes from that state: the position, velocity and
  // acceleration stages with the sensors on (physicsPeriod switches them off only inside a period),
  // the same solve from the same warm start.
  forwardSampled();
  pending_ = s.pending;
  commands_ = s.commands;
  command_head_ = s.command_head;
  samples_ = s.samples;
  sample_head_ = s.sample_head;
  pushes_ = s.pushes;
  push_count_ = s.push_count;
  fallen_ = s.fallen;
  warning_ = s.warning_flag;
  held_ = s.held;
  held_orientation_ = s.held_orientation;
  held_position_ = s.held_position;
  hold_pivot_ = s.hold_pivot;
  held_height_ = s.held_height;
  held_in_air_ = s.held_in_air;
  servo_state_ = s.servo_state;
  rng_ = s.rng;
  normal_ = s.normal;
}

std::string SimRobot::defaultModelPath() {
  const char* env = std::getenv("NAOWALK_SIM_MODEL");
  return env && *env ? std::string(env) : std::string(NAOWALK_SIM_MODEL_PATH);
}

SimRobot::SimRobot(const SimParameters& p, const std::string& model_path)
    : SimRobot(p, model_path, defaultStandingPose()) {}

SimRobot::SimRobot(const SimParameters& p, const std::string& model_path, const JointArray& initial_pose)
    : params_(p) {
  validate(params_);
  char error[1000] = "";
  {
    std::lock_guard<std::mutex> lock(loadMutex());
    model_ = mj_loadXML(model_path.c_str(), nullptr, error, sizeof(error));
  }
  if (!model_) throw std::runtime_error("SimRobot: cannot load model \"" + model_path + "\": " + error);
  data_ = mj_makeData(model_);
  if (!data_) {
    mj_deleteModel(model_);
    throw std::runtime_error("SimRobot: mj_makeData failed");
  }
  forward_qpos_.assign(static_cast<std::size_t>(model_->nq), 0.0);
  forward_warmstart_.assign(static_cast<std::size_t>(model_->nv), 0.0);
  try {
    applyParameters();
    reset(initial_pose);
  } catch (...) {
    mj_deleteData(data_);
    mj_deleteModel(model_);
    throw;
  }
}

SimRobot::~SimRobot() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

void SimRobot::applyParameters() {
  mjModel* m = model_;
  m->opt.timestep = params_.physics_dt;
  m->opt.integrator = mjINT_EULER;  // implicit joint damping; mj_step1/mj_step2 need Euler
  m->opt.solver = static_cast<int>(params_.solver.type);  // SolverParameters::Type = mjtSolver
  m->opt.iterations = params_.solver.iterations;
  m->opt.tolerance = params_.solver.tolerance;
  m->opt.jacobian = static_cast<int>(params_.solver.jacobian);  // SolverParameters::Jacobian = mjtJacobian
  if (params_.solver.warmstart) m->opt.disableflags &= ~mjDSBL_WARMSTART;
  else m->opt.disableflags |= mjDSBL_WARMSTART;
  steps_per_period_ = static_cast<int>(std::lround(params_.control_period / params_.physics_dt));
  command_delay_ = params_.delay_cycles - 1 - params_.sensor_delay_cycles;

  if (m->nu != static_cast<int>(kJointCount))
    throw std::runtime_error("SimRobot: model must have 25 actuators in LoLA order");
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const Joint j = static_cast<Joint>(i);
    const int jid = requireId(m, mjOBJ_JOINT, jointName(j));
    const int aid = requireId(m, mjOBJ_ACTUATOR, jointName(j));
    const bool shared_hip = j == Joint::LHipYawPitch;  // drives the hip_yaw_pitch_motor tendon
    const int trn_type = shared_hip ? mjTRN_TENDON : mjTRN_JOINT;
    const int trn_id = shared_hip ? requireId(m, mjOBJ_TENDON, "hip_yaw_pitch_motor") : jid;
    if (aid != static_cast<int>(i) || m->actuator_trntype[aid] != trn_type || m->actuator_trnid[2 * aid] != trn_id)
      throw std::runtime_error(std::string("SimRobot: actuator order differs from LoLA at ") + jointName(j));
    qpos_adr_[i] = m->jnt_qposadr[jid];
    dof_adr_[i] = m->jnt_dofadr[jid];
    servo_[i] = &groupOf(params_, j);
    const ServoGroup& g = *servo_[i];
    m->dof_damping[dof_adr_[i]] = g.damping;
    m->dof_armature[dof_adr_[i]] = g.armature;
    m->dof_frictionloss[dof_adr_[i]] = g.frictionloss;
  }
  // The second half of the shared hip motor has the same drive train, driven through the equality.
  const int rhyp = requireId(m, mjOBJ_JOINT, "RHipYawPitch");
  r_hyp_qpos_ = m->jnt_qposadr[rhyp];
  const int rdof = m->jnt_dofadr[rhyp];
  m->dof_damping[rdof] = params_.hip_yaw_pitch.damping;
  m->dof_armature[rdof] = params_.hip_yaw_pitch.armature;
  m->dof_frictionloss[rdof] = params_.hip_yaw_pitch.frictionloss;

  // Stiff coupling (error ~1 mrad under asymmetric load); never below 2 steps, where MuJoCo would
  // clamp it and make the result depend on the step.
  const int eq = requireId(m, mjOBJ_EQUALITY, "hip_yaw_pitch_coupling");
  m->eq_solref[mjNREF * eq + 0] = std::max(0.005, 2.0 * params_.physics_dt);
  m->eq_solref[mjNREF * eq + 1] = 1.0;

  torso_body_ = requireId(m, mjOBJ_BODY, "torso");
  floor_geom_ = requireId(m, mjOBJ_GEOM, "floor");
  sole_geom_ = {requireId(m, mjOBJ_GEOM, "l_sole_box"), requireId(m, mjOBJ_GEOM, "r_sole_box")};
  sole_site_ = {requireId(m, mjOBJ_SITE, "l_sole"), requireId(m, mjOBJ_SITE, "r_sole")};
  gyro_adr_ = m->sensor_adr[requireId(m, mjOBJ_SENSOR, "gyro")];
  accel_adr_ = m->sensor_adr[requireId(m, mjOBJ_SENSOR, "accelerometer")];

  for (int g = 0; g < m->ngeom; ++g) {
    m->geom_solref[mjNREF * g + 0] = params_.contact_timeconst;
    m->geom_solref[mjNREF * g + 1] = params_.contact_dampratio;
    m->geom_friction[3 * g] = params_.friction;
  }
  for (int f = 0; f < 2; ++f) {
    fsr_box_[f][0] = kFsr[f][0][0];                          // front x
    fsr_box_[f][1] = 0.5 * (kFsr[f][2][0] + kFsr[f][3][0]);  // rear x
    fsr_box_[f][2] = 0.5 * (kFsr[f][0][1] + kFsr[f][2][1]);  // left y
    fsr_box_[f][3] = 0.5 * (kFsr[f][1][1] + kFsr[f][3][1]);  // right y
  }
  total_mass_ = 0.0;
  for (int b = 1; b < m->nbody; ++b) total_mass_ += m->body_mass[b];
}

void SimRobot::reset(const JointArray& pose_in, double initial_roll) {
  if (!std::isfinite(initial_roll) || std::fabs(initial_roll) > 1.0)
    throw std::invalid_argument("SimRobot::reset: initial_roll must be finite and |initial_roll| <= 1 rad");
  mjModel* m = model_;
  mjData* d = data_;
  JointArray pose = pose_in;
  for (std::size_t i = 0; i < kJointCount; ++i)
    if (!std::isfinite(pose[i]))
      throw std::invalid_argument(std::string("SimRobot::reset: pose of ") + jointName(static_cast<Joint>(i)) +
                                  " is not finite");
  clampToLimits(pose);

  // A settled state of the same start condition: reset() depends on nothing else (mj_resetData clears all
  // of MuJoCo's state, the rest is set below), so restoring it is the same as settling again.
  if (params_.snapshots) {
    for (const SettledEntry& e : settled_)
      if (e.roll == initial_roll && e.pose == pose) {
        restoreState(e.state);
        ++settle_cache_hits_;
        return;
      }
  }

  mj_resetData(m, d);
  for (std::size_t i = 0; i < kJointCount; ++i) d->qpos[qpos_adr_[i]] = pose[i];
  d->qpos[r_hyp_qpos_] = pose[index(Joint::LHipYawPitch)];
  d->qpos[0] = d->qpos[1] = 0.0;
  d->qpos[2] = 0.5;
  d->qpos[3] = 1.0;
  d->qpos[4] = d->qpos[5] = d->qpos[6] = 0.0;
  mj_kinematics(m, d);

  // Level the soles: torso orientation = inverse of the mean sole orientation seen from the torso.
  const Eigen::Quaterniond ql(poseFrom(d->site_xpos + 3 * sole_site_[0], d->site_xmat + 9 * sole_site_[0]).linear());
  const Eigen::Quaterniond qr(poseFrom(d->site_xpos + 3 * sole_site_[1], d->site_xmat + 9 * sole_site_[1]).linear());
  Eigen::Quaterniond q_torso = ql.slerp(0.5, qr).inverse().normalized();
  Eigen::Vector3d p_torso(0.0, 0.0, 0.5);
  auto setRoot = [&](const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
    d->qpos[0] = p.x();
    d->qpos[1] = p.y();
    d->qpos[2] = p.z();
    d->qpos[3] = q.w();
    d->qpos[4] = q.x();
    d->qpos[5] = q.y();
    d->qpos[6] = q.z();
    mj_kinematics(m, d);
  };
  setRoot(p_torso, q_torso);

  auto corners = [this](int foot, Eigen::Vector3d out[8]) { soleCorners(foot, out); };
  // Centre the feet on the world origin.
  const Eigen::Vector3d mid = 0.5 * (Eigen::Vector3d(d->site_xpos + 3 * sole_site_[0]) +
                                     Eigen::Vector3d(d->site_xpos + 3 * sole_site_[1]));
  p_torso.x() -= mid.x();
  p_torso.y() -= mid.y();
  setRoot(p_torso, q_torso);

  if (initial_roll != 0.0) {
    // Pivot about the outer bottom edge of the sole the robot tilts onto.
    const int foot = initial_roll > 0.0 ? 1 : 0;
    Eigen::Vector3d c[8];
    corners(foot, c);
    Eigen::Vector3d pivot = c[0];
    for (const auto& v : c) {
      const bool further = foot == 1 ? v.y() < pivot.y() - 1e-12 : v.y() > pivot.y() + 1e-12;
      if (further || (std::fabs(v.y() - pivot.y()) <= 1e-12 && v.z() < pivot.z())) pivot = v;
    }
    const Eigen::AngleAxisd rx(initial_roll, Eigen::Vector3d::UnitX());
    hold_pivot_ = pivot;
    p_torso = pivot + rx * (p_torso - pivot);
    q_torso = (Eigen::Quaterniond(rx) * q_torso).normalized();
    setRoot(p_torso, q_torso);
  }
  // Lowest sole corner exactly on the floor.
  double zmin = 1e9;
  for (int f = 0; f < 2; ++f) {
    Eigen::Vector3d c[8];
    corners(f, c);
    for (const auto& v : c) zmin = std::min(zmin, v.z());
  }
  p_torso.z() -= zmin;
  hold_pivot_.z() -= zmin;
  setRoot(p_torso, q_torso);
  forwardSampled();

  Command hold;
  hold.position = pose;
  hold.stiffness.fill(1.0);
  pending_ = hold;
  commands_.fill(hold);
  for (std::size_t i = 0; i < kJointCount; ++i) servo_state_[i] = ServoState{pose[i], 0.0};
  command_head_ = 0;
  push_count_ = 0;
  fallen_ = false;
  warning_ = false;

  held_ = false;
  held_in_air_ = false;
  setFreeJointDamping(0.0, 0.0);
  if (params_.settle_time > 0.0) {
    // Tilted: the hand holds the robot on the edge while the servos sag and the contacts load, so the
    // robot is released at rest on loaded contacts (valid accelerometer and FSR frames from time 0).
    if (initial_roll != 0.0) setHeld(true);
    const int periods = static_cast<int>(std::ceil(params_.settle_time / params_.control_period - 1e-9));
    const int foot = initial_roll > 0.0 ? 1 : 0;
    for (int k = 0; k < periods; ++k) {
      physicsPeriod(hold, true);
      if (initial_roll != 0.0) {
        // Under the weight on its edge the leg's roll servos yield (~0.05 rad at kp 80): the hand turns the
        // robot further about the edge until the *sole* rests at initial_roll (integral action on the sole
        // roll), since the tilt is the sole's angle to the floor.
        const Eigen::Matrix3d Rs = poseFrom(d->site_xpos + 3 * sole_site_[foot], d->site_xmat + 9 * sole_site_[foot]).linear();
        const double delta = 0.05 * (initial_roll - std::atan2(Rs(2, 1), Rs(2, 2)));
        const Eigen::AngleAxisd turn(delta, Eigen::Vector3d::UnitX());
        held_orientation_ = turn.toRotationMatrix() * held_orientation_;
        const Eigen::Vector3d p(held_position_.x(), held_position_.y(), d->qpos[2]);
        held_position_ = (hold_pivot_ + turn * (p - hold_pivot_)).head<2>();
      }
    }
    held_ = false;
    d->time = 0.0;
    forwardSampled();
  }
  rng_.seed(params_.seed);
  normal_.reset();
  RawSensors s;
  sample(s);
  samples_.fill(s);
  sample_head_ = 0;
  fallen_ = false;
  warning_ = false;
  if (params_.snapshots) {
    constexpr std::size_t kSettledCapacity = 8;  // start conditions kept (a tilt bisection has ~8)
    if (settled_.size() >= kSettledCapacity) settled_.erase(settled_.begin());
    settled_.push_back(SettledEntry{pose, initial_roll, State()});
    saveState(settled_.back().state);
  }
}

void SimRobot::holdInAir(double lift) {
  if (!std::isfinite(lift) || lift < 0.0 || lift > 1.0)
    throw std::invalid_argument("SimRobot::holdInAir: lift must be in [0, 1] m");
  mjData* d = data_;
  d->qpos[2] += lift;
  mju_zero(d->qvel, model_->nv);
  mj_forward(model_, d);
  setHeld(true);
  held_height_ = d->qpos[2];
  held_in_air_ = true;
  setFreeJointDamping(kHandLinearDamping, kHandAngularDamping);
}

void SimRobot::setFreeJointDamping(double linear, double angular) noexcept {
  for (int a = 0; a < 6; ++a) model_->dof_damping[a] = a < 3 ? linear : angular;
}

void SimRobot::setHeld(bool held) noexcept {
  if (!held && held_in_air_) {
    held_in_air_ = false;
    setFreeJointDamping(0.0, 0.0);
  }
  if (held && !held_) {
    const Eigen::Isometry3d T = poseFrom(data_->xpos + 3 * torso_body_, data_->xmat + 9 * torso_body_);
    held_orientation_ = T.linear();
    held_position_ = T.translation().head<2>();
  }
  held_ = held;
}

void SimRobot::setCommand(const JointArray& position, const JointArray& stiffness) noexcept {
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const JointLimit& lim = jointLimit(static_cast<Joint>(i));
    if (std::isfinite(position[i])) pending_.position[i] = std::clamp(position[i], lim.min, lim.max);
    pending_.stiffness[i] = std::isfinite(stiffness[i]) ? std::clamp(stiffness[i], 0.0, 1.0) : 0.0;
  }
}

bool SimRobot::push(const Push& p) noexcept {
  if (push_count_ >= kMaxPushes) return false;
  if (!p.force.allFinite() || !p.point.allFinite() || !std::isfinite(p.start) || !std::isfinite(p.duration) ||
      p.duration <= 0.0)
    return false;
  pushes_[push_count_++] = p;
  return true;
}

bool SimRobot::push(const Eigen::Vector3d& force, double height, double start, double duration) noexcept {
  Push p;
  p.force = force;
  p.point = Eigen::Vector3d(0.0, 0.0, std::isfinite(height) ? height : 0.0);
  p.start = start;
  p.duration = duration;
  return push(p);
}

void SimRobot::physicsPeriod(const Command& applied, bool forwarded) noexcept {
  mjModel* m = model_;
  mjData* d = data_;
  // Sensors are read once per period: skip them (and the accelerometer's post-constraint pass)
  // in the intermediate steps; the final mj_forward computes them for the sampled state.
  m->opt.disableflags |= mjDSBL_SENSOR;
  const double half_step = 0.5 * params_.physics_dt;
  for (int step = 0; step < steps_per_period_; ++step) {
    // After mj_forward (reset / end of the previous period) the position and velocity stages are
    // current, so the first step can go straight to mj_step2.
    if (step > 0 || !forwarded) mj_step1(m, d);
    for (std::size_t i = 0; i < kJointCount; ++i) {
      filterReference(*servo_[i], applied.position[i], params_.physics_dt, servo_state_[i]);
      d->ctrl[i] = servoTorque(*servo_[i], servo_state_[i], d->qpos[qpos_adr_[i]], d->qvel[dof_adr_[i]],
                               applied.stiffness[i]);
    }
    mju_zero(d->qfrc_applied, m->nv);
    if (held_) {
      // The hand: PD wrench on the free joint (qvel[0..2] world linear, qvel[3..5] body angular, forces in
      // the same coordinates). Stiff enough that the gravity moment of the robot on its edge (~3 N·m)
      // deflects it by ~1.5 mrad; z is left free so the weight goes into the sole contacts.
      constexpr double kp_rot = 2000.0, kp_lin = 3000.0;
      // In the air the hand alone carries the torso, whose own inertia (~0.03 kg·m² about x) is too small for
      // an explicit damper of 30 N·m·s/rad at 1 ms (kd·dt/J ≈ 1: unstable): there the damping is the free
      // joint's dof_damping, which the Euler integrator treats implicitly (holdInAir), and not applied here.
      const double kd_rot = held_in_air_ ? 0.0 : kHandAngularDamping;
      const double kd_lin = held_in_air_ ? 0.0 : kHandLinearDamping;
      const Eigen::Matrix3d R = poseFrom(d->xpos + 3 * torso_body_, d->xmat + 9 * torso_body_).linear();
      const Eigen::AngleAxisd err(held_orientation_ * R.transpose());
      const Eigen::Vector3d w_body(d->qvel[3], d->qvel[4], d->qvel[5]);
      const Eigen::Vector3d tau_world = kp_rot * err.angle() * err.axis() - kd_rot * (R * w_body);
      const Eigen::Vector3d tau_body = R.transpose() * tau_world;
      d->qfrc_applied[0] = kp_lin * (held_position_.x() - d->qpos[0]) - kd_lin * d->qvel[0];
      d->qfrc_applied[1] = kp_lin * (held_position_.y() - d->qpos[1]) - kd_lin * d->qvel[1];
      for (int a = 0; a < 3; ++a) d->qfrc_applied[3 + a] = tau_body[a];
      // In the air the height too, with the weight as feed-forward (no sag).
      if (held_in_air_) d->qfrc_applied[2] = kp_lin * (held_height_ - d->qpos[2]) + total_mass_ * -m->opt.gravity[2];
    }
    // A push is active in the steps whose start time lies in [start, start + duration): the
    // impulse is force × duration exactly when start and duration are multiples of physics_dt.
    for (int k = 0; k < push_count_; ++k) {
      const Push& p = pushes_[k];
      if (d->time + half_step >= p.start && d->time + half_step < p.start + p.duration) {
        const Eigen::Isometry3d T = poseFrom(d->xpos + 3 * torso_body_, d->xmat + 9 * torso_body_);
        const Eigen::Vector3d point = T * p.point;
        const mjtNum torque[3] = {0.0, 0.0, 0.0};
        mj_applyFT(m, d, p.force.data(), torque, point.data(), torso_body_, d->qfrc_applied);
      }
    }
    mj_step2(m, d);
    if (d->warning[mjWARN_BADQACC].number > 0 || d->warning[mjWARN_BADQPOS].number > 0 ||
        d->warning[mjWARN_BADQVEL].number > 0)
      warning_ = true;
  }
  m->opt.disableflags &= ~mjDSBL_SENSOR;
  forwardSampled();
}

void SimRobot::forwardSampled() noexcept {
  // mj_forward normalises the free joint's quaternion in qpos, and its constraint solve starts from
  // qacc_warmstart and overwrites it with its result: keep both as they were before, so that restoreState()
  // repeats this very mj_forward (bit-identical) from a saved state.
  std::copy(data_->qpos, data_->qpos + model_->nq, forward_qpos_.begin());
  std::copy(data_->qacc_warmstart, data_->qacc_warmstart + model_->nv, forward_warmstart_.begin());
  mj_forward(model_, data_);
  mj_subtreeVel(model_, data_);
}

void SimRobot::stepControlPeriod() noexcept {
  command_head_ = (command_head_ + 1) % (kMaxDelay + 1);
  commands_[command_head_] = pending_;
  const int applied_index = (command_head_ - command_delay_ + (kMaxDelay + 1)) % (kMaxDelay + 1);
  physicsPeriod(commands_[applied_index], true);
  sample_head_ = (sample_head_ + 1) % (kMaxDelay + 1);
  RawSensors& s = samples_[sample_head_];
  sample(s);  // includes the stiffness in force (the applied command's)
  updateFallen();
}

const RawSensors& SimRobot::sensors() const noexcept {
  const int i = (sample_head_ - params_.sensor_delay_cycles + (kMaxDelay + 1)) % (kMaxDelay + 1);
  return samples_[i];
}

double SimRobot::time() const noexcept { return data_->time; }

double SimRobot::gauss(double sd) noexcept { return sd > 0.0 ? sd * normal_(rng_) : 0.0; }

void SimRobot::footForces(int foot, double& normal, Eigen::Vector2d& cop) const noexcept {
  const mjModel* m = model_;
  const mjData* d = data_;
  const Eigen::Isometry3d sole =
      poseFrom(d->site_xpos + 3 * sole_site_[foot], d->site_xmat + 9 * sole_site_[foot]);
  const Eigen::Vector3d z = sole.linear().col(2);
  normal = 0.0;
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const bool g1 = c.geom1 == sole_geom_[foot], g2 = c.geom2 == sole_geom_[foot];
    const bool floor = c.geom1 == floor_geom_ || c.geom2 == floor_geom_;
    if (!(g1 || g2) || !floor) continue;
    mjtNum f[6];
    mj_contactForce(m, d, i, f);
    // Contact frame rows: normal (from geom1 to geom2), two tangents; the force acts on geom2.
    Eigen::Vector3d F = f[0] * Eigen::Vector3d(c.frame[0], c.frame[1], c.frame[2]) +
                        f[1] * Eigen::Vector3d(c.frame[3], c.frame[4], c.frame[5]) +
                        f[2] * Eigen::Vector3d(c.frame[6], c.frame[7], c.frame[8]);
    if (g1) F = -F;
    const double fn = F.dot(z);
    if (!(fn > 0.0)) continue;
    const Eigen::Vector3d local = sole.inverse() * Eigen::Vector3d(c.pos[0], c.pos[1], c.pos[2]);
    normal += fn;
    moment += fn * local.head<2>();
  }
  cop = normal > 1e-9 ? Eigen::Vector2d(moment / normal) : Eigen::Vector2d::Zero();
}

void SimRobot::sample(RawSensors& s) noexcept {
  const mjModel* m = model_;
  const mjData* d = data_;
  (void)m;
  s.time = d->time;
  const Eigen::Matrix3d R = poseFrom(d->xpos + 3 * torso_body_, d->xmat + 9 * torso_body_).linear();
  for (int k = 0; k < 3; ++k) {
    // MuJoCo's accelerometer measures proper acceleration (+g up at rest); LoLA reports the
    // gravity direction (z ≈ −9.81 upright, src/sim/model/README.md §4), i.e. its negative.
    s.accelerometer[k] = static_cast<float>(-d->sensordata[accel_adr_ + k] + gauss(params_.accelerometer_noise));
    s.gyroscope[k] = static_cast<float>(d->sensordata[gyro_adr_ + k] + gauss(params_.gyro_noise));
  }
  // IMU-board angles: roll and pitch of the torso (AngleY > 0 leaning forward).
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(2, 1), R(2, 2)));
  s.angles[0] = static_cast<float>(roll + gauss(params_.angles_noise));
  s.angles[1] = static_cast<float>(pitch + gauss(params_.angles_noise));
  const double res = params_.encoder_resolution;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    double q = d->qpos[qpos_adr_[i]] + gauss(params_.encoder_noise);
    if (res > 0.0) q = res * std::round(q / res);
    s.position[i] = q;
  }
  s.stiffness = commands_[(command_head_ - command_delay_ + (kMaxDelay + 1)) % (kMaxDelay + 1)].stiffness;
  const double sat = params_.fsr_saturation > 0.0 ? params_.fsr_saturation / kGravity : 1e9;
  for (int f = 0; f < 2; ++f) {
    double n = 0.0;
    Eigen::Vector2d cop;
    footForces(f, n, cop);
    const auto& b = fsr_box_[f];
    // Bilinear split onto the FSR rectangle: the four readings sum to the normal force and their
    // weighted position is the centre of pressure (clamped to the rectangle when the CoP is outside).
    const double u = std::clamp((cop.x() - b[1]) / (b[0] - b[1]), 0.0, 1.0);
    const double v = std::clamp((cop.y() - b[3]) / (b[2] - b[3]), 0.0, 1.0);
    const double w[4] = {u * v, u * (1.0 - v), (1.0 - u) * v, (1.0 - u) * (1.0 - v)};
    for (int k = 0; k < 4; ++k) {
      const double kg = n * w[k] / kGravity + gauss(params_.fsr_noise);
      s.fsr[4 * f + k] = static_cast<float>(std::clamp(kg, 0.0, sat));
    }
  }
}

void SimRobot::soleCorners(int foot, Eigen::Vector3d out[8]) const noexcept {
  const mjData* d = data_;
  const int g = sole_geom_[foot];
  const Eigen::Isometry3d T = poseFrom(d->geom_xpos + 3 * g, d->geom_xmat + 9 * g);
  const mjtNum* s = model_->geom_size + 3 * g;
  for (int k = 0; k < 8; ++k)
    out[k] = T * Eigen::Vector3d((k & 1 ? 1 : -1) * s[0], (k & 2 ? 1 : -1) * s[1], (k & 4 ? 1 : -1) * s[2]);
}

bool SimRobot::nonSoleFloorContact() const noexcept {
  const mjData* d = data_;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const int other = c.geom1 == floor_geom_ ? c.geom2 : (c.geom2 == floor_geom_ ? c.geom1 : -1);
    if (other >= 0 && other != sole_geom_[0] && other != sole_geom_[1]) return true;
  }
  return false;
}

void SimRobot::updateFallen() noexcept {
  const double zz = data_->xmat[9 * torso_body_ + 8];  // torso z-axis · world z
  if (std::acos(std::clamp(zz, -1.0, 1.0)) > params_.fall_tilt || nonSoleFloorContact() || warning_)
    fallen_ = true;
}

GroundTruth SimRobot::truth() const noexcept {
  const mjModel* m = model_;
  const mjData* d = data_;
  GroundTruth t;
  t.time = d->time;
  t.torso = poseFrom(d->xpos + 3 * torso_body_, d->xmat + 9 * torso_body_);
  t.torso_velocity = Eigen::Vector3d(d->qvel[0], d->qvel[1], d->qvel[2]);  // free joint: world linear
  // Free joint angular velocity is in the body frame in MuJoCo.
  t.torso_angular_velocity = t.torso.linear() * Eigen::Vector3d(d->qvel[3], d->qvel[4], d->qvel[5]);
  t.com = Eigen::Vector3d(d->subtree_com + 3 * torso_body_);
  t.com_velocity = Eigen::Vector3d(d->subtree_linvel + 3 * torso_body_);
  t.torso_tilt = std::acos(std::clamp(t.torso.linear()(2, 2), -1.0, 1.0));
  for (int f = 0; f < 2; ++f) {
    t.sole[f] = poseFrom(d->site_xpos + 3 * sole_site_[f], d->site_xmat + 9 * sole_site_[f]);
    const Eigen::Matrix3d& R = t.sole[f].linear();
    t.sole_roll[f] = std::atan2(R(2, 1), R(2, 2));
    t.sole_pitch[f] = std::atan2(-R(2, 0), std::hypot(R(2, 1), R(2, 2)));
    Eigen::Vector3d c[8];
    soleCorners(f, c);
    double lowest = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& p : c) lowest = std::min(lowest, p.z());
    t.sole_clearance[f] = lowest;
  }
  double fz_total = 0.0;
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const bool floor1 = c.geom1 == floor_geom_, floor2 = c.geom2 == floor_geom_;
    if (floor1 == floor2) continue;  // not a robot–floor contact
    const int geom = floor1 ? c.geom2 : c.geom1;
    mjtNum f[6];
    mj_contactForce(m, d, i, f);
    Eigen::Vector3d F = f[0] * Eigen::Vector3d(c.frame[0], c.frame[1], c.frame[2]) +
                        f[1] * Eigen::Vector3d(c.frame[3], c.frame[4], c.frame[5]) +
                        f[2] * Eigen::Vector3d(c.frame[6], c.frame[7], c.frame[8]);
    if (!floor1) F = -F;  // force on the robot geom
    const int foot = geom == sole_geom_[0] ? 0 : (geom == sole_geom_[1] ? 1 : -1);
    const double fz = std::max(0.0, F.z());
    if (foot >= 0) t.foot_force[foot] += fz;
    fz_total += fz;
    moment += fz * Eigen::Vector2d(c.pos[0], c.pos[1]);
    if (t.contact_count < kMaxTruthContacts) {
      ContactPoint& cp = t.contacts[t.contact_count++];
      cp.position = Eigen::Vector3d(c.pos[0], c.pos[1], c.pos[2]);
      cp.normal_force = fz;
      cp.foot = foot;
    }
  }
  t.zmp = fz_total > 1e-6 ? Eigen::Vector2d(moment / fz_total) : Eigen::Vector2d(t.com.head<2>());
  for (int f = 0; f < 2; ++f) t.foot_contact[f] = t.foot_force[f] > params_.contact_threshold;
  t.fallen = fallen_;
  t.physics_warning = warning_;
  return t;
}

Eigen::Isometry3d SimRobot::bodyPose(const std::string& name) const {
  const int id = mj_name2id(model_, mjOBJ_BODY, name.c_str());
  if (id < 0) throw std::invalid_argument("SimRobot::bodyPose: no body \"" + name + "\"");
  return poseFrom(data_->xpos + 3 * id, data_->xmat + 9 * id);
}

Eigen::Isometry3d SimRobot::sitePose(const std::string& name) const {
  const int id = mj_name2id(model_, mjOBJ_SITE, name.c_str());
  if (id < 0) throw std::invalid_argument("SimRobot::sitePose: no site \"" + name + "\"");
  return poseFrom(data_->site_xpos + 3 * id, data_->site_xmat + 9 * id);
}

JointArray defaultStandingPose() {
  JointArray q{};
  auto set = [&q](Joint j, double v) { q[index(j)] = v; };
  // Legs: hip −0.5, knee +1.0, ankle −0.5 rad keeps the soles parallel to the torso (pitch sum 0).
  for (Joint j : {Joint::LHipPitch, Joint::RHipPitch, Joint::LAnklePitch, Joint::RAnklePitch}) set(j, -0.5);
  set(Joint::LKneePitch, 1.0);
  set(Joint::RKneePitch, 1.0);
  // Arms hanging at the sides, elbows slightly bent, clear of the legs.
  set(Joint::LShoulderPitch, 1.5);
  set(Joint::RShoulderPitch, 1.5);
  set(Joint::LShoulderRoll, 0.15);
  set(Joint::RShoulderRoll, -0.15);
  set(Joint::LElbowYaw, -1.2);
  set(Joint::RElbowYaw, 1.2);
  set(Joint::LElbowRoll, -0.4);
  set(Joint::RElbowRoll, 0.4);
  return q;
}

}  // namespace naowalk::sim
