// naowalk::sim::RunRecorder (naowalk/sim/run_recorder.hpp): when to render, the video pipe, the frame sheet.
#include "naowalk/sim/run_recorder.hpp"

#include "naowalk/sim/sim_robot.hpp"

#include "ffmpeg_pipe.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace naowalk::sim {

namespace {

constexpr double kEps = 1e-9;
constexpr double kFirstCandidateInterval = 0.1;  // s between even-sheet candidates, doubled when thinned
constexpr std::size_t kMaxCandidates = 128;      // 128 half-size 640×480 tiles ≈ 30 MB
constexpr double kRecoveryWindow = 2.0;          // s after a push start in which exchanges are recovery steps

double nowMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Tile {
  double time = 0.0;
  Image image;  // half size
};

}  // namespace

struct RunRecorder::Impl {
  RecordOptions opt;
  bool disabled = false;  // rendering unavailable: report once, then observe nothing
  std::unique_ptr<Renderer> renderer;
  FfmpegPipe video;
  bool video_wanted = false, video_failed = false;
  int video_frames = 0;
  Image frame;
  RecordSummary summary;
  double render_ms = 0.0, encode_ms = 0.0;
  // sheet
  std::vector<Tile> candidates;
  double candidate_interval = kFirstCandidateInterval;
  double next_candidate = 0.0;
  std::vector<Tile> events;  // events mode
  bool push_was_acting = false, fall_seen = false;
  double last_push_start = -1.0;
  int recovery_steps = 0;

  void render(const CycleObservation& o, const std::string& note) {
    FrameOverlay ov;
    ov.time = o.row->time;
    ov.push_force = o.push_force;
    ov.push_height = o.push_height;
    ov.note = opt.note;
    if (!note.empty()) ov.note += (ov.note.empty() ? "" : "  ") + note;
    const double t0 = nowMs();
    renderer->render(*o.robot, ov, frame);
    render_ms += nowMs() - t0;
    ++summary.rendered_frames;
  }

  void keepCandidate(double t) {
    candidates.push_back(Tile{t, halve(frame)});
    if (candidates.size() >= kMaxCandidates) {  // thin by two: keep the even-indexed ones, double the spacing
      std::vector<Tile> kept;
      for (std::size_t i = 0; i < candidates.size(); i += 2) kept.push_back(std::move(candidates[i]));
      candidates = std::move(kept);
      candidate_interval *= 2.0;
      next_candidate = candidates.back().time + candidate_interval;
    } else {
      next_candidate += candidate_interval;  // from the schedule, not from t: no drift with T ∤ 0.1 s
    }
  }

  std::vector<Tile> chooseEven(std::size_t n) const {
    std::vector<Tile> out;
    if (candidates.empty()) return out;
    n = std::min(n, candidates.size());
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = n == 1 ? 0 : (i * (candidates.size() - 1) + (n - 1) / 2) / (n - 1);
      out.push_back(candidates[k]);
    }
    return out;
  }

  std::vector<Tile> chooseEvents(std::size_t n) const {
    std::vector<Tile> out(events.begin(), events.begin() + static_cast<std::ptrdiff_t>(std::min(n, events.size())));
    // Fill with the candidates farthest (in time) from those chosen.
    std::vector<bool> used(candidates.size(), false);
    while (out.size() < n) {
      double best = -1.0;
      std::size_t pick = candidates.size();
      for (std::size_t i = 0; i < candidates.size(); ++i) {
        if (used[i]) continue;
        double d = std::numeric_limits<double>::infinity();
        for (const Tile& t : out) d = std::min(d, std::fabs(t.time - candidates[i].time));
        if (d > best + kEps) {
          best = d;
          pick = i;
        }
      }
      if (pick == candidates.size() || best < 0.05) break;
      used[pick] = true;
      out.push_back(candidates[pick]);
    }
    std::sort(out.begin(), out.end(), [](const Tile& a, const Tile& b) { return a.time < b.time; });
    return out;
  }
};

