// naowalk::sim::RunRecorder — a video and a frame sheet of one scenario run (issue 16).
//
// Plug `observer()` into RunOptions::observer; after runScenario call finish(). The recorder only reads what
// the runner shows it (CycleObservation), so a run with it gives the same trace and metrics as one without
// (test/render/test_render_determinism.cpp).
//
// Video: a frame at every cycle whose scenario time reaches the next n/fps (n = 0, 1, ...), so the video runs
// at `fps` frames per second of simulated time; with a 10 ms control period the shown state is at most one
// period (10 ms) early. Frames go through ffmpeg (libx264, yuv420p, CRF 23) as they are rendered.
//
// Frame sheet (`sheet_frames` = N > 0): a PNG grid of N frames at half size, each with its time overlay.
//   even:   N frames evenly spaced over the run (candidates every 0.1 s of simulated time, thinned by two
//           whenever 128 are kept, so memory is bounded however long the run);
//   events: the push start, each support exchange within 2 s after a push (the recovery steps), the fall, and
//           the first frame; remaining places are filled with the candidates farthest from those chosen,
//           and if there are more events than places the first ones are kept (fall and push first).
//
// Missing pieces are reported, never fatal: no GL (or a build without EGL) → one message and no video or sheet;
// no ffmpeg → the same. The run itself always completes.
//
// RecordOptions:
// | name          | unit | default | meaning                                                    |
// |---------------|------|---------|------------------------------------------------------------|
// | video_path    |      | ""      | .mp4 to write; empty: no video                             |
// | fps           | 1/s  | 30      | video frames per second of simulated time                  |
// | sheet_frames  |      | 0       | frames in the sheet; 0: no sheet                           |
// | sheet_path    |      | ""      | PNG of the sheet                                           |
// | sheet_events  | bool | false   | choose the sheet's frames at the events (see above)        |
// | camera        |      | Follow  | Renderer::Parameters::view                                 |
// | note          |      | ""      | a text line in every frame (e.g. scenario and balance)     |
#pragma once

#include "naowalk/sim/render.hpp"
#include "naowalk/sim/scenario.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace naowalk::sim {

struct RecordOptions {
  std::string video_path;
  double fps = 30.0;
  int sheet_frames = 0;
  std::string sheet_path;
  bool sheet_events = false;
  CameraView camera = CameraView::Follow;
  std::string note;
};

struct RecordSummary {
  bool video_written = false;
  bool sheet_written = false;
  int video_frames = 0;
  int rendered_frames = 0;         ///< every render, video and sheet
  double render_ms_per_frame = 0;  ///< mean wall-clock ms of Renderer::render (scene, draw, read-back)
  double encode_ms_per_frame = 0;  ///< mean ms of handing a video frame to ffmpeg (pipe write)
  std::string renderer;            ///< e.g. "EGL 1.5 (Mesa Project)", empty if none was made
  std::vector<std::string> messages;  ///< what was written, or why not
};

class RunRecorder {
 public:
  explicit RunRecorder(const RecordOptions& options);
  ~RunRecorder();
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  /// Whether anything was asked for (a video or a sheet).
  bool active() const noexcept;
  /// The observer for RunOptions::observer (refers to this recorder).
  std::function<void(const CycleObservation&)> observer();
  /// One cycle (what observer() calls).
  void observe(const CycleObservation& o);
  /// Close the video, write the sheet. Call once, after the run.
  RecordSummary finish();

  /// The frame-sheet layout: `n` tiles of w×h in columns × rows, with a 4-pixel dark gap (public for tests).
  static Image composeSheet(const std::vector<Image>& tiles);
  /// Half-size copy (2×2 box filter).
  static Image halve(const Image& full);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace naowalk::sim
