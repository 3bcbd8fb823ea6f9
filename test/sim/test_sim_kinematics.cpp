// The model and the library agree on the robot: for random joint configurations within the V6 limits, the
// library's forward kinematics (robot_model linkPose, LegKinematics::forward) equals the MJCF model's body and
// site poses (MuJoCo mj_kinematics) within 1 mm and 1 mrad, relative to the torso.
#include "check.hpp"

#include "naowalk/leg_kinematics.hpp"
#include "naowalk/robot_model.hpp"
#include "naowalk/sim/sim_robot.hpp"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

using namespace naowalk;

namespace {

struct Model {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  Model() {
    char err[512] = "";
    m = mj_loadXML(sim::SimRobot::defaultModelPath().c_str(), nullptr, err, sizeof(err));
    if (!m) std::fprintf(stderr, "model: %s\n", err);
    d = m ? mj_makeData(m) : nullptr;
  }
  ~Model() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
  Eigen::Isometry3d pose(const mjtNum* pos, const mjtNum* mat) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = mat[3 * r + c];
    T.linear() = R;
    T.translation() = Eigen::Vector3d(pos[0], pos[1], pos[2]);
    return T;
  }
  Eigen::Isometry3d body(int id) const { return pose(d->xpos + 3 * id, d->xmat + 9 * id); }
  Eigen::Isometry3d site(int id) const { return pose(d->site_xpos + 3 * id, d->site_xmat + 9 * id); }
  void set(const JointArray& q) {
    mj_resetData(m, d);
    for (std::size_t i = 0; i < kJointCount; ++i) {
      const int j = mj_name2id(m, mjOBJ_JOINT, jointName(static_cast<Joint>(i)));
      d->qpos[m->jnt_qposadr[j]] = q[i];
    }
    // The shared hip motor: RHipYawPitch = q[LHipYawPitch] (the model's equality constraint holds it there).
    const int r = mj_name2id(m, mjOBJ_JOINT, "RHipYawPitch");
    d->qpos[m->jnt_qposadr[r]] = q[index(Joint::LHipYawPitch)];
    mj_kinematics(m, d);
    mj_comPos(m, d);  // subtree centres of mass
  }
};

double angleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

JointArray randomPose(std::mt19937& rng) {
  JointArray q{};
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const JointLimit& lim = jointLimit(static_cast<Joint>(i));
    q[i] = std::uniform_real_distribution<double>(lim.min, lim.max)(rng);
  }
  return q;
}

}  // namespace

TEST_CASE(every_joint_exists_in_the_model) {
  Model model;
  CHECK(model.m != nullptr);
  if (!model.m) return;
  for (std::size_t i = 0; i < kJointCount; ++i)
    CHECK_GE(mj_name2id(model.m, mjOBJ_JOINT, jointName(static_cast<Joint>(i))), 0);
  CHECK_GE(mj_name2id(model.m, mjOBJ_JOINT, "RHipYawPitch"), 0);
  CHECK_GE(mj_name2id(model.m, mjOBJ_SITE, "l_sole"), 0);
  CHECK_GE(mj_name2id(model.m, mjOBJ_SITE, "r_sole"), 0);
}

