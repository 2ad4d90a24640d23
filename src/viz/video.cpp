// SPDX-License-Identifier: GPL-3.0-or-later
#include "viz/video.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "hormodular/error.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular {

bool commandAvailable(const std::string& command) {
  return std::system(("command -v " + command + " > /dev/null 2>&1").c_str()) == 0;
}

namespace {
std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}  // namespace

namespace {
bool isFrameFile(const std::string& name) {
  return name.size() == 15 && name.starts_with("frame-") && name.ends_with(".png") &&
         std::all_of(name.begin() + 6, name.begin() + 11, [](unsigned char c) { return std::isdigit(c); });
}
constexpr const char* kFramesMarker = ".hormodular-frames";
}  // namespace

// Runs ffmpeg on raw RGB frames from stdin. A dead encoder (a full disk, a bad path) is an Error
// naming the output, never a SIGPIPE.
class FfmpegEncoder {
 public:
  FfmpegEncoder(const std::string& arguments, const std::string& output) : output_(output) {
    if (!commandAvailable("ffmpeg")) throw Error("ffmpeg is not installed (apt-get install ffmpeg)");
    pipe_ = ::popen(("exec ffmpeg -y -loglevel error -f rawvideo -pixel_format rgb24 " + arguments).c_str(), "w");
    if (!pipe_) throw Error({output_, 0}, "cannot start ffmpeg");
  }
  ~FfmpegEncoder() {
    if (pipe_) ::pclose(pipe_);
  }
  FfmpegEncoder(const FfmpegEncoder&) = delete;
  FfmpegEncoder& operator=(const FfmpegEncoder&) = delete;

  void write(const std::vector<std::uint8_t>& bytes) {
    // The CLI ignores SIGPIPE; a library user who does not gets EPIPE here all the same.
    sigset_t pipeSignal, previous;
    sigemptyset(&pipeSignal);
    sigaddset(&pipeSignal, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipeSignal, &previous);
    const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), pipe_) == bytes.size() && std::fflush(pipe_) == 0;
    timespec none{0, 0};
    while (sigtimedwait(&pipeSignal, nullptr, &none) > 0) {
    }
    pthread_sigmask(SIG_SETMASK, &previous, nullptr);
    if (!ok) throw Error({output_, 0}, "ffmpeg stopped taking frames (see its message above)");
  }
  void finish() {
    const int status = ::pclose(pipe_);
    pipe_ = nullptr;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw Error({output_, 0}, "ffmpeg failed to write it (see its message above)");
  }

 private:
  std::string output_;
  FILE* pipe_ = nullptr;
};

std::string checkVideoOutput(const std::string& output, int width, int height, const std::string& sizeOption) {
  namespace fs = std::filesystem;
  if (output == "-")
    throw Error(
        {output, 0},
        "a video or its frames cannot go to standard output; give FILE.mp4, FILE.gif or a folder for PNG frames");
  fs::path out = fs::path(output).lexically_normal();
  if (out.filename().empty()) out = out.parent_path();
  const std::string ext = out.extension().string();
  if (!ext.empty() && ext != ".mp4" && ext != ".gif")
    throw Error({output, 0}, "a video must end in .mp4 or .gif, or be a folder for PNG frames");
  if (ext == ".mp4" && (width % 2 != 0 || height % 2 != 0))
    throw Error(sizeOption + " " + std::to_string(width) + "x" + std::to_string(height) +
                ": an .mp4 (H.264) needs an even width and height, e.g. " + std::to_string(width + width % 2) + "x" +
                std::to_string(height + height % 2));
  return ext;
}

void checkStripOutput(const std::string& output) {
  if (output == "-") throw Error({output, 0}, "a strip cannot go to standard output; give FILE.png or FILE.jpg");
  const std::string ext = std::filesystem::path(output).extension().string();
  if (ext != ".png" && ext != ".jpg" && ext != ".jpeg")
    throw Error({output, 0}, (ext.empty() ? std::string("has no extension") : "ends in " + ext + ",") +
                                 " but a strip is an image: end it in .png, .jpg or .jpeg");
}

void checkVideoFps(double fps) {
  if (!(fps >= kMinVideoFps && fps <= kMaxVideoFps))
    throw Error("--fps " + formatNumber(fps) + " is out of range: a video takes [" + formatNumber(kMinVideoFps) + ", " +
                formatNumber(kMaxVideoFps) + "] frames per second");
}

VideoWriter::VideoWriter(const std::string& output, int width, int height, double fps)
    : output_(output), width_(width), height_(height) {
  checkVideoFps(fps);
  const std::string ext = checkVideoOutput(output, width, height);
  std::string target;
  std::string filters;  // frames arrive top row first: no vflip needed
  if (ext.empty()) {
    folder_.emplace(output, kFramesMarker, isFrameFile);
    target = quote((folder_->temporaryPath() / "frame-%05d.png").string());
  } else {
    file_.emplace(output);
    if (ext == ".gif") {
      filters = "-vf 'split[a][b];[a]palettegen[p];[b][p]paletteuse'";
      target = "-f gif " + quote(file_->temporaryPath().string());
    } else {
      filters = "-pix_fmt yuv420p -c:v libx264 -preset veryfast -crf 23";
      target = "-f mp4 " + quote(file_->temporaryPath().string());
    }
  }
  encoder_ = std::make_unique<FfmpegEncoder>("-video_size " + std::to_string(width) + "x" + std::to_string(height) +
                                                 " -framerate " + formatNumber(fps) + " -i - " + filters + " " + target,
                                             output);
}

void VideoWriter::add(const Image& frame) {
  if (!encoder_) throw Error("the video is already finished");
  if (frame.width != width_ || frame.height != height_) throw Error("frame size changed");
  encoder_->write(frame.rgb);
}

void VideoWriter::finish() {
  if (!encoder_) return;
  const auto encoder = std::move(encoder_);
  encoder->finish();
  if (folder_) folder_->commit();
  if (file_) file_->commit();
}

VideoWriter::~VideoWriter() = default;

void writeStrip(const std::vector<Image>& frames, const std::string& output) {
  OutputFile file(output);
  writeStrip(frames, file);
}

void writeStrip(const std::vector<Image>& frames, OutputFile& file) {
  checkStripOutput(file.target().string());  // ffmpeg picks the format by the extension
  if (frames.empty()) throw Error("a strip needs at least one frame");
  const int w = frames[0].width, h = frames[0].height;
  const int n = static_cast<int>(frames.size());
  Image strip;
  strip.width = w * n;
  strip.height = h;
  strip.rgb.resize(static_cast<size_t>(strip.width) * h * 3);
  for (int k = 0; k < n; ++k)
    for (int y = 0; y < h; ++y)
      std::memcpy(strip.rgb.data() + (static_cast<size_t>(y) * strip.width + static_cast<size_t>(k) * w) * 3,
                  frames[static_cast<size_t>(k)].rgb.data() + static_cast<size_t>(y) * w * 3,
                  static_cast<size_t>(w) * 3);
  FfmpegEncoder encoder("-video_size " + std::to_string(strip.width) + "x" + std::to_string(h) +
                            " -i - -frames:v 1 -f image2 " + quote(file.temporaryPath().string()),
                        file.target().string());
  encoder.write(strip.rgb);
  encoder.finish();
  file.commit();
}

}  // namespace hormodular
