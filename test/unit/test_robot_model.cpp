// Robot model: mass table, forward kinematics of the whole tree, whole-body CoM (brute force,
// symmetry, zero pose), the default standing pose, sole/FSR geometry, no allocation.
#include "naowalk/leg_kinematics.hpp"
#include "naowalk/robot_model.hpp"

#include "allocation_counter.hpp"
#include "check.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

using namespace naowalk;

namespace {

Eigen::Vector3d vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

JointArray randomPose(std::mt19937& rng) {
  JointArray q{};
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const JointLimit& l = jointLimit(static_cast<Joint>(i));
    q[i] = std::uniform_real_distribution<double>(l.min, l.max)(rng);
  }
  return q;
}

Eigen::Isometry3d trans(double x, double y, double z) {
  return Eigen::Isometry3d(Eigen::Translation3d(x, y, z));
}
Eigen::Isometry3d rot(double a, const Eigen::Vector3d& axis) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(a, axis));
}

/// Left/right mirror of a configuration (reflection y → −y): swap sides, negate roll and yaw joints.
JointArray mirror(const JointArray& q) {
  auto g = [&q](Joint j) { return q[index(j)]; };
  JointArray m = q;
  auto set = [&m](Joint j, double v) { m[index(j)] = v; };
  set(Joint::HeadYaw, -g(Joint::HeadYaw));
  const Joint pairs[][2] = {{Joint::LShoulderPitch, Joint::RShoulderPitch},
                            {Joint::LShoulderRoll, Joint::RShoulderRoll},
                            {Joint::LElbowYaw, Joint::RElbowYaw},
                            {Joint::LElbowRoll, Joint::RElbowRoll},
                            {Joint::LWristYaw, Joint::RWristYaw},
                            {Joint::LHipRoll, Joint::RHipRoll},
                            {Joint::LHipPitch, Joint::RHipPitch},
                            {Joint::LKneePitch, Joint::RKneePitch},
                            {Joint::LAnklePitch, Joint::RAnklePitch},
                            {Joint::LAnkleRoll, Joint::RAnkleRoll},
                            {Joint::LHand, Joint::RHand}};
  for (const auto& p : pairs) {
    const bool flip = p[0] == Joint::LShoulderRoll || p[0] == Joint::LElbowYaw ||
                      p[0] == Joint::LElbowRoll || p[0] == Joint::LWristYaw ||
                      p[0] == Joint::LHipRoll || p[0] == Joint::LAnkleRoll;
    const double s = flip ? -1.0 : 1.0;
    set(p[0], s * g(p[1]));
    set(p[1], s * g(p[0]));
  }
  // HipYawPitch (one motor, mirrored axes) maps to itself.
  return m;
}

}  // namespace

TEST_CASE(total_mass_v5_table_with_v6_head) {
  double sum = 0.0;
  for (std::size_t i = 0; i < kLinkCount; ++i) sum += linkInfo(static_cast<Link>(i)).mass;
  CHECK_NEAR(totalMass(), sum, 1e-15);
  std::printf("    total mass %.5f kg\n", totalMass());
  CHECK_NEAR(totalMass(), 5.36, 0.005);  // src/sim/model/README.md §2.2: V6 (B-Human model) 5.360 kg
  // With the V5 head it must reproduce the URDF5 link sum, 5.305 kg (src/sim/model/README.md §2.2).
  CHECK_NEAR(totalMass() - nao::kHeadV6Mass + nao::kHeadV5Mass, 5.305, 0.001);
  // The massless frames carry nothing.
  for (std::size_t i = kMassLinkCount; i < kLinkCount; ++i)
    CHECK_EQ(linkInfo(static_cast<Link>(i)).mass, 0.0);
}

