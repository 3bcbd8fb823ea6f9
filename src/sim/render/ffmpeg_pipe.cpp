#include "ffmpeg_pipe.hpp"

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace naowalk::sim {

std::string FfmpegPipe::find() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/ffmpeg";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

FfmpegPipe::~FfmpegPipe() {
  std::string ignored;
  close(ignored);
}

bool FfmpegPipe::open(int width, int height, double fps, const std::vector<std::string>& output_args,
                      std::string& why) {
  const std::string exe = find();
  if (exe.empty()) {
    why = "ffmpeg not found on PATH (install the Debian package ffmpeg)";
    return false;
  }
  std::vector<std::string> args = {exe, "-hide_banner", "-loglevel", "error", "-nostats", "-y",
                                   "-f", "rawvideo", "-pix_fmt", "rgb24",
                                   "-s", std::to_string(width) + "x" + std::to_string(height),
                                   "-r", std::to_string(fps), "-i", "-"};
  args.insert(args.end(), output_args.begin(), output_args.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  int p[2];
  if (::pipe2(p, O_CLOEXEC) != 0) {
    why = std::string("pipe: ") + std::strerror(errno);
    return false;
  }
  ::signal(SIGPIPE, SIG_IGN);  // see the header: a dead encoder is an error return, not a signal
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, p[0], 0);    // the read end becomes ffmpeg's stdin
  posix_spawn_file_actions_addclosefrom_np(&fa, 3);  // nothing else of ours (sockets!) leaks into the child
  const int rc = posix_spawn(&pid_, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(p[0]);
  if (rc != 0) {
    ::close(p[1]);
    pid_ = -1;
    why = "cannot start " + exe + ": " + std::strerror(rc);
    return false;
  }
  fd_ = p[1];
  broken_ = false;
  return true;
}

bool FfmpegPipe::write(const std::uint8_t* rgb, std::size_t bytes) {
  if (fd_ < 0 || broken_) return false;
  std::size_t done = 0;
  while (done < bytes) {
    const ssize_t n = ::write(fd_, rgb + done, bytes - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      broken_ = true;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

bool FfmpegPipe::close(std::string& why) {
  if (fd_ < 0) return true;
  ::close(fd_);
  fd_ = -1;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    why = "ffmpeg failed (exit status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
          "; its message is above)";
    return false;
  }
  if (broken_) {
    why = "ffmpeg stopped reading frames";
    return false;
  }
  return true;
}

bool writePngWithFfmpeg(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb,
                        bool palette, std::string& why) {
  FfmpegPipe pipe;
  std::vector<std::string> out = {"-frames:v", "1"};
  if (palette) {
    out.insert(out.end(), {"-vf", "split[a][b];[a]palettegen=max_colors=256:reserve_transparent=0[p];"
                                  "[b][p]paletteuse=dither=bayer:bayer_scale=3"});
  }
  out.insert(out.end(), {"-f", "image2", "-c:v", "png", "-compression_level", "9", path});
  if (!pipe.open(width, height, 1.0, out, why)) return false;
  const bool ok = pipe.write(rgb.data(), rgb.size());
  if (!pipe.close(why)) return false;
  if (!ok) why = "ffmpeg stopped reading the image";
  return ok;
}

}  // namespace naowalk::sim