RunRecorder::RunRecorder(const RecordOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& r = *impl_;
  r.opt = options;
  if (!(r.opt.fps > 0.0 && r.opt.fps <= 240.0)) throw std::invalid_argument("RunRecorder: fps must be in (0, 240]");
  if (r.opt.sheet_frames < 0 || r.opt.sheet_frames > 64)
    throw std::invalid_argument("RunRecorder: sheet frames must be in [0, 64]");
  if (r.opt.sheet_frames > 0 && r.opt.sheet_path.empty())
    throw std::invalid_argument("RunRecorder: a frame sheet needs a path");
  r.video_wanted = !r.opt.video_path.empty();
  if (active() && FfmpegPipe::find().empty()) {
    r.summary.messages.push_back("no video or frame sheet: ffmpeg not found on PATH (install the Debian package "
                                 "ffmpeg, tools/install-deps.sh); the run itself is unaffected");
    r.disabled = true;
  }
}

RunRecorder::~RunRecorder() = default;

bool RunRecorder::active() const noexcept { return impl_->video_wanted || impl_->opt.sheet_frames > 0; }

std::function<void(const CycleObservation&)> RunRecorder::observer() {
  return [this](const CycleObservation& o) { observe(o); };
}

void RunRecorder::observe(const CycleObservation& o) {
  Impl& r = *impl_;
  if (r.disabled || !active() || !o.robot || !o.row) return;
  if (!r.renderer) {
    try {
      Renderer::Parameters p;
      p.view = r.opt.camera;
      r.renderer = std::make_unique<Renderer>(*o.robot, p);
      r.summary.renderer = r.renderer->description();
    } catch (const std::exception& e) {
      r.summary.messages.push_back(std::string("no video or frame sheet: ") + e.what() +
                                   "; the run itself is unaffected");
      r.disabled = true;
      return;
    }
    if (r.video_wanted) {
      std::string why;
      if (!r.video.open(r.renderer->width(), r.renderer->height(), r.opt.fps,
                        {"-c:v", "libx264", "-preset", "veryfast", "-crf", "23", "-pix_fmt", "yuv420p",
                         "-movflags", "+faststart", r.opt.video_path},
                        why)) {
        r.summary.messages.push_back("no video: " + why);
        r.video_failed = true;
      }
    }
  }
  const double t = o.row->time;
  const bool video_due = r.video.isOpen() && !r.video_failed && t + kEps >= r.video_frames / r.opt.fps;
  const bool sheet = r.opt.sheet_frames > 0;
  const bool candidate_due = sheet && t + kEps >= r.next_candidate;

  // Events (sheet_events): rendered separately, with their name in the frame.
  if (sheet && r.opt.sheet_events) {
    const bool acting = o.push_force.squaredNorm() > 0.0;
    std::string event;
    if (acting && !r.push_was_acting) {
      event = "push start";
      r.last_push_start = t;
      r.recovery_steps = 0;
    } else if (o.row->exchange && r.last_push_start >= 0.0 && t - r.last_push_start <= kRecoveryWindow) {
      event = "recovery step " + std::to_string(++r.recovery_steps);
    } else if (o.row->fallen && !r.fall_seen) {
      event = "fall";
    } else if (r.events.empty() && r.summary.rendered_frames == 0) {
      event = "start";
    }
    r.push_was_acting = acting;
    if (o.row->fallen) r.fall_seen = true;
    if (!event.empty()) {
      r.render(o, event);
      r.events.push_back(Tile{t, halve(r.frame)});
    }
  }
  if (!video_due && !candidate_due) return;
  r.render(o, "");
  if (video_due) {
    const double t0 = nowMs();
    if (!r.video.write(r.frame.rgb.data(), r.frame.rgb.size())) r.video_failed = true;
    r.encode_ms += nowMs() - t0;
    ++r.video_frames;
    // Catch up if the control period is longer than a video frame (keeps n/fps aligned with time).
    while (r.video_frames / r.opt.fps <= t + kEps) ++r.video_frames;
  }
  if (candidate_due) r.keepCandidate(t);
}

