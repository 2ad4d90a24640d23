// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/sim/render.hpp"

#include "hormodular/files.hpp"
#include "hormodular/sim/mjcf.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <mujoco/mujoco.h>
#include <dlfcn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>

namespace hormodular {

Rgba roleColour(const std::string& role) {
  if (role == "head") return {0.85f, 0.15f, 0.15f, 1};
  if (role == "shoulder") return {0.55f, 0.25f, 0.75f, 1};
  if (role == "limb") return {0.15f, 0.45f, 0.85f, 1};
  if (role == "leg") return {0.2f, 0.7f, 0.3f, 1};
  return {0.55f, 0.55f, 0.55f, 1};
}

bool commandAvailable(const std::string& command) {
  return std::system(("command -v " + command + " > /dev/null 2>&1").c_str()) == 0;
}

namespace {

// EGL and OSMesa are loaded at run time, not linked: MuJoCo's GL loader picks the first GL library
// it finds in the process, so only the one we use may be loaded.
class Library {
 public:
  explicit Library(const char* name) : handle_(::dlopen(name, RTLD_NOW | RTLD_GLOBAL)) {}
  ~Library() {
    if (handle_) ::dlclose(handle_);
  }
  Library(const Library&) = delete;
  Library& operator=(const Library&) = delete;
  explicit operator bool() const { return handle_ != nullptr; }
  template <class F>
  F get(const char* symbol) const {
    return handle_ ? reinterpret_cast<F>(::dlsym(handle_, symbol)) : nullptr;
  }

 private:
  void* handle_;
};

}  // namespace

struct OffscreenRenderer::Impl {
  std::unique_ptr<Library> egl, osmesaLib;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  OSMesaContext osmesa = nullptr;
  std::vector<unsigned char> osmesaBuffer;
  mjModel* model = nullptr;  // our own copy: its offscreen size is set to the frame size
  mjvScene scene{};
  mjvCamera camera{};
  mjvOption option{};
  mjrContext gl{};
  RenderOptions options;
  std::optional<ModuleColouring> colouring;

  bool makeEgl(std::string* why) {
    egl = std::make_unique<Library>("libEGL.so.1");
    if (!*egl) {
      *why = "EGL: libEGL.so.1 not found";
      egl.reset();
      return false;
    }
    auto getProc = egl->get<PFNEGLGETPROCADDRESSPROC>("eglGetProcAddress");
    auto initialize = egl->get<PFNEGLINITIALIZEPROC>("eglInitialize");
    auto chooseConfig = egl->get<PFNEGLCHOOSECONFIGPROC>("eglChooseConfig");
    auto bindApi = egl->get<PFNEGLBINDAPIPROC>("eglBindAPI");
    auto createContext = egl->get<PFNEGLCREATECONTEXTPROC>("eglCreateContext");
    auto makeCurrent = egl->get<PFNEGLMAKECURRENTPROC>("eglMakeCurrent");
    auto getPlatformDisplay =
        getProc ? reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(getProc("eglGetPlatformDisplayEXT")) : nullptr;
    if (!initialize || !chooseConfig || !bindApi || !createContext || !makeCurrent || !getPlatformDisplay) {
      *why = "EGL: no EGL_EXT_platform_base";
      egl.reset();
      return false;
    }
    display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display == EGL_NO_DISPLAY || !initialize(display, nullptr, nullptr)) {
      *why = "EGL: cannot open a surfaceless display";
      display = EGL_NO_DISPLAY;
      egl.reset();
      return false;
    }
    // Surfaceless Mesa may offer no config at all; then EGL_KHR_no_config_context applies.
    const EGLint attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = EGL_NO_CONFIG_KHR;
    EGLint count = 0;
    if (!chooseConfig(display, attributes, &config, 1, &count) || count < 1) config = EGL_NO_CONFIG_KHR;
    if (bindApi(EGL_OPENGL_API)) context = createContext(display, config, EGL_NO_CONTEXT, nullptr);
    if (context == EGL_NO_CONTEXT || !makeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      *why = "EGL: cannot make an OpenGL context current";
      releaseEgl();
      return false;
    }
    return true;
  }

  void releaseEgl() {
    if (!egl) return;
    auto destroyContext = egl->get<PFNEGLDESTROYCONTEXTPROC>("eglDestroyContext");
    auto terminate = egl->get<PFNEGLTERMINATEPROC>("eglTerminate");
    if (context != EGL_NO_CONTEXT && destroyContext) destroyContext(display, context);
    if (display != EGL_NO_DISPLAY && terminate) terminate(display);
    context = EGL_NO_CONTEXT;
    display = EGL_NO_DISPLAY;
    egl.reset();
  }

