// Hostile and careless inputs by class (the README's "Bad input and faults"), end to end with
// the release binary: each case is a small file written by the test (or a FIFO, a device link, a
// sparse file) and must end in exit 1 (a file) or 2 (an option) with a message naming the file or
// option and what is wrong, no signal, in under 20 s and within a 1 GiB address space. Every case
// here crashed, hung, allocated gigabytes, was accepted with exit 0 or overwrote its input before
// (METROLUX_TEST_BINARY=<an older build> shows it).
#include "run_cli.h"

#include "metrolux/image/image.h"
#include "metrolux/util/interrupt.h"

#include <fmt/format.h>

#include <sys/stat.h>
#include <sys/wait.h>

#include <cmath>
#include <cstring>

namespace metrolux {
namespace {

namespace fs = std::filesystem;
using test::CliResult;

constexpr double kTimeLimit = 20;
constexpr uint64_t kAddressSpace = uint64_t(1) << 30;

void put(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f << bytes;
}

// Runs metrolux under the 1 GiB address-space limit and the 20 s time limit.
CliResult run_limited(const std::vector<std::string>& args) {
  test::child_address_space_limit() = kAddressSpace;
  CliResult r = test::run_metrolux_signals(args, {}, kTimeLimit);
  test::child_address_space_limit() = 0;
  return r;
}

// The result ends in exit `code` (no signal, in time) with every one of `words` in stderr.
void expect_refused(const CliResult& r, int code, const std::vector<std::string>& words) {
  EXPECT_EQ(r.signal, 0) << r.err;
  EXPECT_EQ(r.exit_code, code) << r.err;
  EXPECT_LT(r.seconds, kTimeLimit);
  for (const auto& w : words) EXPECT_NE(r.err.find(w), std::string::npos) << "'" << w << "' not in: " << r.err;
  EXPECT_EQ(r.err.find("std::"), std::string::npos) << r.err;
}

// A glTF of one mesh (primitive 0 reads accessor 0 as POSITION) from its parts' JSON text.
std::string gltf(const std::string& buffers, const std::string& views, const std::string& accessors,
                 const std::string& nodes = R"([{"mesh":0}])", const std::string& extra = "") {
  return R"({"asset":{"version":"2.0"},"buffers":)" + buffers + R"(,"bufferViews":)" + views + R"(,"accessors":)" +
         accessors + R"(,"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":)" + nodes +
         R"(,"scenes":[{"nodes":[0]}],"scene":0)" + extra + "}";
}
// 36 bytes: (0,0,0) (1,0,0) (0,1,0) as little-endian floats, base64.
const char* kTriangleBuffer =
    R"([{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}])";
const char* kView = R"([{"buffer":0,"byteOffset":0,"byteLength":36}])";
const char* kAccessor = R"([{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}])";

// A Tungsten scene: a lit quad with `camera` (a JSON object) as its camera.
std::string tungsten(const std::string& camera) {
  return R"({"bsdfs":[{"name":"w","type":"lambert","albedo":0.5}],
             "primitives":[{"type":"quad","bsdf":"w","emission":5}],"camera":)" +
         camera + "}";
}

class HostileInputs : public ::testing::Test {
 protected:
  void SetUp() override { dir = test::temp_dir_for_test(); }
  void TearDown() override { fs::remove_all(dir); }
  std::string file(const std::string& name, const std::string& bytes) {
    put(dir / name, bytes);
    return (dir / name).string();
  }
  fs::path dir;
};

// --- Crashes -------------------------------------------------------------------------------

TEST_F(HostileInputs, GltfAccessorWhoseEndWrapsPast2To64IsOverflow) {
  // byteOffset + byteStride * (count - 1) wraps to a small number that passed the bounds check.
  const std::string views = R"([{"buffer":0,"byteOffset":0,"byteLength":36,"byteStride":12}])";
  const std::string acc = R"([{"bufferView":0,"componentType":5126,"count":1537228672809129303,"type":"VEC3"}])";
  const auto r = run_limited({"render", file("wrap.gltf", gltf(kTriangleBuffer, views, acc)), "--dry-run"});
  expect_refused(r, 1, {"wrap.gltf", "accessors[0]", "overflow"});
}

TEST_F(HostileInputs, GltfAccessorCountNear2To62IsNamedNotMaxSize) {
  const std::string acc = R"([{"bufferView":0,"componentType":5126,"count":4611686018427387904,"type":"VEC3"}])";
  const auto r = run_limited({"render", file("count.gltf", gltf(kTriangleBuffer, kView, acc)), "--dry-run"});
  expect_refused(r, 1, {"count.gltf", "accessors[0]", "overflow"});
  EXPECT_EQ(r.err.find("max_size"), std::string::npos) << r.err;
}

TEST_F(HostileInputs, GltfImageWhoseBufferViewLiesOutsideItsBuffer) {
  const std::string views =
      R"([{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":100000000,"byteLength":100}])";
  const std::string extra = R"(,"images":[{"bufferView":1,"mimeType":"image/png"}])";
  const auto r = run_limited(
      {"render", file("image.gltf", gltf(kTriangleBuffer, views, kAccessor, R"([{"mesh":0}])", extra)), "--dry-run"});
  expect_refused(r, 1, {"image.gltf", "images[0]", "outside buffer 0"});
}

