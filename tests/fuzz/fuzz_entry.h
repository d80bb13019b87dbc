#pragma once
// The entry points shared by the libFuzzer targets (tests/fuzz/fuzz_*.cpp, built by the `fuzz`
// preset with clang, ASan and UBSan) and the corpus regression test of the normal suite
// (tests/cli/fuzz_corpus_test.cpp): one input goes through exactly the code a user's file or
// command line goes through. An input passes if it loads or fails with metrolux::Error; anything
// else (a crash, a sanitizer report, another exception escaping, a hang) is a finding.
//
// The loaders read files, so each input is written to a per-process temporary folder first:
//   obj       "fuzz.obj"; the input may hold an MTL part after a line "#@@MTL@@" (-> fuzz.mtl)
//   ply       "fuzz.ply"
//   gltf      "fuzz.glb" if the input starts with the GLB magic "glTF", else "fuzz.gltf"; a
//             binary part after a line "@@BIN@@" goes to "fuzz.bin"
//   json      "fuzz.json", a Metrolux JSON scene; "fuzz_mesh.obj" (a lit quad) is there to refer to
//   tungsten  "scene.json" (a Tungsten scene: "primitives" and "bsdfs"); "fuzz_mesh.obj" and
//             "fuzz_tex.png" (a 2x2 PNG) are there to refer to
//   texture   "fuzz_tex.png": the bytes of an albedo texture of a fixed Tungsten scene (image
//             decoding through stb_image)
//   exr, pfm  "fuzz.exr" / "fuzz.pfm" through read_image()
//   nodes     a glTF node hierarchy (the node walk): byte 0 gives the node count (1 + b % 64),
//             each following pair of bytes (parent, child) an edge (mod the count, so cycles,
//             shared children and deep chains all occur); every node carries the one-triangle
//             mesh, the roots are the nodes no edge points to; "nodes.gltf"
//   camera    the arguments of `metrolux render cam.json --dry-run`, where cam.json is a lit quad
//             whose "camera" object is the first line of the input verbatim (eye, target, up,
//             fov, width, height as the fuzzer writes them) and the other lines are options
//             (--eye, --fov, ...): the scene's camera checks and the command line's together
//   options   the input split at NUL bytes (or newlines if there is no NUL) into the arguments of
//             `metrolux render ARGS --dry-run`, run by cli::run (any exit code but a crash)
#include "metrolux/app/dispatch.h"
#include "metrolux/image/image.h"
#include "metrolux/scene/load.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace metrolux::fuzz {

enum class Target { obj, ply, gltf, json, tungsten, texture, exr, pfm, options, nodes, camera };

inline const char* target_name(Target t) {
  switch (t) {
    case Target::obj:
      return "obj";
    case Target::ply:
      return "ply";
    case Target::gltf:
      return "gltf";
    case Target::json:
      return "json";
    case Target::tungsten:
      return "tungsten";
    case Target::texture:
      return "texture";
    case Target::exr:
      return "exr";
    case Target::pfm:
      return "pfm";
    case Target::options:
      return "options";
    case Target::nodes:
      return "nodes";
    case Target::camera:
      return "camera";
  }
  return "?";
}

inline const std::vector<Target>& all_targets() {
  static const std::vector<Target> targets = {Target::obj,      Target::ply,     Target::gltf,  Target::json,
                                              Target::tungsten, Target::texture, Target::exr,   Target::pfm,
                                              Target::options,  Target::nodes,   Target::camera};
  return targets;
}

// A 2x2 RGB PNG (red, green, blue, white).
inline const std::string& tiny_png() {
  static const unsigned char bytes[] = {
      0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00,
      0x02, 0x00, 0x00, 0x00, 0x02, 0x08, 0x02, 0x00, 0x00, 0x00, 0xfd, 0xd4, 0x9a, 0x73, 0x00, 0x00, 0x00, 0x12, 0x49,
      0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0xf8, 0xcf, 0xc0, 0xc0, 0x00, 0xc2, 0x0c, 0xff, 0x81, 0x00, 0x00, 0x1f, 0xee,
      0x05, 0xfb, 0x0b, 0xd9, 0x68, 0x8b, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
  static const std::string png(reinterpret_cast<const char*>(bytes), sizeof bytes);
  return png;
}

inline const char* kQuadObj =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nf 1 2 3\nf 1 3 4\nf 5 6 7\n";

// The per-process folder the inputs are written to (created on first use, with the fixed
// companion files; removed at exit).
inline const std::filesystem::path& work_dir() {
  static const std::filesystem::path dir = [] {
    std::string pattern = (std::filesystem::temp_directory_path() / "metrolux_fuzz_XXXXXX").string();
    if (!mkdtemp(pattern.data())) std::abort();
    std::filesystem::path d = pattern;
    auto put = [&](const char* name, std::string_view bytes) {
      FILE* f = std::fopen((d / name).c_str(), "wb");
      if (!f) std::abort();
      std::fwrite(bytes.data(), 1, bytes.size(), f);
      std::fclose(f);
    };
    put("fuzz_mesh.obj", kQuadObj);
    put("fuzz_tex.png", tiny_png());
    static const std::string keep = d.string();
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(keep, ec);
    });
    return d;
  }();
  return dir;
}

inline std::string put_file(const char* name, std::string_view bytes) {
  const std::string path = (work_dir() / name).string();
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (!bytes.empty()) std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  return path;
}