  bool makeOsmesa(std::string* why) {
    osmesaLib = std::make_unique<Library>("libOSMesa.so.8");
    if (!*osmesaLib) osmesaLib = std::make_unique<Library>("libOSMesa.so.6");
    auto create = osmesaLib->get<OSMesaContext (*)(GLenum, GLint, GLint, GLint, OSMesaContext)>("OSMesaCreateContextExt");
    auto makeCurrent = osmesaLib->get<GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei)>("OSMesaMakeCurrent");
    if (!create || !makeCurrent) {
      *why += "; OSMesa: libOSMesa not found";
      osmesaLib.reset();
      return false;
    }
    osmesa = create(OSMESA_RGBA, 24, 8, 8, nullptr);
    osmesaBuffer.resize(static_cast<size_t>(options.width) * options.height * 4 + 64);
    if (!osmesa || !makeCurrent(osmesa, osmesaBuffer.data(), GL_UNSIGNED_BYTE, options.width, options.height)) {
      *why += "; OSMesa: cannot make a context current";
      return false;
    }
    return true;
  }

  ~Impl() {
    mjr_freeContext(&gl);
    mjv_freeScene(&scene);
    if (model) mj_deleteModel(model);
    releaseEgl();
    if (osmesa && osmesaLib)
      if (auto destroy = osmesaLib->get<void (*)(OSMesaContext)>("OSMesaDestroyContext")) destroy(osmesa);
  }
};

OffscreenRenderer::OffscreenRenderer(const MujocoModel& model, RenderOptions options) : impl_(std::make_unique<Impl>()) {
  if (options.width < 16 || options.height < 16 || options.width > 8192 || options.height > 8192)
    throw Error("frame size " + std::to_string(options.width) + "x" + std::to_string(options.height) +
                " is out of range (16..8192)");
  impl_->options = options;
  std::string why;
  const char* forced = std::getenv("HORMODULAR_GL");  // "egl" or "osmesa": try only that one
  const bool tryEgl = !forced || std::string(forced) == "egl";
  const bool tryOsmesa = !forced || std::string(forced) == "osmesa";
  if (!tryEgl) why = "EGL: not tried (HORMODULAR_GL)";
  if (tryEgl && impl_->makeEgl(&why))
    backend_ = "EGL";
  else if (tryOsmesa && impl_->makeOsmesa(&why))
    backend_ = "OSMesa";
  else
    throw Error("no offscreen OpenGL: " + why + " (install libegl-mesa0 libgl1-mesa-dri, or libosmesa6)");

  impl_->model = mj_copyModel(nullptr, model.model());
  impl_->model->vis.global.offwidth = options.width;
  impl_->model->vis.global.offheight = options.height;
  if (!options.shadows) impl_->model->vis.quality.shadowsize = 0;
  mjv_defaultCamera(&impl_->camera);
  mjv_defaultOption(&impl_->option);
  mjv_defaultScene(&impl_->scene);
  mjr_defaultContext(&impl_->gl);
  mjv_makeScene(impl_->model, &impl_->scene, 2000);
  mjr_makeContext(impl_->model, &impl_->gl, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &impl_->gl);
  if (impl_->gl.currentBuffer != mjFB_OFFSCREEN) throw Error("the OpenGL context has no offscreen buffer");
  if (!options.shadows) impl_->scene.flags[mjRND_SHADOW] = 0;
  impl_->scene.flags[mjRND_REFLECTION] = 0;
  impl_->camera.type = mjCAMERA_FREE;  // its look-at point is put on the robot's centre each frame
  impl_->camera.distance = options.cameraDistance;
  impl_->camera.azimuth = options.cameraAzimuth;
  impl_->camera.elevation = options.cameraElevation;
  impl_->colouring.emplace(model);
}

ModuleColouring::ModuleColouring(const MujocoModel& model) {
  const mjModel* m = model.model();
  owners_.assign(static_cast<size_t>(m->ngeom), GeomOwner{});
  for (int i = 0; i < model.robot().moduleCount(); ++i) {
    const int body = mj_name2id(m, mjOBJ_GEOM, moduleBodyName(i).c_str());
    const int head = mj_name2id(m, mjOBJ_GEOM, moduleHeadName(i).c_str());
    if (body >= 0) owners_[static_cast<size_t>(body)] = {i, true};
    if (head >= 0) owners_[static_cast<size_t>(head)] = {i, false};
  }
}

void ModuleColouring::apply(mjvScene* scene, const std::vector<Rgba>& colours) const {
  if (colours.empty()) return;
  for (int g = 0; g < scene->ngeom; ++g) {
    mjvGeom& geom = scene->geoms[g];
    if (geom.objtype != mjOBJ_GEOM || geom.objid < 0 || geom.objid >= static_cast<int>(owners_.size())) continue;
    const GeomOwner& owner = owners_[static_cast<size_t>(geom.objid)];
    if (owner.module < 0 || owner.module >= static_cast<int>(colours.size())) continue;
    const Rgba& c = colours[static_cast<size_t>(owner.module)];
    const float shade = owner.bodyHalf ? 0.7f : 1.0f;
    for (int k = 0; k < 3; ++k) geom.rgba[k] = c[static_cast<size_t>(k)] * shade;
    geom.rgba[3] = c[3];
  }
}

OffscreenRenderer::~OffscreenRenderer() = default;

