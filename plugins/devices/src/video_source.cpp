#include "tipcast/devices/video_source.hpp"

#include <dlfcn.h>

#include <mutex>

namespace tipcast::devices {

namespace {
constexpr const char* kLibrary = "libtipcast_devices_videoio.so";
}  // namespace

std::unique_ptr<VideoSource> new_video_source(std::string& why) {
  using Factory = VideoSource* (*)();
  static std::mutex mutex;
  static Factory factory = nullptr;
  static std::string load_error;
  std::lock_guard lock(mutex);
  if (factory == nullptr && load_error.empty()) {
    // Found through this library's RUNPATH ($ORIGIN/.., where libtipcast.so is, in the
    // build tree and in an install alike). Never closed: OpenCV keeps threads and state.
    void* handle = dlopen(kLibrary, RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* e = dlerror();
      load_error = std::string("cannot load OpenCV's video input (") + (e ? e : kLibrary) + ")";
    } else if (auto* f = reinterpret_cast<Factory>(dlsym(handle, TIPCAST_VIDEO_SOURCE_FACTORY)); f == nullptr) {
      load_error = std::string("cannot load OpenCV's video input: ") + kLibrary + " has no " + TIPCAST_VIDEO_SOURCE_FACTORY;
    } else {
      factory = f;
    }
  }
  if (factory == nullptr) {
    why = load_error;
    return nullptr;
  }
  return std::unique_ptr<VideoSource>(factory());
}

}  // namespace tipcast::devices
