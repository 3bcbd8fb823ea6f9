// naowalk::sim::Renderer (naowalk/sim/render.hpp): scene, camera and overlays.
#include "naowalk/sim/render.hpp"

#include "naowalk/sim/sim_robot.hpp"

#include "headless_gl.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace naowalk::sim {

const char* cameraViewName(CameraView v) noexcept {
  switch (v) {
    case CameraView::Follow: return "follow";
    case CameraView::Side: return "side";
    case CameraView::Front: return "front";
  }
  return "?";
}

bool parseCameraView(const std::string& name, CameraView& out) noexcept {
  if (name == "follow") out = CameraView::Follow;
  else if (name == "side") out = CameraView::Side;
  else if (name == "front") out = CameraView::Front;
  else return false;
  return true;
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.81;
constexpr int kMaxGeoms = 1000;
constexpr double kMarkerZ = 0.0165;  // m: sole box height (2 × 0.0075, nao.xml) + 1.5 mm  // the model has ~60 geoms; overlays add < 40

// Overlay colours (RGBA), chosen apart from the grey robot and the blue-grey floor.
constexpr float kComColour[4] = {1.0f, 0.85f, 0.1f, 1.0f};
constexpr float kCaptureColour[4] = {0.95f, 0.15f, 0.15f, 1.0f};
constexpr float kSupportColour[4] = {0.1f, 0.9f, 0.95f, 1.0f};
constexpr float kPushColour[4] = {1.0f, 0.45f, 0.0f, 1.0f};

/// Append a decoration geom; nullptr when the scene is full (the overlay is then dropped, not the frame).
mjvGeom* addGeom(mjvScene& s, int type, const float rgba[4]) {
  if (s.ngeom >= s.maxgeom) return nullptr;
  mjvGeom* g = s.geoms + s.ngeom++;
  mjv_initGeom(g, type, nullptr, nullptr, nullptr, rgba);
  g->category = mjCAT_DECOR;
  return g;
}

void disc(mjvScene& s, const Eigen::Vector2d& xy, double radius, double z, const float rgba[4]) {
  if (mjvGeom* g = addGeom(s, mjGEOM_CYLINDER, rgba)) {
    const mjtNum size[3] = {radius, radius, 0.0015};
    const mjtNum pos[3] = {xy.x(), xy.y(), z};
    mjv_initGeom(g, mjGEOM_CYLINDER, size, pos, nullptr, rgba);
    g->category = mjCAT_DECOR;
  }
}

void connector(mjvScene& s, int type, double width, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
               const float rgba[4]) {
  if ((b - a).norm() < 1e-6) return;
  if (mjvGeom* g = addGeom(s, type, rgba)) mjv_makeConnector(g, type, width, a.x(), a.y(), a.z(), b.x(), b.y(), b.z());
}

/// Convex hull (Andrew's monotone chain) of up to 8 points, counter-clockwise.
std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

}  // namespace

struct Renderer::Impl {
  Parameters params;
  std::unique_ptr<HeadlessGl> gl;
  const mjModel* model = nullptr;
  mjData* copy = nullptr;  // the frame's state: a copy, so visualisation never touches the simulation's data
  mjvScene scene;
  mjvCamera camera;
  mjvOption option;
  mjrContext context;
  bool context_made = false, scene_made = false;
  std::array<int, 2> sole_geom{{-1, -1}};
  // camera low-pass state
  bool camera_started = false;
  Eigen::Vector2d target = Eigen::Vector2d::Zero();
  double heading = 0.0, last_time = 0.0;
  std::vector<std::uint8_t> bottom_up;

  ~Impl() {
    if (gl) gl->makeCurrent();
    if (context_made) mjr_freeContext(&context);
    if (scene_made) mjv_freeScene(&scene);
    if (copy) mj_deleteData(copy);
  }

