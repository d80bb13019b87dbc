// Portable Float Map (Paul Debevec's spec): "PF" (RGB) or "Pf" (grey), width height, scale
// whose sign gives the byte order (negative: little-endian), then rows of 32-bit floats from the
// BOTTOM row to the top.
#include "metrolux/image/formats.h"
#include "metrolux/util/atomic_file.h"
#include "metrolux/util/error.h"
#include "metrolux/util/input_file.h"
#include "metrolux/util/memory_budget.h"

#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <vector>

namespace metrolux {
namespace {

constexpr bool kHostLittle = std::endian::native == std::endian::little;

uint32_t byteswap32(uint32_t v) { return (v >> 24) | ((v >> 8) & 0xFF00u) | ((v << 8) & 0xFF0000u) | (v << 24); }

// Reads one whitespace-delimited header token; "" at end of file.
std::string token(std::istream& in) {
  std::string t;
  while (in && std::isspace(in.peek())) in.get();
  while (in && in.peek() != EOF && !std::isspace(in.peek())) t += char(in.get());
  return t;
}

long long parse_int(const std::string& s, const std::string& path, const char* what) {
  if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos)
    fail("malformed PFM header in '{}': bad {} '{}'", path, what, s);
  return std::stoll(s);
}

}  // namespace

std::string encode_pfm(const Image& image) {
  std::string out = fmt::format("PF\n{} {}\n-1.0\n", image.width, image.height);
  out.reserve(out.size() + image.pixels.size() * 12);
  std::vector<float> row(static_cast<size_t>(image.width) * 3);
  for (int y = image.height - 1; y >= 0; --y) {
    for (int x = 0; x < image.width; ++x) {
      const Rgb& p = image.at(x, y);
      for (int c = 0; c < 3; ++c) {
        float v = p[c];
        if constexpr (!kHostLittle) {
          uint32_t bits = byteswap32(std::bit_cast<uint32_t>(v));
          v = std::bit_cast<float>(bits);
        }
        row[static_cast<size_t>(x) * 3 + c] = v;
      }
    }
    out.append(reinterpret_cast<const char*>(row.data()), row.size() * sizeof(float));
  }
  return out;
}

void write_pfm(const Image& image, const std::string& path) { write_file_atomically(path, encode_pfm(image)); }

Image read_pfm(const std::string& path) {
  check_input_file(path, "PFM image");  // a regular file (never a FIFO or a device), noted as an input
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot open '{}' for reading", path);
  std::string magic = token(in);
  int channels = magic == "PF" ? 3 : magic == "Pf" ? 1 : 0;
  if (channels == 0) fail("malformed PFM header in '{}': expected 'PF' or 'Pf', found '{}'", path, magic.substr(0, 16));
  long long w = parse_int(token(in), path, "width");
  long long h = parse_int(token(in), path, "height");
  if (w <= 0 || h <= 0 || w * h > (1ll << 30)) fail("malformed PFM header in '{}': bad size {}x{}", path, w, h);
  std::string scale_text = token(in);
  char* end = nullptr;
  double scale = std::strtod(scale_text.c_str(), &end);
  if (scale_text.empty() || *end != '\0' || !std::isfinite(scale) || scale == 0)
    fail("malformed PFM header in '{}': bad scale '{}'", path, scale_text.substr(0, 32));
  // One whitespace character separates the header from the data; a CRLF line end (a header
  // written on Windows) counts as one, else the data would be read one byte off.
  const int separator = in.get();
  if (!std::isspace(separator)) fail("malformed PFM header in '{}': no whitespace after the scale", path);
  if (separator == '\r' && in.peek() == '\n') in.get();
  bool file_little = scale < 0;

  // The header's claim is checked against the file before anything is allocated.
  const auto data_start = in.tellg();
  in.seekg(0, std::ios::end);
  const auto file_end = in.tellg();
  in.seekg(data_start);
  const long long data_bytes = w * h * channels * 4;
  if (data_start < 0 || file_end < 0 || file_end - data_start < data_bytes)
    fail("truncated PFM '{}': the header says {}x{}x{} ({} bytes of pixel data) but the file has {}", path, w, h,
         channels, data_bytes, static_cast<long long>(file_end - data_start));
  require_memory(static_cast<uint64_t>(w * h) * sizeof(Rgb), fmt::format("'{}': a {}x{} image", path, w, h));

  Image image(static_cast<int>(w), static_cast<int>(h));
  std::vector<uint32_t> row(static_cast<size_t>(w) * channels);
  for (long long y = h - 1; y >= 0; --y) {
    in.read(reinterpret_cast<char*>(row.data()), static_cast<std::streamsize>(row.size() * 4));
    if (in.gcount() != static_cast<std::streamsize>(row.size() * 4))
      fail("truncated PFM '{}': expected {} bytes of pixel data for {}x{}x{}", path, w * h * channels * 4, w, h,
           channels);
    for (long long x = 0; x < w; ++x) {
      Rgb& p = image.at(static_cast<int>(x), static_cast<int>(y));
      for (int c = 0; c < channels; ++c) {
        uint32_t bits = row[static_cast<size_t>(x) * channels + c];
        if (file_little != kHostLittle) bits = byteswap32(bits);
        p[c] = std::bit_cast<float>(bits);
      }
      if (channels == 1) p = Rgb(p.r);
    }
  }
  return image;
}

}  // namespace metrolux
