// Images for nodes that make or read them: the one SDK header that includes OpenCV.
#pragma once

#include <memory>
#include <utility>

#include <opencv2/core/mat.hpp>

#include "tipcast/sdk/message.hpp"

namespace tipcast {

/// An Image payload sharing `mat`'s pixels (no copy). Publish it and do not write to them.
inline Image make_image(cv::Mat mat) { return Image{std::make_shared<const cv::Mat>(std::move(mat))}; }

}  // namespace tipcast