  void updateCamera(const GroundTruth& g, double time) {
    const Eigen::Vector2d mid = 0.5 * (g.sole[0].translation() + g.sole[1].translation()).head<2>();
    const Eigen::Matrix3d R = g.torso.linear();
    const double yaw = std::atan2(R(1, 0), R(0, 0));
    if (!camera_started) {
      camera_started = true;
      target = mid;
      heading = yaw;
    } else {
      const double a = 1.0 - std::exp(-std::max(0.0, time - last_time) / params.camera_smoothing);
      target += a * (mid - target);
      heading += a * wrapAngle(yaw - heading);
    }
    last_time = time;
    double azimuth = 0.0;  // MuJoCo's free camera looks along (cos az, sin az): camera = target − d·that
    switch (params.view) {
      case CameraView::Side: azimuth = heading + 0.5 * kPi; break;    // from the robot's right
      case CameraView::Front: azimuth = heading + kPi; break;         // facing it
      case CameraView::Follow: azimuth = heading + 0.8 * kPi; break;  // front-right
    }
    camera.type = mjCAMERA_FREE;
    camera.lookat[0] = target.x();
    camera.lookat[1] = target.y();
    camera.lookat[2] = params.target_height;
    camera.distance = params.distance;
    camera.azimuth = azimuth * 180.0 / kPi;
    camera.elevation = params.elevation;
  }

  void addOverlays(const GroundTruth& g, const FrameOverlay& o) {
    // CoM and capture point, projected onto the floor (ground truth).
    const Eigen::Vector3d com = g.com;
    const double z = std::max(com.z(), 1e-3);
    const Eigen::Vector2d cp = com.head<2>() + g.com_velocity.head<2>() * std::sqrt(z / kGravity);
    // The discs lie just above the sole tops (kMarkerZ), not on the floor: over a support foot a floor disc
    // would be hidden inside the sole box.
    disc(scene, com.head<2>(), 0.018, kMarkerZ, kComColour);
    connector(scene, mjGEOM_CAPSULE, 0.002, Eigen::Vector3d(com.x(), com.y(), kMarkerZ), com, kComColour);
    disc(scene, cp, 0.015, kMarkerZ + 0.0005, kCaptureColour);
    connector(scene, mjGEOM_CAPSULE, 0.003, Eigen::Vector3d(com.x(), com.y(), kMarkerZ),
              Eigen::Vector3d(cp.x(), cp.y(), kMarkerZ), kCaptureColour);

    // Support polygon: bottom corners (within 5 mm of the floor) of the soles in contact.
    std::vector<Eigen::Vector2d> corners;
    for (int f = 0; f < 2; ++f) {
      if (!g.foot_contact[f] || sole_geom[f] < 0) continue;
      const mjtNum* size = model->geom_size + 3 * sole_geom[f];
      const Eigen::Map<const Eigen::Vector3d> pos(copy->geom_xpos + 3 * sole_geom[f]);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(copy->geom_xmat + 9 * sole_geom[f]);
      std::vector<Eigen::Vector3d> box;
      for (int sx = -1; sx <= 1; sx += 2)
        for (int sy = -1; sy <= 1; sy += 2)
          for (int sz = -1; sz <= 1; sz += 2) box.push_back(pos + R * Eigen::Vector3d(sx * size[0], sy * size[1], sz * size[2]));
      std::sort(box.begin(), box.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.z() < b.z(); });
      bool any = false;
      for (const Eigen::Vector3d& c : box)
        if (c.z() < 0.005) {
          corners.push_back(c.head<2>());
          any = true;
        }
      if (!any)  // in contact by force but lifted by penetration tolerance: its four lowest corners
        for (int i = 0; i < 4; ++i) corners.push_back(box[static_cast<std::size_t>(i)].head<2>());
    }
    const std::vector<Eigen::Vector2d> hull = convexHull(corners);
    // Closed outline; two points (standing on one sole edge) are a single segment.
    const std::size_t edges = hull.size() >= 3 ? hull.size() : (hull.size() == 2 ? 1 : 0);
    for (std::size_t i = 0; i < edges; ++i) {
      const Eigen::Vector2d& a = hull[i];
      const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
      connector(scene, mjGEOM_CAPSULE, 0.003, Eigen::Vector3d(a.x(), a.y(), 0.002), Eigen::Vector3d(b.x(), b.y(), 0.002),
                kSupportColour);
    }

