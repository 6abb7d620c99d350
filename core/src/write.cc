// Outputs: atomic file writes, PNG (libpng) and float NRRD (the AOV buffer).
#include <png.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pcube/io.h"
#include "pcube/output_files.h"

namespace pcube {

Status WriteFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  auto target = ResolveOutput("output", path);
  if (!target.ok()) return target.status();
  return WriteOutputsTogether({{&target.value(), &bytes}});
}

namespace {
void PngAppend(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + length);
}
void PngFlush(png_structp) {}
}  // namespace

Result<std::vector<std::uint8_t>> EncodePng(int width, int height, const std::uint8_t* rgb, std::size_t size, PngEncoding encoding) {
  if (width < 1 || height < 1 || rgb == nullptr || size != static_cast<std::size_t>(width) * height * 3) {
    return Status::Error("PNG: image buffer does not match its size");
  }
  std::vector<std::uint8_t> encoded;
  encoded.reserve(size + size / 64 + 4096);  // deflate's worst case is a little above the raw rows
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return Status::Error("PNG: libpng initialisation failed");
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return Status::Error("PNG: encoding failed");
  }
  png_set_write_fn(png, &encoded, PngAppend, PngFlush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  if (encoding == PngEncoding::kFast) {
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(png, 1);
  }
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) {
    png_write_row(png, const_cast<png_bytep>(rgb + static_cast<std::size_t>(y) * width * 3));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return encoded;
}

Status WritePng(const std::string& path, int width, int height, const std::uint8_t* rgb, std::size_t size) {
  auto encoded = EncodePng(width, height, rgb, size);
  if (!encoded.ok()) return Status::Error(path + ": " + encoded.status().message());
  return WriteFileAtomic(path, encoded.value());
}

std::vector<std::uint8_t> NrrdFloatHeader(const std::vector<std::int64_t>& sizes,
                                          const std::vector<std::pair<std::string, std::string>>& key_values) {
  std::ostringstream h;
  h << "NRRD0004\n# written by pcube\ntype: float\ndimension: " << sizes.size() << "\nsizes:";
  for (auto s : sizes) h << ' ' << s;
  h << "\nendian: little\nencoding: raw\n";
  for (const auto& [k, v] : key_values) {
    // A key or value with a line break would end the header early (or forge fields).
    std::string line = k + ":=" + v;
    for (char& c : line)
      if (c == '\n' || c == '\r') c = ' ';
    h << line << '\n';
  }
  h << '\n';
  const std::string head = h.str();
  return {head.begin(), head.end()};
}

Status WriteNrrdFloat(const std::string& path, const std::vector<std::int64_t>& sizes, const std::vector<float>& data,
                      const std::vector<std::pair<std::string, std::string>>& key_values) {
  std::size_t count = 1;
  for (auto s : sizes) count *= static_cast<std::size_t>(s);
  if (count != data.size()) return Status::Error(path + ": AOV buffer does not match its sizes");
  std::vector<std::uint8_t> bytes = NrrdFloatHeader(sizes, key_values);
  const auto* raw = reinterpret_cast<const std::uint8_t*>(data.data());  // x86/ARM: little-endian
  bytes.insert(bytes.end(), raw, raw + data.size() * sizeof(float));
  return WriteFileAtomic(path, bytes);
}

}  // namespace pcube