TEST_CASE(link_table_is_consistent) {
  for (std::size_t i = 1; i < kLinkCount; ++i) {
    const LinkInfo& l = linkInfo(static_cast<Link>(i));
    CHECK_LT(static_cast<std::size_t>(l.parent), i);  // parents come first
    if (l.joint >= 0) CHECK_NEAR(vec(l.axis).norm(), 1.0, 1e-15);
    // Inertia about the CoM must be a physical tensor: positive definite, triangle inequality.
    if (l.mass > 0.0) {
      Eigen::Matrix3d I;
      I << l.inertia[0], l.inertia[3], l.inertia[4], l.inertia[3], l.inertia[1], l.inertia[5],
          l.inertia[4], l.inertia[5], l.inertia[2];
      const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
      CHECK_GT(ev.minCoeff(), 0.0);
      CHECK_LE(ev(2), ev(0) + ev(1));
    }
  }
  CHECK_EQ(linkInfo(Link::RPelvis).joint, static_cast<int>(index(Joint::LHipYawPitch)));
  CHECK_EQ(linkInfo(Link::Head).mass, 0.65973);
}

TEST_CASE(zero_pose_frames_and_com_by_hand) {
  const JointArray q{};
  // At the zero pose every frame has the torso orientation: origins are sums of offsets.
  const Eigen::Isometry3d grip = linkPose(q, Link::LGripper);
  CHECK_NEAR(grip.translation().x(), 0.105 + 0.05595 + 0.05775, 1e-15);
  CHECK_NEAR(grip.translation().y(), 0.098 + 0.015, 1e-15);
  CHECK_NEAR(grip.translation().z(), 0.1 - 0.01231, 1e-15);
  CHECK_NEAR(linkPose(q, Link::Head).translation().z(), 0.1265, 1e-15);
  CHECK_NEAR(linkPose(q, Link::RSole).translation().y(), -0.05, 1e-15);
  CHECK_NEAR(linkPose(q, Link::RSole).translation().z(), -nao::kZeroPoseTorsoHeight, 1e-15);

  Eigen::Vector3d origins[kLinkCount];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < kMassLinkCount; ++i) {
    const LinkInfo& l = linkInfo(static_cast<Link>(i));
    origins[i] = (i == 0 ? Eigen::Vector3d::Zero()
                         : Eigen::Vector3d(origins[static_cast<std::size_t>(l.parent)])) +
                 vec(l.origin);
    sum += l.mass * (origins[i] + vec(l.com));
  }
  const Eigen::Vector3d expected = sum / totalMass();
  const Eigen::Vector3d c = centerOfMass(q);
  CHECK_NEAR((c - expected).norm(), 0.0, 1e-15);
  std::printf("    zero-pose CoM (torso frame) = (%.5f, %.5f, %.5f) m, %.5f m above the soles\n", c.x(),
              c.y(), c.z(), c.z() + nao::kZeroPoseTorsoHeight);
  CHECK_NEAR(c.x(), 0.0212, 0.0005);  // arms forward pull the CoM ahead of the torso origin
  CHECK_NEAR(c.z(), -0.0328, 0.0005);
}

TEST_CASE(arm_and_head_chains_match_explicit_transforms) {
  std::mt19937 rng(3);
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ();
  for (int n = 0; n < 100; ++n) {
    const JointArray q = randomPose(rng);
    auto g = [&q](Joint j) { return q[index(j)]; };
    const Eigen::Isometry3d head =
        trans(0, 0, 0.1265) * rot(g(Joint::HeadYaw), Z) * rot(g(Joint::HeadPitch), Y);
    CHECK_LT((linkPose(q, Link::Head).matrix() - head.matrix()).norm(), 1e-14);
    for (int side = 0; side < 2; ++side) {
      const double s = side == 0 ? 1.0 : -1.0;
      const Joint sp = side == 0 ? Joint::LShoulderPitch : Joint::RShoulderPitch;
      const Joint sr = side == 0 ? Joint::LShoulderRoll : Joint::RShoulderRoll;
      const Joint ey = side == 0 ? Joint::LElbowYaw : Joint::RElbowYaw;
      const Joint er = side == 0 ? Joint::LElbowRoll : Joint::RElbowRoll;
      const Joint wy = side == 0 ? Joint::LWristYaw : Joint::RWristYaw;
      const Eigen::Isometry3d grip = trans(0, s * 0.098, 0.1) * rot(g(sp), Y) * rot(g(sr), Z) *
                                     trans(0.105, s * 0.015, 0) * rot(g(ey), X) * rot(g(er), Z) *
                                     trans(0.05595, 0, 0) * rot(g(wy), X) *
                                     trans(0.05775, 0, -0.01231);
      CHECK_LT((linkPose(q, side == 0 ? Link::LGripper : Link::RGripper).matrix() - grip.matrix())
                   .norm(),
               1e-14);
    }
    // Legs against LegKinematics::forward (a separate implementation of the chain).
    const LegKinematics lk;
    for (Side s : {Side::Left, Side::Right}) {
      const Eigen::Isometry3d a = lk.forward(s, LegKinematics::legAngles(q, s));
      const Eigen::Isometry3d b = linkPose(q, s == Side::Left ? Link::LSole : Link::RSole);
      CHECK_LT((a.matrix() - b.matrix()).norm(), 1e-14);
    }
  }
}