    // The push: an arrow ending at its point of application, 0.01 m per N within [0.2, 0.35] m (it ends
    // inside the torso between the arms, so a short one would not show; a long one would leave the frame —
    // the text gives the force).
    const double f = o.push_force.norm();
    if (f > 1e-9) {
      const Eigen::Vector3d point = g.torso * Eigen::Vector3d(0.0, 0.0, o.push_height);
      const double length = std::clamp(0.01 * f, 0.2, 0.35);
      connector(scene, mjGEOM_ARROW, 0.015, point - length * o.push_force / f, point, kPushColour);
    }
  }

  std::string text(const GroundTruth& g, const FrameOverlay& o, std::string& values) const {
    char buf[96];
    std::string labels = "t";
    std::snprintf(buf, sizeof(buf), "%.2f s", o.time);
    values = buf;
    const double f = o.push_force.norm();
    if (f > 1e-9) {
      std::snprintf(buf, sizeof(buf), "%.1f N", f);
      labels += "\npush";
      values += std::string("\n") + buf;
    }
    if (g.fallen) {
      labels += "\n";
      values += "\nfallen";
    }
    if (!o.note.empty()) {
      labels += "\n";
      values += "\n" + o.note;
    }
    return labels;
  }
};

Renderer::Renderer(const SimRobot& robot, const Parameters& p) : impl_(std::make_unique<Impl>()) {
  Impl& r = *impl_;
  r.params = p;
  std::string why;
  r.gl = HeadlessGl::create(why);
  if (!r.gl) throw std::runtime_error("rendering unavailable: " + why);
  r.model = robot.model();
  r.copy = mj_makeData(r.model);
  if (!r.copy) throw std::runtime_error("rendering: mj_makeData failed");
  mjv_defaultScene(&r.scene);
  mjv_defaultCamera(&r.camera);
  mjv_defaultOption(&r.option);
  mjr_defaultContext(&r.context);
  mjv_makeScene(r.model, &r.scene, kMaxGeoms);
  r.scene_made = true;
  mjr_makeContext(r.model, &r.context, mjFONTSCALE_100);  // 150 hides too much of 640×480
  r.context_made = true;
  if (!r.context.offFBO) throw std::runtime_error("rendering unavailable: MuJoCo could not create its offscreen buffer");
  mjr_setBuffer(mjFB_OFFSCREEN, &r.context);
  if (r.context.currentBuffer != mjFB_OFFSCREEN)
    throw std::runtime_error("rendering unavailable: the offscreen buffer is not supported by this OpenGL");
  r.sole_geom = {mj_name2id(r.model, mjOBJ_GEOM, "l_sole_box"), mj_name2id(r.model, mjOBJ_GEOM, "r_sole_box")};
}

Renderer::~Renderer() = default;

int Renderer::width() const noexcept { return impl_->context.offWidth; }
int Renderer::height() const noexcept { return impl_->context.offHeight; }
const std::string& Renderer::description() const noexcept { return impl_->gl->description(); }

Image Renderer::render(const SimRobot& robot, const FrameOverlay& overlay) {
  Image out;
  render(robot, overlay, out);
  return out;
}

void Renderer::render(const SimRobot& robot, const FrameOverlay& overlay, Image& out) {
  Impl& r = *impl_;
  r.gl->makeCurrent();
  mj_copyData(r.copy, r.model, robot.data());
  const GroundTruth g = robot.truth();
  r.updateCamera(g, overlay.time);
  mjv_updateScene(r.model, r.copy, &r.option, nullptr, &r.camera, mjCAT_ALL, &r.scene);
  if (r.params.overlays) r.addOverlays(g, overlay);
  const int w = r.context.offWidth, h = r.context.offHeight;
  const mjrRect viewport = {0, 0, w, h};
  mjr_render(viewport, &r.scene, &r.context);
  if (r.params.overlays) {
    std::string values;
    const std::string labels = r.text(g, overlay, values);
    mjr_overlay(mjFONT_SHADOW, mjGRID_TOPLEFT, viewport, labels.c_str(), values.c_str(), &r.context);
    mjr_overlay(mjFONT_SHADOW, mjGRID_BOTTOMLEFT, viewport,
                "CoM yellow, capture point red, support polygon cyan, push orange", nullptr, &r.context);
  }
  r.bottom_up.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  mjr_readPixels(r.bottom_up.data(), nullptr, viewport, &r.context);
  out.width = w;
  out.height = h;
  out.rgb.resize(r.bottom_up.size());
  const std::size_t row = static_cast<std::size_t>(w) * 3;
  for (int y = 0; y < h; ++y)  // OpenGL's first row is the bottom one
    std::memcpy(out.rgb.data() + static_cast<std::size_t>(y) * row,
                r.bottom_up.data() + static_cast<std::size_t>(h - 1 - y) * row, row);
}

}  // namespace naowalk::sim
