// SPDX-License-Identifier: GPL-3.0-or-later
// Where rendered frames go: videos and PNG frames through ffmpeg (raw RGB piped in), and strips.
// The checks of an output before any work and the frame rates are in render.hpp.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/files.hpp"
#include "hormodular/viz/render.hpp"

namespace hormodular {

class FfmpegEncoder;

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

// Writes images side by side as one PNG or JPEG (through ffmpeg).
void writeStrip(const std::vector<Image>& frames, const std::string& output);
void writeStrip(const std::vector<Image>& frames, OutputFile& output);
bool commandAvailable(const std::string& command);

}  // namespace hormodular
