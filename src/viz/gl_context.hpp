// SPDX-License-Identifier: GPL-3.0-or-later
// An offscreen OpenGL context, current on the thread that made it: EGL surfaceless first, OSMesa as
// the fallback, or only the one asked for.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "hormodular/viz/render.hpp"

namespace hormodular {

class OffscreenGlContext {
 public:
  // Throws Error saying what was tried when no backend allowed by `backend` can make a context.
  OffscreenGlContext(int width, int height, GlBackend backend = GlBackend::Any);
  ~OffscreenGlContext();
  OffscreenGlContext(const OffscreenGlContext&) = delete;
  OffscreenGlContext& operator=(const OffscreenGlContext&) = delete;

  const std::string& backend() const { return backend_; }  // "EGL" or "OSMesa"

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string backend_;
};

}  // namespace hormodular
