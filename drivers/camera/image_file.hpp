// Still images on disk: reading a frame and writing an image, with errors an operator can act on.
#pragma once

#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

namespace parapick::drivers {

/// A file that is missing, unreadable or not an image.
class ImageFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads an 8-bit BGR frame (grey images are expanded to three channels). Throws ImageFileError
/// naming the file and what is wrong.
cv::Mat read_frame(const std::string& path);

/// Writes an image (format from the extension) with common::write_file_atomically: a reader never
/// sees half a file, an existing file keeps its mode and owner. Throws ImageFileError.
void write_image(const std::string& path, const cv::Mat& image);

}  // namespace parapick::drivers
