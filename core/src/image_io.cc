#include "lidcal/core/image_io.h"

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <optional>
#include <vector>

#include <jpeglib.h>

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lidcal/core/error.h"
#include "lidcal/core/file_io.h"

namespace lidcal {
namespace {

// ---- byte readers with bounds checks ----
class Bytes {
 public:
  explicit Bytes(std::string_view b) : b_(b) {}
  size_t size() const { return b_.size(); }
  bool Has(size_t pos, size_t n) const { return pos <= b_.size() && n <= b_.size() - pos; }
  unsigned U8(size_t pos) const { return static_cast<unsigned char>(b_[pos]); }
  unsigned Be16(size_t pos) const { return (U8(pos) << 8) | U8(pos + 1); }
  std::uint32_t Be32(size_t pos) const {
    return (std::uint32_t{U8(pos)} << 24) | (std::uint32_t{U8(pos + 1)} << 16) |
           (std::uint32_t{U8(pos + 2)} << 8) | std::uint32_t{U8(pos + 3)};
  }
  unsigned U16(size_t pos, bool big) const {
    return big ? Be16(pos) : (U8(pos) | (U8(pos + 1) << 8));
  }
  std::uint32_t U32(size_t pos, bool big) const {
    return big ? Be32(pos)
               : (std::uint32_t{U8(pos)} | (std::uint32_t{U8(pos + 1)} << 8) |
                  (std::uint32_t{U8(pos + 2)} << 16) | (std::uint32_t{U8(pos + 3)} << 24));
  }
  std::string_view Sub(size_t pos, size_t n) const { return b_.substr(pos, n); }

