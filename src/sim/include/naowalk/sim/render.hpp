// naowalk::sim::Renderer — pictures of the simulated Nao (issue 16): MuJoCo's offscreen renderer in a
// headless OpenGL context (EGL, Mesa's surfaceless platform: no display needed), with overlays drawn as extra
// scene geoms and text.
//
// Simulator side only, never in a control cycle: it reads a SimRobot (a private copy of its mjData, so
// MuJoCo's visualiser cannot touch the simulation's scratch memory either) and writes nothing back.
//
// What a frame shows:
//   - the robot and the floor (checker texture from src/sim/model/nao.xml), from a camera that follows the
//     robot: its target is the midpoint of the soles and its azimuth the torso heading, both low-passed
//     (time constant `camera_smoothing`) so the camera glides instead of swaying with every step;
//     CameraView::Side looks at the robot's right side, Front at its face, Follow from front-right above;
//   - yellow disc: the ground projection of the whole-robot CoM (drawn 16.5 mm up, just above the sole tops, so
//     a support foot does not hide it) (MuJoCo subtree CoM of the torso, ground
//     truth), with a thin line up to the CoM;
//   - red disc: the ground projection of the capture point cp = com + v·sqrt(z/g) (v: subtree linear
//     velocity, z: CoM height above the floor), joined to the CoM disc;
//   - cyan outline: the support polygon, the convex hull of the bottom corners of the sole boxes in contact
//     (GroundTruth::foot_contact) that lie within 5 mm of the floor — on a sole edge it shrinks to that edge;
//   - orange arrow: a push while it acts, ending at its point of application, 0.01 m per N within [0.2, 0.35] m;
//   - text: scenario time, the push force, "fallen", and a caller's note.
//
// Cost: ~40–80 ms per 640×480 frame on Mesa's llvmpipe (software rasteriser; measured figures in the
// README). The frame size is the model's offscreen buffer, <visual><global offwidth offheight/>.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

struct mjModel_;

namespace naowalk::sim {

class SimRobot;

/// An RGB image, 8 bits per channel, top row first.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< width·height·3 bytes
  const std::uint8_t* pixel(int x, int y) const noexcept { return rgb.data() + 3 * (y * width + x); }
};

enum class CameraView : std::uint8_t { Follow, Side, Front };
const char* cameraViewName(CameraView v) noexcept;
/// "follow" | "side" | "front"; false for anything else.
bool parseCameraView(const std::string& name, CameraView& out) noexcept;

/// The per-frame facts the overlays draw that are not in the robot's state.
struct FrameOverlay {
  double time = 0.0;                                      ///< s, scenario time (the text)
  Eigen::Vector3d push_force = Eigen::Vector3d::Zero();   ///< N, world; zero: no push acting
  double push_height = 0.0;                               ///< m above the torso origin along its z-axis
  std::string note;                                       ///< extra text line (may be empty)
};

class Renderer {
 public:
  struct Parameters {
    CameraView view = CameraView::Follow;
    double distance = 1.1;          ///< m from the camera target
    double elevation = -20.0;       ///< deg (negative: looking down)
    double target_height = 0.2;    ///< m, camera target above the floor
    double camera_smoothing = 0.6;  ///< s, time constant of the target and heading low-pass
    bool overlays = true;           ///< false: the model only (tests of the picture itself)
  };

  /// A headless GL context and MuJoCo's render context for the robot's model. Throws std::runtime_error
  /// whose message says what is missing (EGL library, surfaceless platform, or a build without EGL).
  Renderer(const SimRobot& robot, const Parameters& p);
  explicit Renderer(const SimRobot& robot) : Renderer(robot, Parameters()) {}
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Render the robot's current state. Frames should come in time order (the camera low-pass).
  Image render(const SimRobot& robot, const FrameOverlay& overlay);
  /// Same, into `out` (reuses its buffer).
  void render(const SimRobot& robot, const FrameOverlay& overlay, Image& out);

  int width() const noexcept;
  int height() const noexcept;
  /// e.g. "EGL 1.5 (Mesa Project)".
  const std::string& description() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace naowalk::sim
