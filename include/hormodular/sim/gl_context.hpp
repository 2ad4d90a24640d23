// SPDX-License-Identifier: GPL-3.0-or-later
// An offscreen OpenGL context, current on the thread that made it: EGL surfaceless first, OSMesa as
// the fallback (HORMODULAR_GL=egl|osmesa tries only that one).
#pragma once

#include <memory>
#include <string>

namespace hormodular {

class OffscreenGlContext {
 public:
  // Throws Error saying what was tried when neither can make a context.
  OffscreenGlContext(int width, int height);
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