TEST_CASE(library_forward_kinematics_equals_model_body_poses) {
  Model model;
  if (!model.m) {
    CHECK(false);
    return;
  }
  const int torso = mj_name2id(model.m, mjOBJ_BODY, "torso");
  CHECK_GE(torso, 0);
  std::mt19937 rng(20120625);
  double worst_p = 0.0, worst_r = 0.0;
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const JointArray q = randomPose(rng);
    model.set(q);
    const Eigen::Isometry3d T0inv = model.body(torso).inverse();
    LinkPoses lib;
    allLinkPoses(q, lib);
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      const Link link = static_cast<Link>(l);
      Eigen::Isometry3d ours = lib[l];
      int id = -1;
      bool is_site = false;
      if (link == Link::LSole) id = mj_name2id(model.m, mjOBJ_SITE, "l_sole"), is_site = true;
      else if (link == Link::RSole) id = mj_name2id(model.m, mjOBJ_SITE, "r_sole"), is_site = true;
      else if (link == Link::LGripper) id = mj_name2id(model.m, mjOBJ_SITE, "l_hand_effector"), is_site = true;
      else if (link == Link::RGripper) id = mj_name2id(model.m, mjOBJ_SITE, "r_hand_effector"), is_site = true;
      else id = mj_name2id(model.m, mjOBJ_BODY, linkInfo(link).name);
      if (id < 0) {
        std::printf("no model frame for link %s\n", linkInfo(link).name);
        CHECK(false);
        continue;
      }
      const Eigen::Isometry3d theirs = T0inv * (is_site ? model.site(id) : model.body(id));
      const double dp = (ours.translation() - theirs.translation()).norm();
      // Effector sites carry no orientation convention of their own: compare positions only.
      const bool effector = link == Link::LGripper || link == Link::RGripper;
      const double dr = effector ? 0.0 : angleBetween(ours.linear(), theirs.linear());
      worst_p = std::max(worst_p, dp);
      worst_r = std::max(worst_r, dr);
      if (dp > 1e-3 || dr > 1e-3)
        std::printf("trial %d link %s: position error %.2e m, rotation error %.2e rad\n", trial,
                    linkInfo(link).name, dp, dr);
      CHECK_LE(dp, 1e-3);
      CHECK_LE(dr, 1e-3);
      ++compared;
    }
    // LegKinematics (the IK's own chain) agrees with the model's sole sites too.
    LegKinematics legs;
    for (Side side : {Side::Left, Side::Right}) {
      const bool left = side == Side::Left;
      LegAngles a;
      a.hip_yaw_pitch = q[index(Joint::LHipYawPitch)];
      a.hip_roll = q[index(left ? Joint::LHipRoll : Joint::RHipRoll)];
      a.hip_pitch = q[index(left ? Joint::LHipPitch : Joint::RHipPitch)];
      a.knee_pitch = q[index(left ? Joint::LKneePitch : Joint::RKneePitch)];
      a.ankle_pitch = q[index(left ? Joint::LAnklePitch : Joint::RAnklePitch)];
      a.ankle_roll = q[index(left ? Joint::LAnkleRoll : Joint::RAnkleRoll)];
      const Eigen::Isometry3d ours = legs.forward(side, a);
      const Eigen::Isometry3d theirs =
          T0inv * model.site(mj_name2id(model.m, mjOBJ_SITE, left ? "l_sole" : "r_sole"));
      CHECK_LE((ours.translation() - theirs.translation()).norm(), 1e-3);
      CHECK_LE(angleBetween(ours.linear(), theirs.linear()), 1e-3);
    }
  }
  std::printf("FK vs model: %d frames compared, worst position error %.3e m, worst rotation error %.3e rad\n",
              compared, worst_p, worst_r);
  CHECK_EQ(compared, 200 * static_cast<int>(kLinkCount));
}

TEST_CASE(model_centre_of_mass_equals_library_centre_of_mass) {
  Model model;
  if (!model.m) {
    CHECK(false);
    return;
  }
  const int torso = mj_name2id(model.m, mjOBJ_BODY, "torso");
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const JointArray q = randomPose(rng);
    model.set(q);
    // Whole-robot CoM of the model (subtree of the torso), in the torso frame.
    const Eigen::Vector3d c_world(model.d->subtree_com + 3 * torso);
    const Eigen::Vector3d c = model.body(torso).inverse() * c_world;
    CHECK_LE((c - centerOfMass(q)).norm(), 1e-3);
  }
}

// The estimator's lever arm of the inertial CoM velocity (state_estimator.hpp) uses the library's accelerometer
// position; the simulated accelerometer must sit there.
TEST_CASE(library_accelerometer_position_equals_the_model_site) {
  Model model;
  if (!model.m) {
    CHECK(false);
    return;
  }
  model.set(JointArray{});
  const int torso = mj_name2id(model.m, mjOBJ_BODY, "torso");
  const int site = mj_name2id(model.m, mjOBJ_SITE, "imu_accel");
  CHECK_GE(torso, 0);
  CHECK_GE(site, 0);
  const Eigen::Vector3d theirs = (model.body(torso).inverse() * model.site(site)).translation();
  CHECK_LT((theirs - nao::accelerometerPosition()).norm(), 1e-9);
}

NAOWALK_TEST_MAIN()