TEST_F(HostileInputs, GltfNodesNested50000DeepAreRefusedNotAStackOverflow) {
  std::string nodes = "[";
  for (int i = 0; i < 49999; ++i) nodes += fmt::format("{{\"children\":[{}]}},", i + 1);
  nodes += "{\"mesh\":0}]";
  const auto r =
      run_limited({"render", file("deep.gltf", gltf(kTriangleBuffer, kView, kAccessor, nodes)), "--dry-run"});
  expect_refused(r, 1, {"deep.gltf", "levels deep"});
}

// --- Hangs ---------------------------------------------------------------------------------

TEST_F(HostileInputs, SceneFileThatIsAFifoIsRefusedNotOpened) {
  ASSERT_EQ(mkfifo((dir / "pipe.obj").c_str(), 0644), 0);
  const auto r = run_limited({"render", (dir / "pipe.obj").string(), "--dry-run"});
  expect_refused(r, 1, {"pipe.obj", "FIFO"});
}

TEST_F(HostileInputs, GltfBufferUriThatIsAFifoIsRefused) {
  ASSERT_EQ(mkfifo((dir / "pipe.bin").c_str(), 0644), 0);
  const std::string buffers = R"([{"byteLength":36,"uri":"pipe.bin"}])";
  const auto r = run_limited({"render", file("fifo.gltf", gltf(buffers, kView, kAccessor)), "--dry-run"});
  expect_refused(r, 1, {"fifo.gltf", "pipe.bin", "FIFO"});
}

TEST_F(HostileInputs, GltfDagWithFanOut2Over40LevelsIsRefusedNotWalked2To40Times) {
  std::string nodes = "[";
  for (int i = 0; i < 40; ++i) nodes += fmt::format("{{\"children\":[{},{}]}},", i + 1, i + 1);
  nodes += "{\"mesh\":0}]";
  const auto r = run_limited({"render", file("dag.gltf", gltf(kTriangleBuffer, kView, kAccessor, nodes)), "--dry-run"});
  expect_refused(r, 1, {"dag.gltf", "instances", "share children"});
}

TEST_F(HostileInputs, ObjFaceOf60000VerticesIsRefusedNotTriangulatedQuadratically) {
  std::string obj;
  const int n = 60000;
  for (int i = 0; i < n; ++i) obj += fmt::format("v {} {} 0\n", std::cos(6.283185 * i / n), std::sin(6.283185 * i / n));
  obj += "f";
  for (int i = 1; i <= n; ++i) obj += fmt::format(" {}", i);
  obj += "\n";
  const auto r = run_limited({"render", file("polygon.obj", obj), "--dry-run"});
  expect_refused(r, 1, {"polygon.obj", "60000 vertices", "refused"});
}

// --- Gigabytes from tiny or endless inputs --------------------------------------------------

