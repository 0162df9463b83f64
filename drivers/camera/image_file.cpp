#include "drivers/camera/image_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

namespace parapick::drivers {

namespace fs = std::filesystem;

cv::Mat read_frame(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw ImageFileError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw ImageFileError(path + ": is a directory, expected an image file");
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw ImageFileError(path + ": cannot be read: " + std::strerror(errno));
  cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (img.empty())
    throw ImageFileError(path + ": not an image OpenCV can decode (expected PNG, JPEG, BMP, TIFF, ...)");
  if (img.depth() != CV_8U) img.convertTo(img, CV_8U, img.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
  if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
  else if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
  else if (img.channels() != 3) throw ImageFileError(path + ": " + std::to_string(img.channels()) + " channels, expected 1, 3 or 4");
  return img;
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ImageFileError(path + ": cannot open for reading");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

namespace {
fs::path temp_beside(const fs::path& target) {
  return target.parent_path() / ("." + target.filename().string() + ".tmp" + std::to_string(::getpid()));
}
}  // namespace

void write_image(const std::string& path, const cv::Mat& image) {
  const fs::path target(path);
  // Keep the extension on the temporary name: OpenCV picks the format from it.
  const fs::path tmp = target.parent_path() / ("." + target.stem().string() + ".tmp" + target.extension().string());
  bool ok = false;
  try {
    ok = cv::imwrite(tmp.string(), image);
  } catch (const cv::Exception& e) {
    throw ImageFileError(path + ": cannot write: " + e.what());
  }
  if (!ok) throw ImageFileError(path + ": cannot write (is the directory there and writable, the extension an image type?)");
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw ImageFileError(path + ": cannot write: " + ec.message());
  }
}

void write_text_file(const std::string& path, const std::string& text) {
  const fs::path target(path);
  const fs::path tmp = temp_beside(target);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw ImageFileError(path + ": cannot write: " + std::strerror(errno));
    out << text;
    out.flush();
    if (!out) throw ImageFileError(path + ": cannot write: " + std::strerror(errno));
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw ImageFileError(path + ": cannot write: " + ec.message());
  }
}

}  // namespace parapick::drivers