TEST_CASE(com_of_random_pose_equals_brute_force_sum) {
  std::mt19937 rng(2024);
  double worst = 0.0;
  for (int n = 0; n < 200; ++n) {
    const JointArray q = randomPose(rng);
    // Brute force: each link's pose by its own chain walk (linkPose), mass-weighted CoM points.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double mass = 0.0;
    for (std::size_t i = 0; i < kLinkCount; ++i) {
      const LinkInfo& l = linkInfo(static_cast<Link>(i));
      sum += l.mass * (linkPose(q, static_cast<Link>(i)) * vec(l.com));
      mass += l.mass;
    }
    worst = std::max(worst, (centerOfMass(q) - sum / mass).norm());
    // allLinkPoses and linkPose agree frame by frame.
    LinkPoses all;
    allLinkPoses(q, all);
    for (std::size_t i = 0; i < kLinkCount; ++i)
      worst = std::max(worst, (all[i].matrix() - linkPose(q, static_cast<Link>(i)).matrix()).norm());
  }
  CHECK_LT(worst, 1e-14);
  // Moving one arm moves the CoM by exactly that arm's share: lifting both arms up (shoulder pitch
  // −π/2) raises the CoM.
  JointArray q{};
  const double z0 = centerOfMass(q).z();
  q[index(Joint::LShoulderPitch)] = q[index(Joint::RShoulderPitch)] = -M_PI / 2;
  CHECK_GT(centerOfMass(q).z() - z0, 0.005);
}

TEST_CASE(mirrored_configuration_mirrors_the_com) {
  std::mt19937 rng(77);
  const LinkInfo& h = linkInfo(Link::Head);
  for (int n = 0; n < 200; ++n) {
    JointArray q = randomPose(rng);
    q[index(Joint::HeadYaw)] = 0.0;  // keeps the head's (asymmetric, V6) CoM y fixed in the torso frame
    const JointArray m = mirror(q);  // (may leave the slightly asymmetric limits: irrelevant here)
    const Eigen::Vector3d a = centerOfMass(q), b = centerOfMass(m);
    // Every link but the V6 head is y-symmetric, so y(q) + y(m) = 2·m_head·y_head / M exactly.
    CHECK_NEAR(a.y() + b.y(), 2.0 * h.mass * h.com[1] / totalMass(), 1e-12);
    CHECK_NEAR(a.x(), b.x(), 1e-12);
    CHECK_NEAR(a.z(), b.z(), 1e-12);
  }
  // A clearly asymmetric pose moves the CoM sideways, and its mirror the other way.
  JointArray q{};
  q[index(Joint::LShoulderRoll)] = 1.3;
  q[index(Joint::LHipRoll)] = 0.5;
  const double y = centerOfMass(q).y(), y_mirrored = centerOfMass(mirror(q)).y();
  CHECK_GT(y, 0.005);
  CHECK_LT(y_mirrored, -0.005);
}

