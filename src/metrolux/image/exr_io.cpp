// OpenEXR 3.1 through the C++ FrameBuffer API: full 32-bit float channels (not half), so that a
// write/read round trip is bit-exact.
#include "metrolux/image/formats.h"
#include "metrolux/util/atomic_file.h"
#include "metrolux/util/error.h"
#include "metrolux/util/input_file.h"
#include "metrolux/util/memory_budget.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStdIO.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <cstddef>
#include <filesystem>
#include <new>
#include <exception>

namespace metrolux {
namespace {

// Throws Error if the file is too short for the w x h data window its header claims: a
// scan-line file needs its line offset table (8 bytes per chunk), and for the compressions whose
// ratio is bounded (none 1:1, RLE at most 64:1, zlib at most ~1032:1) the raw pixel bytes must
// fit that ratio. Other compressions (PIZ, PXR24, B44, DWA) are left to the memory budget.
void check_claimed_size(const Imf::Header& header, long long w, long long h, const std::string& path) {
  std::error_code ec;
  const auto file_bytes = static_cast<long long>(std::filesystem::file_size(path, ec));
  if (ec) return;
  long long pixel_bytes = 0;
  for (auto c = header.channels().begin(); c != header.channels().end(); ++c)
    pixel_bytes += c.channel().type == Imf::HALF ? 2 : 4;
  const long long raw = w * h * pixel_bytes;
  long long ratio = 0;
  switch (header.compression()) {
    case Imf::NO_COMPRESSION:
      ratio = 1;
      break;
    case Imf::RLE_COMPRESSION:
      ratio = 64;
      break;
    case Imf::ZIPS_COMPRESSION:
    case Imf::ZIP_COMPRESSION:
      ratio = 1100;
      break;
    default:
      break;
  }
  if (ratio > 0 && raw / ratio > file_bytes)
    fail(
        "cannot read EXR '{}': the header claims a {}x{} data window ({} bytes of pixels) that a {}-byte file "
        "cannot hold (truncated or corrupt)",
        path, w, h, raw, file_bytes);
  if (!header.hasTileDescription()) {
    long long per_chunk = 1;  // scan lines per chunk (OpenEXR file layout)
    switch (header.compression()) {
      case Imf::ZIP_COMPRESSION:
      case Imf::PXR24_COMPRESSION:
        per_chunk = 16;
        break;
      case Imf::PIZ_COMPRESSION:
      case Imf::B44_COMPRESSION:
      case Imf::B44A_COMPRESSION:
      case Imf::DWAA_COMPRESSION:
        per_chunk = 32;
        break;
      case Imf::DWAB_COMPRESSION:
        per_chunk = 256;
        break;
      default:
        break;
    }
    const long long chunks = (h + per_chunk - 1) / per_chunk;
    if (chunks * 8 > file_bytes)
      fail(
          "cannot read EXR '{}': the header claims {} scan-line chunks but the file ({} bytes) cannot hold their "
          "offset table (truncated or corrupt)",
          path, chunks, file_bytes);
  }
}

}  // namespace

std::string encode_exr(const Image& image, const ImageMetadata& metadata, const std::vector<ImageLayer>& layers) {
  try {
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const auto& [name, value] : metadata) header.insert(name, Imf::StringAttribute(value));
    Imf::FrameBuffer fb;
    const size_t xs = sizeof(Rgb), ys = sizeof(Rgb) * static_cast<size_t>(image.width);
    auto add = [&](const Image& im, const std::string& prefix) {
      auto* base = const_cast<char*>(reinterpret_cast<const char*>(im.pixels.data()));
      const size_t offsets[3] = {offsetof(Rgb, r), offsetof(Rgb, g), offsetof(Rgb, b)};
      const char* channels[3] = {"R", "G", "B"};
      for (int k = 0; k < 3; ++k) {
        const std::string name = prefix + channels[k];
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
        fb.insert(name, Imf::Slice(Imf::FLOAT, base + offsets[k], xs, ys));
      }
    };
    add(image, "");
    for (const auto& layer : layers) add(layer.image, layer.name + ".");
    Imf::StdOSStream stream;
    {
      Imf::OutputFile file(stream, header);
      file.setFrameBuffer(fb);
      file.writePixels(image.height);
    }  // the destructor writes the line offset table
    return stream.str();
  } catch (const std::exception& e) {
    fail("cannot encode EXR: {}", e.what());
  }
}

void write_exr(const Image& image, const std::string& path, const ImageMetadata& metadata,
               const std::vector<ImageLayer>& layers) {
  write_file_atomically(path, encode_exr(image, metadata, layers));
}

Image read_exr(const std::string& path) {
  check_input_file(path, "EXR image");  // a regular file (never a FIFO or a device), noted as an input
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const long long w = static_cast<long long>(dw.max.x) - dw.min.x + 1;
    const long long h = static_cast<long long>(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0 || w * h > (1ll << 31)) fail("cannot read EXR '{}': bad data window {}x{}", path, w, h);
    check_claimed_size(file.header(), w, h, path);
    require_memory(static_cast<uint64_t>(w * h) * sizeof(Rgb), fmt::format("'{}': a {}x{} image", path, w, h));
    Image image(static_cast<int>(w), static_cast<int>(h));
    const Imf::ChannelList& channels = file.header().channels();
    bool has_rgb = channels.findChannel("R") || channels.findChannel("G") || channels.findChannel("B");
    bool grey = !has_rgb && channels.findChannel("Y");
    if (!has_rgb && !grey) fail("cannot read EXR '{}': no R, G, B or Y channel", path);
    char* base = reinterpret_cast<char*>(image.pixels.data());
    size_t xs = sizeof(Rgb), ys = sizeof(Rgb) * static_cast<size_t>(w);
    Imf::FrameBuffer fb;
    // Slice::Make accounts for a data window that does not start at (0, 0). Missing channels
    // are filled with 0.
    if (grey) {
      fb.insert("Y", Imf::Slice::Make(Imf::FLOAT, base + offsetof(Rgb, r), dw, xs, ys));
    } else {
      fb.insert("R", Imf::Slice::Make(Imf::FLOAT, base + offsetof(Rgb, r), dw, xs, ys, 1, 1, 0.0));
      fb.insert("G", Imf::Slice::Make(Imf::FLOAT, base + offsetof(Rgb, g), dw, xs, ys, 1, 1, 0.0));
      fb.insert("B", Imf::Slice::Make(Imf::FLOAT, base + offsetof(Rgb, b), dw, xs, ys, 1, 1, 0.0));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    if (grey)
      for (Rgb& p : image.pixels) p = Rgb(p.r);
    return image;
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    fail("cannot read EXR '{}': out of memory (the image does not fit)", path);
  } catch (const std::exception& e) {
    fail("cannot read EXR '{}': {}", path, e.what());
  }
}

}  // namespace metrolux
