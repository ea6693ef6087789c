// 8-bit grayscale PNG frames of the recording directory (docs/recording-format.md#image-frames), through
// libpng's simplified API rather than OpenCV's imgcodecs: imgcodecs links GDAL, and with it
// about 120 more libraries (armadillo, BLAS, HDF5, ...) loaded by every process that loads
// libtipcast (0.5 s of wall time at start-up here, and a BLAS that may start threads before
// main). The recording needs one format, grey PNG, which libpng is the reference for.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace tipcast::png_frames {

/// Writes `frame` (CV_8UC1) to `path` as a grey PNG; returns the reason it could not, or "".
std::string write_gray(const std::string& path, const cv::Mat& frame);

/// Encodes `frame` (CV_8UC1, any row stride) as a grey PNG in memory, for sending (the
/// server's image channels): Sub filter and Huffman-only deflate, the fastest setting that
/// still compresses noisy camera frames. Throws std::invalid_argument naming the problem for
/// an empty frame or one that is not 8-bit grayscale, std::runtime_error when libpng fails.
std::vector<unsigned char> encode_gray(const cv::Mat& frame);

/// Decodes a whole PNG file's bytes into a CV_8UC1 image; throws std::invalid_argument
/// with the reason ("not 8-bit grayscale", libpng's message) naming `what`.
cv::Mat read_gray(const std::vector<unsigned char>& bytes, const std::string& what);

}  // namespace tipcast::png_frames