Image OffscreenRenderer::render(const MujocoSimulation& simulation, const std::vector<Rgba>& moduleColours) {
  Impl& r = *impl_;
  const auto centre = simulation.centre();
  for (int k = 0; k < 3; ++k) r.camera.lookat[k] = centre[static_cast<size_t>(k)];
  mjv_updateScene(r.model, const_cast<mjData*>(simulation.data()), &r.option, nullptr, &r.camera, mjCAT_ALL, &r.scene);
  r.colouring->apply(&r.scene, moduleColours);
  const mjrRect viewport{0, 0, r.options.width, r.options.height};
  mjr_render(viewport, &r.scene, &r.gl);
  Image image;
  image.width = r.options.width;
  image.height = r.options.height;
  std::vector<std::uint8_t> bottomUp(static_cast<size_t>(image.width) * image.height * 3);
  mjr_readPixels(bottomUp.data(), nullptr, viewport, &r.gl);
  image.rgb.resize(bottomUp.size());
  const size_t row = static_cast<size_t>(image.width) * 3;
  for (int y = 0; y < image.height; ++y)
    std::memcpy(image.rgb.data() + static_cast<size_t>(y) * row,
                bottomUp.data() + static_cast<size_t>(image.height - 1 - y) * row, row);
  return image;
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
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw Error({output_, 0}, "ffmpeg failed to write it (see its message above)");
  }

 private:
  std::string output_;
  FILE* pipe_ = nullptr;
};

std::string checkVideoOutput(const std::string& output, int width, int height) {
  namespace fs = std::filesystem;
  fs::path out = fs::path(output).lexically_normal();
  if (out.filename().empty()) out = out.parent_path();
  const std::string ext = out.extension().string();
  if (!ext.empty() && ext != ".mp4" && ext != ".gif")
    throw Error({output, 0}, "a video must end in .mp4 or .gif, or be a folder for PNG frames");
  if (ext == ".mp4" && (width % 2 != 0 || height % 2 != 0))
    throw Error("--size " + std::to_string(width) + "x" + std::to_string(height) +
                ": an .mp4 (H.264) needs an even width and height, e.g. " + std::to_string(width + width % 2) + "x" +
                std::to_string(height + height % 2));
  return ext;
}

VideoWriter::VideoWriter(const std::string& output, int width, int height, double fps)
    : output_(output), width_(width), height_(height) {
  if (!(fps > 0 && fps <= 240)) throw Error("--fps must be in (0, 240]");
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
                                           " -framerate " + std::to_string(fps) + " -i - " + filters + " " + target,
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
                  frames[static_cast<size_t>(k)].rgb.data() + static_cast<size_t>(y) * w * 3, static_cast<size_t>(w) * 3);
  FfmpegEncoder encoder("-video_size " + std::to_string(strip.width) + "x" + std::to_string(h) + " -i - -frames:v 1 -f image2 " +
                      quote(file.temporaryPath().string()),
                  file.target().string());
  encoder.write(strip.rgb);
  encoder.finish();
  file.commit();
}

RenderResult renderRun(const MujocoModelPtr& model, RobotController& controller, RunOptions run, const RenderJob& job,
                       const std::string& output) {
  if (job.strip < 0 || job.strip > 64) throw Error("a strip takes 1..64 frames");
  std::vector<double> times;
  if (job.strip > 0) {
    if (!(job.gaitFrequency > 0)) throw Error("a strip needs a gait with a frequency above 0");
    const double period = 1.0 / job.gaitFrequency;
    if (period > run.duration)
      throw Error("the run time must cover at least one gait period (" + std::to_string(period) + " s)");
    for (int k = 0; k < job.strip; ++k) times.push_back(run.duration - period + period * k / job.strip);
  } else {
    if (!(job.fps > 0 && job.fps <= 240)) throw Error("the frame rate must be in (0, 240] fps");
    for (long k = 0; static_cast<double>(k) / job.fps <= run.duration + 1e-9; ++k) times.push_back(static_cast<double>(k) / job.fps);
  }
  std::optional<OutputFile> stripFile;
  if (job.strip > 0) stripFile.emplace(output);
  MujocoSimulation simulation(model);
  OffscreenRenderer renderer(*model, job.view);
  std::optional<VideoWriter> video;
  if (job.strip == 0) video.emplace(output, job.view.width, job.view.height, job.fps);
  std::vector<Image> stripFrames;
  size_t next = 0;
  const double tolerance = 0.5 * run.controlPeriod;
  run.samplePeriod = run.controlPeriod;
  run.sample = [&](double t, const RobotBackend&) {
    while (next < times.size() && t + tolerance >= times[next]) {
      const Image frame = renderer.render(simulation, job.colours ? job.colours() : std::vector<Rgba>{});
      if (video)
        video->add(frame);
      else
        stripFrames.push_back(frame);
      ++next;
      if (job.progress) job.progress(next, times.size());
    }
  };
  if (job.run)
    job.run(simulation, run);
  else
    runController(simulation, controller, run);
  if (video)
    video->finish();
  else
    writeStrip(stripFrames, *stripFile);
  return {next, renderer.backend()};
}

}  // namespace hormodular