// Splits `bytes` at the first line that is exactly `marker`: (before, after, found).
inline bool split_at_marker(std::string_view bytes, std::string_view marker, std::string_view& before,
                            std::string_view& after) {
  std::string needle(1, '\n');
  needle.append(marker);
  needle.push_back('\n');
  const size_t at = bytes.find(needle);
  if (at == std::string_view::npos) {
    before = bytes;
    after = {};
    return false;
  }
  before = bytes.substr(0, at + 1);
  after = bytes.substr(at + needle.size());
  return true;
}

inline void run_options(std::string_view bytes) {
  std::vector<std::string> args = {"metrolux", "render"};
  const char sep = bytes.find('\0') != std::string_view::npos ? '\0' : '\n';
  size_t start = 0;
  while (start <= bytes.size() && args.size() < 64) {
    size_t end = bytes.find(sep, start);
    if (end == std::string_view::npos) end = bytes.size();
    if (end > start || sep == '\0') args.emplace_back(bytes.substr(start, end - start));
    start = end + 1;
  }
  // Outputs and scenes the arguments name are taken relative to the work folder.
  args.push_back("--dry-run");
  args.push_back("--quiet");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(work_dir());
  cli::run(static_cast<int>(args.size()), argv.data());
  std::filesystem::current_path(cwd);
}

// The glTF text of the `nodes` target's input (see the header comment).
inline std::string nodes_gltf(std::string_view bytes) {
  const size_t n = bytes.empty() ? 1 : 1 + static_cast<unsigned char>(bytes[0]) % 64;
  std::vector<std::vector<size_t>> children(n);
  std::vector<bool> is_child(n, false);
  for (size_t i = 1; i + 1 < bytes.size(); i += 2) {
    const size_t parent = static_cast<unsigned char>(bytes[i]) % n,
                 child = static_cast<unsigned char>(bytes[i + 1]) % n;
    children[parent].push_back(child);
    is_child[child] = true;
  }
  std::string nodes, roots;
  for (size_t i = 0; i < n; ++i) {
    // (Appended piece by piece: g++ 12's -Wrestrict misfires on "literal" + std::string.)
    if (i) nodes += ',';
    nodes += "{\"mesh\":0,\"children\":[";
    for (size_t k = 0; k < children[i].size(); ++k) {
      if (k) nodes += ',';
      nodes += std::to_string(children[i][k]);
    }
    nodes += "]}";
    if (!is_child[i]) {
      if (!roots.empty()) roots += ',';
      roots += std::to_string(i);
    }
  }
  return R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,)"
         R"(AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],"bufferViews":[{"buffer":0,"byteLength":36}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],)"
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[)" +
         nodes + R"(],"scenes":[{"nodes":[)" + roots + "]}]}";
}

inline void run_camera(std::string_view bytes) {
  std::string_view first, rest;
  const size_t newline = bytes.find('\n');
  first = bytes.substr(0, newline);
  rest = newline == std::string_view::npos ? std::string_view{} : bytes.substr(newline + 1);
  put_file("cam.json", std::string(R"({"meshes":[{"file":"fuzz_mesh.obj"}],"emitters":[{"corner":[0,0,2],)"
                                   R"("edge1":[0,1,0],"edge2":[1,0,0],"radiance":5}],"camera":)") +
                           std::string(first) + "}");
  std::string options = "cam.json";
  if (!rest.empty()) {
    options += '\n';
    options.append(rest);
  }
  run_options(options);
}

// Runs one input through `target`. Returns true if it loaded, false if it failed with
// metrolux::Error; anything else escapes (a finding).
inline bool run_one(Target target, const uint8_t* data, size_t size) {
  log::set_level(log::Level::quiet);
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  std::string_view main_part, extra;
  try {
    switch (target) {
      case Target::obj: {
        split_at_marker(bytes, "#@@MTL@@", main_part, extra);
        put_file("fuzz.mtl", extra);
        load_scene(put_file("fuzz.obj", main_part));
        return true;
      }
      case Target::ply:
        load_scene(put_file("fuzz.ply", bytes));
        return true;
      case Target::gltf: {
        const bool glb = bytes.substr(0, 4) == "glTF";
        if (glb)
          main_part = bytes;
        else
          split_at_marker(bytes, "@@BIN@@", main_part, extra);
        put_file("fuzz.bin", extra);
        load_scene(put_file(glb ? "fuzz.glb" : "fuzz.gltf", main_part));
        return true;
      }
      case Target::json:
        load_scene(put_file("fuzz.json", bytes));
        return true;
      case Target::tungsten:
        load_scene(put_file("scene.json", bytes));
        return true;
      case Target::texture: {
        put_file("fuzz_tex2.png", bytes);
        static const std::string scene = R"({"bsdfs": [{"name": "t", "type": "lambert", "albedo": "fuzz_tex2.png"}],
          "primitives": [{"type": "mesh", "file": "fuzz_mesh.obj", "bsdf": "t"},
                         {"type": "quad", "emission": 5, "bsdf": "t"}]})";
        load_scene(put_file("texture_scene.json", scene));
        return true;
      }
      case Target::exr:
        read_image(put_file("fuzz.exr", bytes));
        return true;
      case Target::pfm:
        read_image(put_file("fuzz.pfm", bytes));
        return true;
      case Target::options:
        run_options(bytes);
        return true;
      case Target::nodes:
        load_scene(put_file("nodes.gltf", nodes_gltf(bytes)));
        return true;
      case Target::camera:
        run_camera(bytes);
        return true;
    }
  } catch (const Error&) {
    return false;
  }
  return true;
}

}  // namespace metrolux::fuzz
