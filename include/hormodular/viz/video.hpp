// SPDX-License-Identifier: GPL-3.0-or-later
// Where rendered frames go: videos and PNG frames through ffmpeg (raw RGB piped in), and strips.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/files.hpp"

namespace hormodular {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // rows top to bottom
};

class FfmpegEncoder;

// The frame rates a video is made at, frames per second. Below 0.01 ffmpeg 5.1's mp4 muxer fails
// on the timestamps (measured: 10^-5 fps "Not yet implemented", 10^-6 "duration is invalid") once
// every frame has been rendered; above 240 is no use for a simulation sampled at its control period.
inline constexpr double kMinVideoFps = 0.01;
inline constexpr double kMaxVideoFps = 240;
// "--fps must be in [0.01, 240] (frames per second)": checked before any work.
void checkVideoFps(double fps);

// Frames piped into ffmpeg: .mp4, .gif, or a folder (PNG frames). The output appears only when
// complete (an OutputFile / OutputFolder: written under a temporary name, then renamed); an
// existing folder is replaced only when it holds nothing but an earlier render's frames.
class VideoWriter {
 public:
  VideoWriter(const std::string& output, int width, int height, double fps);
  ~VideoWriter();
  void add(const Image& frame);
  void finish();  // throws Error when ffmpeg failed

 private:
  std::string output_;
  int width_, height_;
  std::optional<OutputFile> file_;
  std::optional<OutputFolder> folder_;
  std::unique_ptr<FfmpegEncoder> encoder_;
};

// Throws Error before any work when `output` cannot be a video of this size (extension, an .mp4 of
// odd size); returns the extension ("" for a PNG folder).
std::string checkVideoOutput(const std::string& output, int width, int height);

// Throws Error before any work when `output` cannot be a strip: an image named FILE.png, FILE.jpg or
// FILE.jpeg (ffmpeg picks the format by the extension), never standard output.
void checkStripOutput(const std::string& output);

// Writes images side by side as one PNG or JPEG (through ffmpeg).
void writeStrip(const std::vector<Image>& frames, const std::string& output);
void writeStrip(const std::vector<Image>& frames, OutputFile& output);
bool commandAvailable(const std::string& command);

}  // namespace hormodular