TEST_CASE(non_finite_angles_are_treated_as_zero) {
  JointArray q{};
  q[index(Joint::LKneePitch)] = std::numeric_limits<double>::quiet_NaN();
  q[index(Joint::HeadYaw)] = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d c = centerOfMass(q);
  CHECK(c.allFinite());
  CHECK_NEAR((c - centerOfMass(JointArray{})).norm(), 0.0, 1e-15);
  CHECK(linkPose(q, Link::LSole).matrix().allFinite());
}

TEST_CASE(standing_pose_puts_com_0_255_m_above_the_soles) {
  const JointArray q = standingPose();
  JointArray clamped = q;
  CHECK(!clampToLimits(clamped));  // within the V6 limits
  const Eigen::Isometry3d l = linkPose(q, Link::LSole), r = linkPose(q, Link::RSole);
  const Eigen::Vector3d c = centerOfMass(q);
  const double height = c.z() - l.translation().z();
  std::printf("    standing: CoM (torso) = (%.5f, %.5f, %.5f), %.5f m above the soles; soles at x %.5f, "
              "z %.5f\n",
              c.x(), c.y(), c.z(), height, l.translation().x(), l.translation().z());
  CHECK_NEAR(height, 0.255, 2e-6);
  CHECK_NEAR(c.x(), l.translation().x(), 2e-6);          // CoM above the sole points in x
  CHECK_NEAR(c.y(), 0.5 * (l.translation().y() + r.translation().y()), 0.0005);  // head asymmetry only
  CHECK_NEAR(l.translation().y() - r.translation().y(), 0.1, 1e-6);
  CHECK_NEAR(l.translation().z(), r.translation().z(), 1e-12);
  CHECK_NEAR(l.translation().x(), r.translation().x(), 1e-12);
  CHECK_LT((l.linear() - Eigen::Matrix3d::Identity()).norm(), 2e-6);  // flat soles, upright torso
  CHECK_LT((r.linear() - Eigen::Matrix3d::Identity()).norm(), 2e-6);
  CHECK_GT(q[index(Joint::LKneePitch)], 1.0);  // knees really bent
}

TEST_CASE(sole_outline_and_fsrs) {
  const nao::SoleRect l = nao::soleRect(Side::Left), r = nao::soleRect(Side::Right);
  CHECK_EQ(l.x_max, 0.10);
  CHECK_EQ(l.x_min, -0.05);
  CHECK_EQ(l.y_max, 0.050);  // outer edge of the left foot is +y
  CHECK_EQ(l.y_min, -0.039);
  CHECK_EQ(r.y_min, -0.050);  // right foot mirrored
  CHECK_EQ(r.y_max, 0.039);
  for (std::size_t i = 0; i < 8; ++i) {
    const nao::SoleRect& s = i < 4 ? l : r;
    const nao::FsrPosition& f = nao::kFsrPositions[i];
    CHECK(f.x > s.x_min && f.x < s.x_max && f.y > s.y_min && f.y < s.y_max);
  }
  // Front sensors ahead of rear ones; "Left" sensors at larger y than "Right" ones.
  for (std::size_t foot = 0; foot < 2; ++foot) {
    const auto* f = &nao::kFsrPositions[4 * foot];
    CHECK_GT(f[0].x, f[2].x);
    CHECK_GT(f[0].y, f[1].y);
    CHECK_GT(f[2].y, f[3].y);
  }
  // Aldebaran's right rear pair is not the exact mirror of the left one (src/sim/model/README.md §3.2).
  CHECK_EQ(nao::kFsrPositions[6].x, -0.03025);
  CHECK_EQ(nao::kFsrPositions[6].y, 0.0191);
}

TEST_CASE(com_and_fk_do_not_allocate) {
  std::mt19937 rng(5);
  const JointArray q = randomPose(rng);
  double sink = 0.0;
  LinkPoses all;
  AllocationCounter::reset();
  for (int i = 0; i < 1000; ++i) {
    sink += centerOfMass(q).z() + linkPose(q, Link::RSole).translation().z() + totalMass();
    allLinkPoses(q, all);
    sink += all[5].translation().x();
  }
  CHECK_EQ(AllocationCounter::count(), 0);
  CHECK(std::isfinite(sink));
}

NAOWALK_TEST_MAIN()
