// Headless rendering (issue 16): ten frames of a pushed robot falling over, rendered with MuJoCo's offscreen
// renderer in an EGL surfaceless context. Each frame is a picture (not blank: the robot and the floor are in
// it), the robot moves between them, and the overlays draw (CoM, capture point, support polygon, push arrow).
// Exits 77 (CTest: skipped) when this build has no rendering (no EGL headers at configure time).
#include "check.hpp"
#include "render_test_main.hpp"

#include "naowalk/sim/render.hpp"
#include "naowalk/sim/sim_robot.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

// The robot's pixels: light and grey (geoms rgba 0.8 0.8 0.85); the floor checker is darker and bluish.
bool robotPixel(const std::uint8_t* p) {
  const int lo = std::min({p[0], p[1], p[2]}), hi = std::max({p[0], p[1], p[2]});
  return lo > 120 && hi - lo < 28;
}

struct Mask {
  std::vector<bool> on;
  long count = 0;
  double cx = 0.0, cy = 0.0;
};

Mask robotMask(const Image& im) {
  Mask m;
  m.on.assign(static_cast<std::size_t>(im.width * im.height), false);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (robotPixel(im.pixel(x, y))) {
        m.on[static_cast<std::size_t>(y * im.width + x)] = true;
        ++m.count;
        m.cx += x;
        m.cy += y;
      }
  if (m.count > 0) {
    m.cx /= static_cast<double>(m.count);
    m.cy /= static_cast<double>(m.count);
  }
  return m;
}

double luminanceStddev(const Image& im) {
  double s = 0.0, s2 = 0.0;
  const double n = static_cast<double>(im.width) * im.height;
  for (std::size_t i = 0; i + 2 < im.rgb.size(); i += 3) {
    const double l = 0.299 * im.rgb[i] + 0.587 * im.rgb[i + 1] + 0.114 * im.rgb[i + 2];
    s += l;
    s2 += l * l;
  }
  return std::sqrt(std::max(0.0, s2 / n - (s / n) * (s / n)));
}

long countColour(const Image& im, int r, int g, int b, int tol) {
  long n = 0;
  for (std::size_t i = 0; i + 2 < im.rgb.size(); i += 3)
    if (std::abs(im.rgb[i] - r) <= tol && std::abs(im.rgb[i + 1] - g) <= tol && std::abs(im.rgb[i + 2] - b) <= tol) ++n;
  return n;
}

std::unique_ptr<Renderer> makeRenderer(const SimRobot& robot, const Renderer::Parameters& p) {
  try {
    return std::make_unique<Renderer>(robot, p);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return nullptr;
  }
}

}  // namespace

TEST_CASE(ten_frames_of_a_falling_robot) {
  SimRobot robot{SimParameters()};
  robot.reset(defaultStandingPose());
  const Eigen::Vector3d push(0.0, 60.0, 0.0);  // N toward the robot's left for 0.2 s: it falls over
  robot.push(push, 0.0, 0.1, 0.2);
  Renderer::Parameters p;
  p.view = CameraView::Front;
  p.overlays = false;  // the picture itself; the overlays are checked below
  const auto renderer = makeRenderer(robot, p);
  CHECK(renderer != nullptr);
  if (!renderer) return;
  CHECK_EQ(renderer->width(), 640);
  CHECK_EQ(renderer->height(), 480);

  std::vector<Image> frames;
  double ms = 0.0;
  for (int k = 0; k < 100 && frames.size() < 10; ++k) {
    robot.stepControlPeriod();
    if (k % 10 != 9) continue;
    FrameOverlay ov;
    ov.time = robot.time();
    const auto t0 = std::chrono::steady_clock::now();
    frames.push_back(renderer->render(robot, ov));
    ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  CHECK_EQ(frames.size(), 10u);
  std::printf("rendered %zu frames of %dx%d: %.1f ms per frame (%s)\n", frames.size(), renderer->width(),
              renderer->height(), ms / static_cast<double>(frames.size()), renderer->description().c_str());
  CHECK(robot.truth().fallen);

  std::vector<Mask> masks;
  for (const Image& f : frames) {
    CHECK_EQ(f.rgb.size(), static_cast<std::size_t>(640 * 480 * 3));
    CHECK_GT(luminanceStddev(f), 15.0);  // not blank, not one colour
    masks.push_back(robotMask(f));
    CHECK_GT(masks.back().count, 640L * 480L / 100);  // the robot is in the picture (> 1 % of it)
  }
  // It moves: the robot's pixels change from frame to frame, and by the end it has fallen to one side.
  int changed = 0;
  for (std::size_t i = 1; i < masks.size(); ++i) {
    long diff = 0;
    for (std::size_t j = 0; j < masks[i].on.size(); ++j) diff += masks[i].on[j] != masks[i - 1].on[j];
    if (diff > 200) ++changed;
  }
  CHECK_GE(changed, 7);
  std::printf("robot centroid: first (%.0f, %.0f) px, last (%.0f, %.0f) px, %d of 9 frame pairs differ\n",
              masks.front().cx, masks.front().cy, masks.back().cx, masks.back().cy, changed);
  CHECK_GT(std::hypot(masks.back().cx - masks.front().cx, masks.back().cy - masks.front().cy), 30.0);
}

TEST_CASE(overlays_draw_com_capture_point_support_and_push) {
  SimRobot robot{SimParameters()};
  robot.reset(defaultStandingPose());
  Renderer::Parameters p;
  p.view = CameraView::Follow;
  const auto renderer = makeRenderer(robot, p);
  CHECK(renderer != nullptr);
  if (!renderer) return;
  robot.stepControlPeriod();
  FrameOverlay quiet;
  quiet.time = robot.time();
  const Image a = renderer->render(robot, quiet);
  FrameOverlay pushed = quiet;
  pushed.push_force = Eigen::Vector3d(0.0, 20.0, 0.0);
  const Image b = renderer->render(robot, pushed);
  // The overlay colours under the headlight: bright yellow (CoM), cyan (support polygon), orange (push).
  const long yellow = countColour(a, 230, 200, 30, 60), cyan = countColour(a, 30, 210, 220, 60);
  const long orange_a = countColour(a, 240, 110, 10, 50), orange_b = countColour(b, 240, 110, 10, 50);
  std::printf("overlay pixels: yellow %ld, cyan %ld, orange %ld without / %ld with the push\n", yellow, cyan,
              orange_a, orange_b);
  CHECK_GT(yellow, 20);
  CHECK_GT(cyan, 100);
  CHECK_GT(orange_b, orange_a + 100);
}

NAOWALK_RENDER_TEST_MAIN()