TEST_F(HostileInputs, SceneMtlAndTextureNamingDevZeroAreRefusedByName) {
  fs::create_symlink("/dev/zero", dir / "zero.obj");
  expect_refused(run_limited({"render", (dir / "zero.obj").string(), "--dry-run"}), 1, {"zero.obj", "device"});

  fs::create_symlink("/dev/zero", dir / "zero.mtl");
  const std::string obj = file("mtl.obj", "mtllib zero.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  expect_refused(run_limited({"render", obj, "--dry-run"}), 1, {"mtl.obj", "zero.mtl", "device"});

  fs::create_symlink("/dev/zero", dir / "zero.png");
  const std::string scene = file("tex.json", R"({"bsdfs":[{"name":"t","type":"lambert","albedo":"zero.png"}],
      "primitives":[{"type":"quad","bsdf":"t","emission":5}]})");
  expect_refused(run_limited({"render", scene, "--dry-run"}), 1, {"zero.png", "device"});
}

TEST_F(HostileInputs, GltfBufferOf44BytesNamingA2GBFileIsNotRead) {
  { std::ofstream f(dir / "big.bin", std::ios::binary); }
  fs::resize_file(dir / "big.bin", uint64_t(2500) * 1000 * 1000);  // sparse: no disk used
  const std::string buffers = R"([{"byteLength":44,"uri":"big.bin"}])";
  const auto r = run_limited({"render", file("big.gltf", gltf(buffers, kView, kAccessor)), "--dry-run"});
  expect_refused(r, 1, {"big.gltf", "big.bin", "limit of 44 bytes"});
}

// A 68-byte PNG whose header claims 30000x30000 RGB pixels.
std::string huge_claim_png() {
  const unsigned char bytes[] = {0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48,
                                 0x44, 0x52, 0x00, 0x00, 0x75, 0x30, 0x00, 0x00, 0x75, 0x30, 0x08, 0x02, 0x00, 0x00,
                                 0x00, 0xe9, 0x45, 0x6f, 0xed, 0x00, 0x00, 0x00, 0x0b, 0x49, 0x44, 0x41, 0x54, 0x78,
                                 0x9c, 0x63, 0x60, 0x80, 0x01, 0x00, 0x00, 0x0a, 0x00, 0x01, 0x7f, 0x80, 0x74, 0x5e,
                                 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
  return std::string(reinterpret_cast<const char*>(bytes), sizeof bytes);
}

TEST_F(HostileInputs, PngClaiming30000SquaredIsRefusedBeforeAllocating) {
  const std::string png = file("claim.png", huge_claim_png());
  expect_refused(run_limited({"convert", png, (dir / "out.pfm").string()}), 1,
                 {"claim.png", "30000x30000", "cannot hold"});
  EXPECT_FALSE(fs::exists(dir / "out.pfm"));
}

// --- Nonsense accepted, exit 0 ---------------------------------------------------------------

TEST_F(HostileInputs, ObjIndexBeyond2To32IsOverflowNotVertex3) {
  const std::string obj = file("index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4294967299\n");
  expect_refused(run_limited({"render", obj, "--dry-run"}), 1, {"index.obj:4", "4294967299", "overflow"});
}

TEST_F(HostileInputs, CameraWidthOf2To32Plus16IsNot16) {
  const std::string json = file("cam.json", R"({"meshes":[{"builtin":"cornell"}],
      "camera":{"eye":[0,0,5],"target":[0,0,0],"width":4294967312,"height":64}})");
  expect_refused(run_limited({"render", json, "--dry-run"}), 1, {"cam.json", "camera.width", "4294967312"});
  const std::string tung = file("tung.json", tungsten(R"({"resolution":[4294967312,64]})"));
  expect_refused(run_limited({"render", tung, "--dry-run"}), 1, {"tung.json", "camera.resolution", "4294967312"});
}