RecordSummary RunRecorder::finish() {
  Impl& r = *impl_;
  RecordSummary& s = r.summary;
  if (r.video.isOpen()) {
    std::string why;
    const bool ok = r.video.close(why) && !r.video_failed;
    if (ok) {
      s.video_written = true;
      s.video_frames = r.video_frames;
      char line[256];
      std::snprintf(line, sizeof(line), "video:   %s (%d frames, %.0f fps of simulated time)",
                    r.opt.video_path.c_str(), r.video_frames, r.opt.fps);
      s.messages.push_back(line);
    } else {
      s.messages.push_back("no video: " + (why.empty() ? std::string("ffmpeg stopped reading frames") : why));
    }
  }
  if (r.opt.sheet_frames > 0 && !r.disabled) {
    const std::size_t n = static_cast<std::size_t>(r.opt.sheet_frames);
    const std::vector<Tile> chosen = r.opt.sheet_events ? r.chooseEvents(n) : r.chooseEven(n);
    std::vector<Image> tiles;
    for (const Tile& t : chosen) tiles.push_back(t.image);
    if (tiles.empty()) {
      s.messages.push_back("no frame sheet: no frame was rendered");
    } else {
      const Image sheet = composeSheet(tiles);
      std::string why;
      if (writePngWithFfmpeg(r.opt.sheet_path, sheet.width, sheet.height, sheet.rgb, true, why)) {
        s.sheet_written = true;
        s.messages.push_back("frames:  " + r.opt.sheet_path + " (" + std::to_string(tiles.size()) + " frames)");
      } else {
        s.messages.push_back("no frame sheet: " + why);
      }
    }
  }
  if (s.rendered_frames > 0) {
    s.render_ms_per_frame = r.render_ms / s.rendered_frames;
    if (r.video_frames > 0) s.encode_ms_per_frame = r.encode_ms / r.video_frames;
    char line[256];
    std::snprintf(line, sizeof(line), "render:  %d frames %dx%d, %.1f ms per frame (%s), %.1f ms per frame to ffmpeg",
                  s.rendered_frames, r.renderer->width(), r.renderer->height(), s.render_ms_per_frame,
                  s.renderer.c_str(), s.encode_ms_per_frame);
    s.messages.push_back(line);
  }
  r.renderer.reset();
  return s;
}

Image RunRecorder::halve(const Image& full) {
  Image h;
  h.width = full.width / 2;
  h.height = full.height / 2;
  h.rgb.resize(static_cast<std::size_t>(h.width) * static_cast<std::size_t>(h.height) * 3);
  for (int y = 0; y < h.height; ++y)
    for (int x = 0; x < h.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const int sum = full.pixel(2 * x, 2 * y)[c] + full.pixel(2 * x + 1, 2 * y)[c] +
                        full.pixel(2 * x, 2 * y + 1)[c] + full.pixel(2 * x + 1, 2 * y + 1)[c];
        h.rgb[3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(h.width) + static_cast<std::size_t>(x)) +
              static_cast<std::size_t>(c)] = static_cast<std::uint8_t>((sum + 2) / 4);
      }
  return h;
}

Image RunRecorder::composeSheet(const std::vector<Image>& tiles) {
  Image s;
  if (tiles.empty()) return s;
  const int n = static_cast<int>(tiles.size());
  const int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(1.5 * n))));
  const int used_cols = std::min(cols, n);
  const int rows = (n + used_cols - 1) / used_cols;
  const int tw = tiles.front().width, th = tiles.front().height, gap = 4;
  // Even sizes: ffmpeg's PNG path does not care, but the sheet can then also be fed to yuv420p encoders.
  s.width = (used_cols * (tw + gap) + gap + 1) / 2 * 2;
  s.height = (rows * (th + gap) + gap + 1) / 2 * 2;
  s.rgb.assign(static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height) * 3, 24);
  for (int i = 0; i < n; ++i) {
    const Image& t = tiles[static_cast<std::size_t>(i)];
    const int x0 = gap + (i % used_cols) * (tw + gap), y0 = gap + (i / used_cols) * (th + gap);
    for (int y = 0; y < std::min(th, t.height); ++y)
      std::copy(t.pixel(0, y), t.pixel(0, y) + 3 * std::min(tw, t.width),
                s.rgb.begin() + 3 * (static_cast<std::ptrdiff_t>(y0 + y) * s.width + x0));
  }
  return s;
}

}  // namespace naowalk::sim
