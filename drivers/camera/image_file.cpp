#include "drivers/camera/image_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "lib/common/file_io.hpp"

namespace parapick::drivers {

namespace fs = std::filesystem;

cv::Mat read_frame(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw ImageFileError(path + ": no such file");
  if (fs::is_directory(path, ec))
    throw ImageFileError(path + ": is a directory, expected an image file");
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw ImageFileError(path + ": cannot be read: " + std::strerror(errno));
  cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (img.empty())
    throw ImageFileError(path +
                         ": not an image OpenCV can decode (expected PNG, JPEG, BMP, TIFF, ...)");
  if (img.depth() != CV_8U) img.convertTo(img, CV_8U, img.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
  if (img.channels() == 1)
    cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
  else if (img.channels() == 4)
    cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
  else if (img.channels() != 3)
    throw ImageFileError(path + ": " + std::to_string(img.channels()) +
                         " channels, expected 1, 3 or 4");
  return img;
}

void write_image(const std::string& path, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(fs::path(path).extension().string(), image, bytes);
  } catch (const cv::Exception& e) {
    throw ImageFileError(path + ": cannot encode: " + e.what());
  }
  if (!ok)
    throw ImageFileError(
        path + ": cannot encode (is the extension an image type: .png, .jpg, .bmp, .tif?)");
  try {
    common::write_file_atomically(
        path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  } catch (const common::FileError& e) {
    throw ImageFileError(e.what());
  }
}

}  // namespace parapick::drivers