TEST_F(HostileInputs, HorizontalFovOf1e300IsRefused) {
  const std::string tung = file("fov.json", tungsten(R"({"fov":1e300,"resolution":64})"));
  expect_refused(run_limited({"render", tung, "--dry-run"}), 1, {"fov.json", "camera.fov"});
  const std::string json = file("fov2.json", R"({"meshes":[{"builtin":"cornell"}],
      "camera":{"eye":[0,0,5],"target":[0,0,0],"fov":180}})");
  expect_refused(run_limited({"render", json, "--dry-run"}), 1, {"fov2.json", "camera.fov"});
}

TEST_F(HostileInputs, EyeFiniteAsADoubleButInfiniteAsAFloatIsAnOptionError) {
  expect_refused(run_limited({"render", "cornell", "--eye", "1e39,0,0", "--dry-run"}), 2, {"--eye", "1e39", "float"});
  // Finite coordinates whose difference overflows a float.
  expect_refused(run_limited({"render", "cornell", "--eye", "3e38,0,0", "--target", "-3e38,0,0", "--dry-run"}), 2,
                 {"--eye/--target", "overflow"});
}

TEST_F(HostileInputs, JsonExponentAndRadianceBeyondFloatAreRefused) {
  const std::string exponent = file("exp.json", R"({"meshes":[{"builtin":"cornell"}],
      "materials":{"white":{"exponent":3e38}}})");
  expect_refused(run_limited({"render", exponent, "--dry-run"}), 1, {"exp.json", "exponent", "3e+38"});
  const std::string radiance = file("le.json", R"({"meshes":[{"builtin":"cornell"}],
      "emitters":[{"corner":[0,1,0],"edge1":[1,0,0],"edge2":[0,0,1],"radiance":1e39}]})");
  expect_refused(run_limited({"render", radiance, "--dry-run"}), 1, {"le.json", "emitters[0].radiance", "overflow"});
  // Finite as a float, but its power (pi x radiance x area) overflows in the solver: reported
  // as overflow, not as "no patch carries power".
  const std::string power = file("power.json", R"({"meshes":[{"builtin":"cornell"}],
      "emitters":[{"corner":[0,1,0],"edge1":[1,0,0],"edge2":[0,0,1],"radiance":3e38}]})");
  const auto r = run_limited({"render", power, "--dry-run"});
  expect_refused(r, 1, {"power.json", "emitters[0]", "overflow"});
  EXPECT_EQ(r.err.find("no patch carries power"), std::string::npos) << r.err;
}

TEST_F(HostileInputs, PfmWhoseHeaderEndsInCrlfIsReadExactly) {
  float values[3] = {1.5f, 2.5f, -3.25f};
  const std::string data(reinterpret_cast<const char*>(values), sizeof values);
  const std::string crlf = file("crlf.pfm", "PF\r\n1 1\r\n-1.0\r\n" + data);
  const Image image = read_image(crlf);
  ASSERT_EQ(image.width, 1);
  EXPECT_EQ(image.pixels[0].r, 1.5f);
  EXPECT_EQ(image.pixels[0].g, 2.5f);
  EXPECT_EQ(image.pixels[0].b, -3.25f);
}

// --- Outputs that destroy inputs -------------------------------------------------------------

TEST_F(HostileInputs, NoCommandOverwritesItsInput) {
  const std::string ply = file("b.ply",
                               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                               "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                               "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const std::string before = test::read_text(ply);
  expect_refused(run_limited({"render", ply, "--bake", ply, "--no-image", "--sky", "1"}), 2,
                 {"--bake", "b.ply", "input"});
  expect_refused(run_limited({"bake", ply, ply, "--sky", "1"}), 2, {"--bake", "b.ply", "input"});
  // Another spelling and a symbolic link are the same file.
  fs::create_symlink(ply, dir / "link.ply");
  expect_refused(run_limited({"bake", ply, (dir / "link.ply").string(), "--sky", "1"}), 2, {"link.ply", "b.ply"});
  EXPECT_EQ(test::read_text(ply), before);

  const std::string json = file("scene.json", R"({"meshes":[{"builtin":"cornell"}]})");
  expect_refused(run_limited({"render", json, "--stats", json, "--dry-run"}), 2, {"--stats", "scene.json", "input"});

  // An input found while loading: a Tungsten scene's texture as the image output.
  file("tex.png", test::read_text(test::source_dir() + "/tests/fuzz/corpus/texture/rgb_2x2.png"));
  const std::string textured = file("textured.json", R"({"bsdfs":[{"name":"t","type":"lambert","albedo":"tex.png"}],
      "primitives":[{"type":"quad","bsdf":"t","emission":5}]})");
  const std::string png_before = test::read_text(dir / "tex.png");
  expect_refused(run_limited({"render", textured, "-o", (dir / "tex.png").string(), "--dry-run"}), 2,
                 {"-o/--output", "tex.png", "input"});
  EXPECT_EQ(test::read_text(dir / "tex.png"), png_before);

  const std::string pfm = file("a.pfm", "PF\n1 1\n-1.0\n" + std::string(12, '\0'));
  expect_refused(run_limited({"compare", pfm, pfm, "--error-image", pfm}), 2, {"--error-image", "a.pfm", "input"});
  expect_refused(run_limited({"convert", pfm, pfm}), 2, {"OUT", "a.pfm", "input"});
}

