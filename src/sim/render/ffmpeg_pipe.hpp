// naowalk::sim::FfmpegPipe — raw RGB frames into Debian's ffmpeg (issue 16): the encoder runs as a child
// process reading `-f rawvideo -pix_fmt rgb24 -s WxH -r FPS -i -` from a pipe, so no codec library is linked.
//
// The child is started with posix_spawn and every descriptor but the pipe closed: a forked copy of the device
// socket would keep a connection the simulation closes (a `close` fault) open, and rendering must never change
// what the simulated robot's module sees. SIGPIPE is ignored from the first open() on (process-wide): an encoder
// that dies fails the video, it does not kill the simulation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <sys/types.h>

namespace naowalk::sim {

class FfmpegPipe {
 public:
  /// The ffmpeg executable on PATH, or "" when there is none.
  static std::string find();

  FfmpegPipe() = default;
  ~FfmpegPipe();
  FfmpegPipe(const FfmpegPipe&) = delete;
  FfmpegPipe& operator=(const FfmpegPipe&) = delete;

  /// Start `ffmpeg <input for WxH rgb24 at fps> <output_args...>`; false with `why` on failure.
  bool open(int width, int height, double fps, const std::vector<std::string>& output_args, std::string& why);
  /// One frame of width·height·3 bytes; false once the encoder has gone.
  bool write(const std::uint8_t* rgb, std::size_t bytes);
  /// Close the pipe and wait for the encoder; false with `why` if it failed.
  bool close(std::string& why);
  bool isOpen() const noexcept { return fd_ >= 0; }

 private:
  int fd_ = -1;
  pid_t pid_ = -1;
  bool broken_ = false;
};

/// Write `image` (RGB, top row first) as a PNG through ffmpeg. palette: 8-bit palette PNG (ffmpeg's palettegen
/// + paletteuse), a fraction of the true-colour size for the small frame sheets committed to the repository.
bool writePngWithFfmpeg(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb,
                        bool palette, std::string& why);

}  // namespace naowalk::sim