 private:
  std::string_view b_;
};

// Tags read from a TIFF structure (a TIFF file, or the TIFF block inside EXIF).
struct TiffTags {
  std::optional<unsigned> width, height, bits_per_sample, samples_per_pixel, orientation;
};

// Reads IFD0 of a TIFF block; returns nullopt when the block is malformed.
std::optional<TiffTags> ReadTiffIfd0(const Bytes& b) {
  if (!b.Has(0, 8)) return std::nullopt;
  bool big;
  if (b.U8(0) == 'I' && b.U8(1) == 'I') {
    big = false;
  } else if (b.U8(0) == 'M' && b.U8(1) == 'M') {
    big = true;
  } else {
    return std::nullopt;
  }
  if (b.U16(2, big) != 42) return std::nullopt;
  const std::uint32_t ifd = b.U32(4, big);
  if (!b.Has(ifd, 2)) return std::nullopt;
  const unsigned count = b.U16(ifd, big);
  TiffTags tags;
  for (unsigned i = 0; i < count; ++i) {
    const size_t e = ifd + 2 + 12 * static_cast<size_t>(i);
    if (!b.Has(e, 12)) return std::nullopt;
    const unsigned tag = b.U16(e, big);
    const unsigned type = b.U16(e + 2, big);
    const std::uint32_t n_values = b.U32(e + 4, big);
    const size_t size = type == 3 ? 2 : (type == 4 ? 4 : 0);
    if (size == 0 || n_values == 0) continue;
    // The first value: inline when all values fit in 4 bytes, else at an offset.
    size_t at = e + 8;
    if (static_cast<std::uint64_t>(n_values) * size > 4) {
      at = b.U32(e + 8, big);
      if (!b.Has(at, size)) return std::nullopt;
    }
    const unsigned value = size == 2 ? b.U16(at, big) : b.U32(at, big);
    if (tag == 256) tags.width = value;
    if (tag == 257) tags.height = value;
    if (tag == 258) tags.bits_per_sample = value;
    if (tag == 277) tags.samples_per_pixel = value;
    if (tag == 274) tags.orientation = value;
  }
  return tags;
}

bool IsSofMarker(unsigned m) {
  return m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
}

ImageInfo ParseJpegHeader(const Bytes& b, const std::string& name) {
  ImageInfo info;
  info.format = ImageFormat::kJpeg;
  size_t pos = 2;
  bool have_sof = false;
  while (!have_sof) {
    if (!b.Has(pos, 2)) throw InputError(name, "", "truncated JPEG (file ends inside the header)");
    if (b.U8(pos) != 0xFF) throw InputError(name, "", "corrupt JPEG header (bad marker)");
    while (b.Has(pos + 1, 1) && b.U8(pos + 1) == 0xFF) ++pos;  // fill bytes
    if (!b.Has(pos, 2)) throw InputError(name, "", "truncated JPEG (file ends inside the header)");
    const unsigned marker = b.U8(pos + 1);
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {
      pos += 2;
      continue;
    }
    if (marker == 0xD9 || marker == 0xDA) {
      throw InputError(name, "", "corrupt JPEG (no frame header before the image data)");
    }
    if (!b.Has(pos + 2, 2)) throw InputError(name, "", "truncated JPEG header");
    const unsigned len = b.Be16(pos + 2);
    if (len < 2 || !b.Has(pos + 2, len)) throw InputError(name, "", "truncated JPEG header");
    const size_t seg = pos + 4;
    if (marker == 0xE1 && len >= 8 && b.Sub(seg, 6) == std::string_view("Exif\0\0", 6)) {
      const Bytes tiff(b.Sub(seg + 6, len - 8));
      if (auto tags = ReadTiffIfd0(tiff); tags && tags->orientation) {
        info.orientation = static_cast<int>(*tags->orientation);
      }
    }
    if (IsSofMarker(marker)) {
      if (len < 8) throw InputError(name, "", "corrupt JPEG frame header");
      info.bit_depth = static_cast<int>(b.U8(seg));
      info.stored_height = static_cast<int>(b.Be16(seg + 1));
      info.stored_width = static_cast<int>(b.Be16(seg + 3));
      info.channels = static_cast<int>(b.U8(seg + 5));
      if (marker != 0xC0 && marker != 0xC1 && marker != 0xC2) {
        throw InputError(name, "", "unsupported JPEG coding (lossless or arithmetic)");
      }
      have_sof = true;
    }
    pos += 2 + len;
  }
  if (info.channels != 1 && info.channels != 3) {
    throw InputError(name, "",
                     "unsupported JPEG with " + std::to_string(info.channels) +
                         " components (CMYK?); convert it to RGB");
  }
  if (info.bit_depth != 8) {
    throw InputError(name, "", "unsupported " + std::to_string(info.bit_depth) + "-bit JPEG");
  }
  return info;
}

ImageInfo ParsePngHeader(const Bytes& b, const std::string& name) {
  ImageInfo info;
  info.format = ImageFormat::kPng;
  if (!b.Has(8, 25) || b.Sub(12, 4) != "IHDR") {
    throw InputError(name, "", "truncated or corrupt PNG header");
  }
  info.stored_width = static_cast<int>(std::min<std::uint32_t>(b.Be32(16), 0x7fffffff));
  info.stored_height = static_cast<int>(std::min<std::uint32_t>(b.Be32(20), 0x7fffffff));
  info.bit_depth = static_cast<int>(b.U8(24));
  const unsigned color_type = b.U8(25);
  switch (color_type) {
    case 0:
      info.channels = 1;
      break;
    case 2:
      info.channels = 3;
      break;
    case 3:
      info.channels = 3;
      break;  // palette
    case 4:
      info.channels = 2;
      break;
    case 6:
      info.channels = 4;
      break;
    default:
      throw InputError(name, "", "corrupt PNG header (colour type)");
  }
  return info;
}

ImageInfo ParseBmpHeader(const Bytes& b, const std::string& name) {
  ImageInfo info;
  info.format = ImageFormat::kBmp;
  if (!b.Has(0, 30)) throw InputError(name, "", "truncated BMP header");
  const auto w = static_cast<std::int32_t>(b.U32(18, false));
  const auto h = static_cast<std::int32_t>(b.U32(22, false));
  if (w <= 0 || h == 0 || h == INT32_MIN) throw InputError(name, "", "corrupt BMP header (size)");
  info.stored_width = w;
  info.stored_height = h < 0 ? -h : h;
  const unsigned bpp = b.U16(28, false);
  info.channels = bpp == 32 ? 4 : (bpp == 8 ? 1 : 3);
  return info;
}

ImageInfo ParsePnmHeader(const Bytes& b, const std::string& name) {
  ImageInfo info;
  info.format = ImageFormat::kPnm;
  info.channels = (b.U8(1) == '6' || b.U8(1) == '3') ? 3 : 1;
  // Tokens: magic, width, height, maxval; '#' starts a comment.
  long values[3] = {0, 0, 0};
  size_t pos = 2;
  for (long& v : values) {
    for (;;) {
      if (!b.Has(pos, 1)) throw InputError(name, "", "truncated PNM header");
      const unsigned c = b.U8(pos);
      if (c == '#') {
        while (b.Has(pos, 1) && b.U8(pos) != '\n') ++pos;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
        ++pos;
      } else {
        break;
      }
    }
    if (!b.Has(pos, 1) || b.U8(pos) < '0' || b.U8(pos) > '9') {
      throw InputError(name, "", "corrupt PNM header");
    }
    while (b.Has(pos, 1) && b.U8(pos) >= '0' && b.U8(pos) <= '9') {
      v = std::min(v * 10 + static_cast<long>(b.U8(pos) - '0'), 1L << 40);
      ++pos;
    }
  }
  if (values[0] <= 0 || values[1] <= 0 || values[2] <= 0 || values[2] > 65535) {
    throw InputError(name, "", "corrupt PNM header");
  }
  info.stored_width = static_cast<int>(std::min(values[0], 0x7fffffffL));
  info.stored_height = static_cast<int>(std::min(values[1], 0x7fffffffL));
  info.bit_depth = values[2] > 255 ? 16 : 8;
  return info;
}

ImageInfo ParseTiffHeader(const Bytes& b, const std::string& name) {
  ImageInfo info;
  info.format = ImageFormat::kTiff;
  const auto tags = ReadTiffIfd0(b);
  if (!tags || !tags->width || !tags->height) {
    throw InputError(name, "", "truncated or corrupt TIFF header");
  }
  info.stored_width = static_cast<int>(std::min(*tags->width, 0x7fffffffu));
  info.stored_height = static_cast<int>(std::min(*tags->height, 0x7fffffffu));
  info.bit_depth = static_cast<int>(tags->bits_per_sample.value_or(8));
  info.channels = static_cast<int>(tags->samples_per_pixel.value_or(1));
  info.orientation = static_cast<int>(tags->orientation.value_or(1));
  return info;
}

// Applies EXIF orientation `o` (1..8) to `m` in place.
void ApplyOrientation(cv::Mat& m, int o) {
  switch (o) {
    case 2:
      cv::flip(m, m, 1);
      break;
    case 3:
      cv::rotate(m, m, cv::ROTATE_180);
      break;
    case 4:
      cv::flip(m, m, 0);
      break;
    case 5:
      cv::transpose(m, m);
      break;
    case 6:
      cv::rotate(m, m, cv::ROTATE_90_CLOCKWISE);
      break;
    case 7:
      cv::transpose(m, m);
      cv::rotate(m, m, cv::ROTATE_180);
      break;
    case 8:
      cv::rotate(m, m, cv::ROTATE_90_COUNTERCLOCKWISE);
      break;
    default:
      break;
  }
}

// ---- libjpeg with every warning treated as an error ----
struct JpegErrorManager {
  jpeg_error_mgr pub;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void JpegErrorExit(j_common_ptr cinfo) {
  auto* err = reinterpret_cast<JpegErrorManager*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, err->message);
  std::longjmp(err->jump, 1);
}

void JpegEmitMessage(j_common_ptr cinfo, int level) {
  if (level >= 0) return;  // trace messages
  // A warning means corrupt or truncated data ("Premature end of JPEG file").
  JpegErrorExit(cinfo);
}

// Decodes into `out` (already sized from the header). Returns an empty string on
// success, else libjpeg's message. Only plain C objects live inside the setjmp
// region, so the longjmp skips no destructor.
std::string DecodeJpegInto(const Bytes& b, std::string_view bytes, cv::Mat& out) {
  jpeg_decompress_struct cinfo;
  JpegErrorManager err;
  cinfo.err = jpeg_std_error(&err.pub);
  err.pub.error_exit = JpegErrorExit;
  err.pub.emit_message = JpegEmitMessage;
  err.message[0] = '\0';
  if (setjmp(err.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return err.message[0] ? err.message : "corrupt JPEG data";
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, reinterpret_cast<const unsigned char*>(bytes.data()),
               static_cast<unsigned long>(b.size()));
  jpeg_read_header(&cinfo, TRUE);
  cinfo.out_color_space = out.channels() == 1 ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_start_decompress(&cinfo);
  if (static_cast<int>(cinfo.output_width) != out.cols ||
      static_cast<int>(cinfo.output_height) != out.rows ||
      static_cast<int>(cinfo.output_components) != out.channels()) {
    jpeg_destroy_decompress(&cinfo);
    return "frame header disagrees with the decoder";
  }
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = out.ptr<unsigned char>(static_cast<int>(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return "";
}

void SilenceOpenCvLogging() {
  static std::once_flag once;
  std::call_once(once,
                 [] { cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT); });
}

}  // namespace

bool ImageLoadOptions::IsValid(std::string* why) const {
  if (max_pixels <= 0) {
    if (why) *why = "max_pixels must be positive";
    return false;
  }
  if (max_pixels >= (std::int64_t{1} << 30)) {
    if (why) *why = "max_pixels must be below 2^30 (OpenCV's own ceiling)";
    return false;
  }
  if (max_file_bytes == 0) {
    if (why) *why = "max_file_bytes must be positive";
    return false;
  }
  return true;
}

const char* ImageFormatName(ImageFormat format) {
  switch (format) {
    case ImageFormat::kJpeg:
      return "JPEG";
    case ImageFormat::kPng:
      return "PNG";
    case ImageFormat::kTiff:
      return "TIFF";
    case ImageFormat::kBmp:
      return "BMP";
    case ImageFormat::kPnm:
      return "PNM";
  }
  return "?";
}

ImageInfo ParseImageHeader(std::string_view bytes, const std::string& name,
                           const ImageLoadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ImageLoadOptions: " + why);
  const Bytes b(bytes);
  if (b.size() == 0) throw InputError(name, "", "file is empty (0 bytes)");
  ImageInfo info;
  if (b.Has(0, 3) && b.U8(0) == 0xFF && b.U8(1) == 0xD8 && b.U8(2) == 0xFF) {
    info = ParseJpegHeader(b, name);
  } else if (b.Has(0, 8) && b.Sub(0, 8) == std::string_view("\x89PNG\r\n\x1a\n", 8)) {
    info = ParsePngHeader(b, name);
  } else if (b.Has(0, 4) && (b.Sub(0, 4) == std::string_view("II*\0", 4) ||
                             b.Sub(0, 4) == std::string_view("MM\0*", 4))) {
    info = ParseTiffHeader(b, name);
  } else if (b.Has(0, 2) && b.U8(0) == 'B' && b.U8(1) == 'M') {
    info = ParseBmpHeader(b, name);
  } else if (b.Has(0, 3) && b.U8(0) == 'P' && b.U8(1) >= '2' && b.U8(1) <= '6' && b.U8(1) != '4') {
    info = ParsePnmHeader(b, name);
  } else {
    throw InputError(name, "",
                     "not an image lidcal can read (expected JPEG, PNG, TIFF, BMP or PNM data)");
  }
  if (info.stored_width <= 0 || info.stored_height <= 0) {
    throw InputError(name, "", "corrupt image header (zero width or height)");
  }
  const std::int64_t pixels = std::int64_t{info.stored_width} * info.stored_height;
  if (pixels > options.max_pixels) {
    throw InputError(name, "",
                     "image is " + std::to_string(info.stored_width) + "x" +
                         std::to_string(info.stored_height) + " pixels, over the limit of " +
                         std::to_string(options.max_pixels) + " pixels (--max-pixels)");
  }
  if (info.bit_depth != 8 && info.bit_depth != 16 &&
      !(info.format == ImageFormat::kPng && info.bit_depth < 8)) {
    throw InputError(name, "", "unsupported " + std::to_string(info.bit_depth) + "-bit samples");
  }
  if (info.orientation < 1 || info.orientation > 8 || !options.apply_orientation) {
    info.orientation = 1;
  }
  const bool swap = info.orientation >= 5;
  info.width = swap ? info.stored_height : info.stored_width;
  info.height = swap ? info.stored_width : info.stored_height;
  return info;
}

ImageInfo ReadImageInfo(const std::filesystem::path& path, const ImageLoadOptions& options) {
  // The whole file is read: a JPEG may carry many APP segments (XMP, ICC,
  // previews) before its frame header.
  const std::string name = path.string();
  const std::string bytes = ReadFileBytes(path, options.max_file_bytes);
  return ParseImageHeader(bytes, name, options);
}

Image DecodeImage(std::string_view bytes, const std::string& name,
                  const ImageLoadOptions& options) {
  SilenceOpenCvLogging();
  Image image;
  image.info = ParseImageHeader(bytes, name, options);
  const ImageInfo& info = image.info;
  cv::Mat decoded;
  if (info.format == ImageFormat::kJpeg) {
    decoded.create(info.stored_height, info.stored_width, info.channels == 1 ? CV_8UC1 : CV_8UC3);
    const std::string failure = DecodeJpegInto(Bytes(bytes), bytes, decoded);
    if (!failure.empty()) throw InputError(name, "", "corrupt or truncated JPEG: " + failure);
  } else {
    if (info.format == ImageFormat::kPng) {
      // A complete PNG ends with the IEND chunk; libpng would not notice a file
      // cut between chunks after the image data.
      if (bytes.find("IEND", bytes.size() > 1024 ? bytes.size() - 1024 : 0) ==
          std::string_view::npos) {
        throw InputError(name, "", "truncated PNG (no IEND chunk at the end)");
      }
    }
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                         const_cast<char*>(bytes.data()));
    try {
      decoded = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
      decoded.release();
    }
    if (decoded.empty()) {
      throw InputError(
          name, "", std::string("corrupt or truncated ") + ImageFormatName(info.format) + " data");
    }
    if (decoded.cols != info.stored_width || decoded.rows != info.stored_height) {
      throw InputError(name, "", "decoded size disagrees with the file header");
    }
  }
  // To 8-bit BGR.
  if (decoded.depth() == CV_16U) {
    decoded.convertTo(decoded, CV_8U, 255.0 / 65535.0);
  } else if (decoded.depth() != CV_8U) {
    throw InputError(name, "", "unsupported sample format (only 8- and 16-bit integers)");
  }
  switch (decoded.channels()) {
    case 1:
      cv::cvtColor(decoded, image.bgr, cv::COLOR_GRAY2BGR);
      break;
    case 3:
      image.bgr = decoded;
      break;
    case 4:
      cv::cvtColor(decoded, image.bgr, cv::COLOR_BGRA2BGR);
      break;
    default:
      throw InputError(name, "", "unsupported number of channels");
  }
  ApplyOrientation(image.bgr, info.orientation);
  return image;
}

Image LoadImage(const std::filesystem::path& path, const ImageLoadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ImageLoadOptions: " + why);
  const std::string bytes = ReadFileBytes(path, options.max_file_bytes);
  return DecodeImage(bytes, path.string(), options);
}

cv::Mat ToGrey(const Image& image) {
  cv::Mat grey;
  cv::cvtColor(image.bgr, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

}  // namespace lidcal
