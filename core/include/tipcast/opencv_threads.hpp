// OpenCV's own thread pool, held off: image work runs on the thread that calls it.
//
// tipcast runs every node's process() on its scheduler's thread (bit-reproducible runs, one
// realtime thread to pace). OpenCV's parallel loops hand rows to a TBB pool of one worker
// per core, which competes with that thread and the server's, and on tipcast's frames costs
// more than it gains (tipcast_bench_vision on the 2-core CI machine, pool vs. none: LED
// window tracking 23.4 vs 17.2 us, full 640 x 480 search 240 vs 202 us). ThreadSanitizer
// also cannot see the synchronisation of the uninstrumented TBB, so with the pool on every
// OpenCV call is reported as a race.
#pragma once

namespace tipcast {

/// Makes OpenCV run its functions sequentially (cv::setNumThreads(0)), once per process.
/// Whatever runs OpenCV's image processing inside a node calls it before its first frame.
void keep_opencv_on_calling_thread();

}  // namespace tipcast
