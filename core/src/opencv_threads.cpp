#include "tipcast/opencv_threads.hpp"

#include <opencv2/core.hpp>

#include <mutex>

namespace tipcast {

void keep_opencv_on_calling_thread() {
  // Once, from the constructors, before any frame: cv::setNumThreads rebuilds OpenCV's pool.
  static std::once_flag once;
  std::call_once(once, [] { cv::setNumThreads(0); });
}

}  // namespace tipcast
