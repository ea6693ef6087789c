#include "png_frames.hpp"

#include <png.h>
#include <zlib.h>

#include <cstdint>
#include <cstdio>
#include <new>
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

namespace {

/// libpng's error handler for encode_gray: keeps the message and jumps back to its setjmp.
struct EncodeError {
  char message[256] = "cannot encode";
};

[[noreturn]] void on_encode_error(png_structp png, png_const_charp message) {
  auto* e = static_cast<EncodeError*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", message);
  png_longjmp(png, 1);
}

void on_encode_warning(png_structp, png_const_charp) {}

void append_bytes(png_structp png, png_bytep data, png_size_t size) {
  auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  bool grown = true;
  try {
    out->insert(out->end(), data, data + size);
  } catch (const std::bad_alloc&) {
    grown = false;
  }
  if (!grown) png_error(png, "out of memory");
}

void flush_nothing(png_structp) {}

}  // namespace

std::vector<unsigned char> encode_gray(const cv::Mat& frame) {
  if (frame.empty()) throw std::invalid_argument("empty frame");
  if (frame.type() != CV_8UC1) throw std::invalid_argument("frame is not 8-bit grayscale");
  // Every C++ object lives before setjmp: a libpng error longjmps back here past nothing
  // that has a destructor.
  std::vector<unsigned char> out;
  out.reserve(frame.total() + static_cast<std::size_t>(frame.rows) + 1024);
  EncodeError error;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, on_encode_error, on_encode_warning);
  if (png == nullptr) throw std::runtime_error("PNG encoding failed: cannot create the libpng writer");
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error(std::string("PNG encoding failed: ") + error.message);
  }
  if (info == nullptr) png_error(png, "cannot create the PNG header");
  png_set_write_fn(png, &out, append_bytes, flush_nothing);
  png_set_IHDR(png, info, static_cast<png_uint_32>(frame.cols), static_cast<png_uint_32>(frame.rows), 8,
               PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // Camera frames are mostly sensor noise, which LZ77 matching cannot shorten: Huffman
  // coding alone after the Sub filter costs a quarter of write_gray's fast mode's time for
  // the rig's frames and gives files as small (webcam 640x480: 2.2 ms, 166 kB against
  // 8.8 ms, 206 kB; camera 430x64: 0.17 ms, 13 kB against 0.58 ms, 14 kB).
  png_set_compression_strategy(png, Z_HUFFMAN_ONLY);
  png_set_compression_level(png, 1);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_write_info(png, info);
  for (int r = 0; r < frame.rows; ++r) png_write_row(png, frame.ptr<std::uint8_t>(r));
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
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
