// keep_opencv_on_calling_thread(): OpenCV's parallel loops run on the caller's thread.
#include "tipcast/opencv_threads.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <mutex>
#include <set>
#include <thread>

namespace {

std::set<std::thread::id> threads_of_a_parallel_loop() {
  std::mutex m;
  std::set<std::thread::id> ids;
  cv::parallel_for_(cv::Range(0, 64), [&](const cv::Range& r) {
    // Work long enough that a pool, if there is one, takes stripes.
    volatile double x = 0;
    for (int i = r.start; i < r.end; ++i)
      for (int k = 0; k < 20000; ++k) x = x + k * 1e-9;
    const std::lock_guard lock(m);
    ids.insert(std::this_thread::get_id());
  }, 64);
  return ids;
}

TEST(CoreOpenCvThreads, ParallelLoopsRunOnTheCallingThreadOnly) {
  // Without the call this loop takes two threads on a 2-core machine (checked by hand; the
  // pool's use is up to TBB, so not asserted). cv::getNumThreads() still says 2 after
  // cv::setNumThreads(0) in Debian's OpenCV 4.6, so the threads themselves are what is checked.
  tipcast::keep_opencv_on_calling_thread();
  const auto ids = threads_of_a_parallel_loop();
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_EQ(*ids.begin(), std::this_thread::get_id());
}

}  // namespace
