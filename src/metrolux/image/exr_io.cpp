// OpenEXR 3.1 through the C++ FrameBuffer API: full 32-bit float channels (not half), so that a
// write/read round trip is bit-exact.
#include "metrolux/image/formats.h"
#include "metrolux/util/error.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <cstddef>
#include <exception>

namespace metrolux {

void write_exr(const Image& image, const std::string& path, const ImageMetadata& metadata,
               const std::vector<ImageLayer>& layers) {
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
    Imf::OutputFile file(path.c_str(), header);
    file.setFrameBuffer(fb);
    file.writePixels(image.height);
  } catch (const std::exception& e) {
    fail("cannot write EXR '{}': {}", path, e.what());
  }
}

Image read_exr(const std::string& path) {
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const long long w = static_cast<long long>(dw.max.x) - dw.min.x + 1;
    const long long h = static_cast<long long>(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0 || w * h > (1ll << 31)) fail("cannot read EXR '{}': bad data window {}x{}", path, w, h);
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
  } catch (const std::exception& e) {
    fail("cannot read EXR '{}': {}", path, e.what());
  }
}

}  // namespace metrolux
