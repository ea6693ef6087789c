#include "png_frames.hpp"

#include <png.h>

#include <cstdio>
#include <stdexcept>

namespace tipcast::png_frames {

std::string write_gray(const std::string& path, const cv::Mat& frame) {
  if (frame.empty()) return "empty frame";
  if (frame.type() != CV_8UC1) return "frame is not 8-bit grayscale";
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(frame.cols);
  image.height = static_cast<png_uint_32>(frame.rows);
  image.format = PNG_FORMAT_GRAY;
  // Fast compression: frames are written on the run's thread at up to 60 fps.
  image.flags = PNG_IMAGE_FLAG_FAST;
  const bool ok = png_image_write_to_file(&image, path.c_str(), 0, frame.data,
                                          static_cast<png_int_32>(frame.step[0]), nullptr) != 0;
  std::string why = ok ? "" : (image.message[0] != '\0' ? image.message : "cannot write");
  png_image_free(&image);
  return why;
}

std::vector<unsigned char> encode_gray(const cv::Mat& frame) {
  if (frame.empty()) throw std::invalid_argument("empty frame");
  if (frame.type() != CV_8UC1) throw std::invalid_argument("frame is not 8-bit grayscale");
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(frame.cols);
  image.height = static_cast<png_uint_32>(frame.rows);
  image.format = PNG_FORMAT_GRAY;
  image.flags = PNG_IMAGE_FLAG_FAST;
  // libpng's bound for an uncompressed PNG of this image: one write, no retry.
  png_alloc_size_t size = PNG_IMAGE_PNG_SIZE_MAX(image);
  std::vector<unsigned char> out(size);
  const bool ok = png_image_write_to_memory(&image, out.data(), &size, 0, frame.data,
                                            static_cast<png_int_32>(frame.step[0]), nullptr) != 0;
  const std::string why = image.message[0] != '\0' ? image.message : "cannot encode";
  png_image_free(&image);
  if (!ok) throw std::runtime_error("PNG encoding failed: " + why);
  out.resize(size);
  return out;
}

cv::Mat read_gray(const std::vector<unsigned char>& bytes, const std::string& what) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  const auto fail = [&](const std::string& why) {
    png_image_free(&image);
    return std::invalid_argument("frame file '" + what + "' " + why);
  };
  if (png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()) == 0) {
    throw fail(std::string("is not a readable PNG image (") + image.message + ")");
  }
  // The file's own format: grey, 8 bits (or fewer, expanded), no alpha, no palette.
  if (image.format != PNG_FORMAT_GRAY) throw fail("is not 8-bit grayscale");
  cv::Mat mat(static_cast<int>(image.height), static_cast<int>(image.width), CV_8UC1);
  image.format = PNG_FORMAT_GRAY;
  if (png_image_finish_read(&image, nullptr, mat.data, static_cast<png_int_32>(mat.step[0]), nullptr) == 0) {
    throw fail(std::string("is not a readable PNG image (") + image.message + ")");
  }
  // A warning (a bad CRC in an ancillary chunk, say) still gives the whole image.
  png_image_free(&image);
  return mat;
}

}  // namespace tipcast::png_frames