// --- Messages --------------------------------------------------------------------------------

TEST_F(HostileInputs, SceneCameraErrorsNameTheFileNotOptions) {
  const std::string tung = file("same.json", tungsten(R"({"transform":{"position":[1,2,3],"look_at":[1,2,3]}})"));
  const auto r = run_limited({"render", tung, "--dry-run"});
  expect_refused(r, 1, {"same.json", "camera", "same point"});
  EXPECT_EQ(r.err.find("--eye"), std::string::npos) << r.err;
}

// --- Signals during loading ------------------------------------------------------------------

// SIGTERM while a 10 MB OBJ loads (or its world is built): the process ends by that signal at
// once, writing nothing (before: loading went on for ~20 s under load, then an image was written).
TEST_F(HostileInputs, SigtermWhileLoadingEndsTheProcessPromptly) {
  std::string obj;
  for (long long i = 0; i < 300000; ++i)
    obj += fmt::format("v {} {} {}\n", (i * 7919) % 1000, (i * 104729) % 997, i % 991);
  for (int i = 1; i + 2 <= 300000; i += 3) obj += fmt::format("f {} {} {}\n", i, i + 1, i + 2);
  const std::string path = file("many.obj", obj);
  const std::string out = (dir / "out.png").string();
  double signalled = 0;
  const CliResult r = test::run_metrolux_signals(
      {"render", path, "--sky", "1", "--patches", "2000", "-o", out, "--spp", "1", "--width", "32", "--height", "32"},
      // When the loader has warned of the file's degenerate triangles: surely loading, whatever
      // the machine's load (a fixed delay could land before start-up under load).
      {{0.0, SIGTERM, "", "dropped"}}, 120, &signalled);
  EXPECT_EQ(r.signal, SIGTERM) << r.err;
  EXPECT_LT(r.seconds - signalled, 2.0) << r.err;
  EXPECT_NE(r.err.find("interrupted while loading"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// While a LoadingPhase is alive the first SIGTERM ends the process by that signal (nothing is
// done that could be written); outside one it only sets the interrupt flag, and a LoadingPhase
// that starts after it ends the process then.
TEST(LoadingPhase, FirstSignalWhileLoadingEndsTheProcess) {
  const pid_t child = fork();
  if (child == 0) {
    install_interrupt_handler();
    const LoadingPhase loading;
    raise(SIGTERM);
    _exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;

  const pid_t after = fork();
  if (after == 0) {
    install_interrupt_handler();
    raise(SIGTERM);
    _exit(interrupt_requested() ? 3 : 4);
  }
  ASSERT_EQ(waitpid(after, &status, 0), after);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 3) << status;

  // A signal between two loading steps sets the flag; the next LoadingPhase ends the process.
  const pid_t between = fork();
  if (between == 0) {
    install_interrupt_handler();
    raise(SIGTERM);
    if (!interrupt_requested()) _exit(4);
    const LoadingPhase next;
    _exit(5);  // not reached
  }
  ASSERT_EQ(waitpid(between, &status, 0), between);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
}

}  // namespace
}  // namespace metrolux
