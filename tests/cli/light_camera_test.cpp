// `metrolux render` on bare meshes and closed scenes: --sky, --light, the no-emitter and
// facing-away messages, the framing camera placed where it sees lit surfaces, and the warning
// for a black image.
#include "run_cli.h"

#include "metrolux/image/image.h"

#include <fstream>

namespace metrolux {
namespace {

using test::run_metrolux;

std::string shared(const std::string& relative) { return std::string(METROLUX_SCENES_DIR) + "/" + relative; }

double mean_of(const Image& img) {
  double sum = 0;
  for (const Rgb& p : img.pixels) sum += luminance(p);
  return sum / static_cast<double>(img.pixels.size());
}

double lit_fraction(const Image& img) {
  size_t lit = 0;
  for (const Rgb& p : img.pixels) lit += luminance(p) > 0;
  return static_cast<double>(lit) / static_cast<double>(img.pixels.size());
}

TEST(CliLight, BunnyRendersUnderSky) {
  auto dir = test::temp_dir_for_test();
  const std::string bunny = shared("stanford_bunny/bun_zipper_res4.ply"), exr = (dir / "bunny.exr").string();
  auto none = run_metrolux({"render", bunny, "-o", exr, "--width", "8", "--height", "8"});
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("--sky"), std::string::npos) << none.err;
  EXPECT_NE(none.err.find("--light"), std::string::npos) << none.err;
  for (const char* method : {"metropolis", "path"}) {
    auto r = run_metrolux({"render", bunny, "--sky", "1,1,1", "--method", method, "--rays", "40000", "--spp", "4", "-o",
                           exr, "--width", "24", "--height", "24", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Image img = read_image(exr);
    // The background is the sky itself (exactly 1); the bunny (kd 0.75) is darker but lit.
    EXPECT_FLOAT_EQ(img.at(0, 0).g, 1.0f) << method;
    double darkest = 1;
    for (const Rgb& p : img.pixels) darkest = std::min(darkest, double(luminance(p)));
    EXPECT_LT(darkest, 0.8) << method;
    EXPECT_GT(mean_of(img), 0.5) << method;
  }
}

TEST(CliLight, QuadLightAndFacingAway) {
  auto dir = test::temp_dir_for_test();
  const std::string bunny = shared("stanford_bunny/bun_zipper_res4.ply"), exr = (dir / "q.exr").string();
  // Above the bunny (y up to 0.19), 0.3 x 0.3, facing down: E1 x E2 = (1,0,0) x (0,0,1) = -y.
  auto down = run_metrolux({"render", bunny, "--light", "-0.17,0.4,-0.15,0.3,0,0,0,0,0.3,20,20,20", "--rays", "40000",
                            "-o", exr, "--width", "16", "--height", "16", "-q"});
  ASSERT_EQ(down.exit_code, 0) << down.err;
  EXPECT_GT(mean_of(read_image(exr)), 0.0);
  auto up = run_metrolux({"render", bunny, "--light", "-0.17,0.4,-0.15,0,0,0.3,0.3,0,0,20,20,20", "--rays", "40000",
                          "-o", exr, "--width", "16", "--height", "16", "-q"});
  EXPECT_EQ(up.exit_code, 1);
  EXPECT_NE(up.err.find("faces away"), std::string::npos) << up.err;
  auto bad = run_metrolux({"render", bunny, "--light", "1,2,3", "-o", exr});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("12 numbers"), std::string::npos) << bad.err;
}

// --sky FILE (an equirectangular EXR), --sun and --light point:/spot: light a bare mesh; the
// solution itself (--preview, what a bake writes) holds the sun's and the lamp's light; bad
// values name the option and exit 2.
TEST(CliLight, EnvironmentSunAndPointLights) {
  auto dir = test::temp_dir_for_test();
  const std::string bunny = shared("stanford_bunny/bun_zipper_res4.ply"), exr = (dir / "o.exr").string();
  Image sky(16, 8, Rgb{0.2f});
  sky.at(9, 2) = Rgb{50.0f, 40.0f, 30.0f};
  const std::string sky_file = (dir / "sky.exr").string();
  write_image(sky, sky_file);
  const std::vector<std::string> small = {"--rays",  "40000", "--spp",    "2",  "-o", exr,
                                          "--width", "16",    "--height", "16", "-q"};
  auto with = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {"render", bunny});
    args.insert(args.end(), small.begin(), small.end());
    return run_metrolux(args);
  };
  for (const std::vector<std::string>& lights :
       {std::vector<std::string>{"--sky", sky_file, "--sky-rotate", "30", "--sky-scale", "2"},
        std::vector<std::string>{"--sun", "0.3,1,0.2,3"}, std::vector<std::string>{"--light", "point:0,0.4,0.3,0.05"},
        std::vector<std::string>{"--light", "spot:0,0.5,0.3,0,-1,-0.6,0.2,0.2,0.2,40,30"}}) {
    auto r = with(lights);
    ASSERT_EQ(r.exit_code, 0) << lights[0] << " " << lights[1] << ": " << r.err;
    EXPECT_GT(mean_of(read_image(exr)), 0.0) << lights[1];
    std::vector<std::string> preview = lights;
    preview.push_back("--preview");
    auto p = with(preview);
    ASSERT_EQ(p.exit_code, 0) << p.err;
    EXPECT_GT(mean_of(read_image(exr)), 0.0) << "the solution holds " << lights[1];
  }
  auto missing = with({"--sky", (dir / "missing.exr").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--sky"), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("missing.exr"), std::string::npos) << missing.err;
  auto not_image = with({"--sky", "sky.txt"});
  EXPECT_EQ(not_image.exit_code, 2);
  EXPECT_NE(not_image.err.find("--sky"), std::string::npos) << not_image.err;
  for (const char* sun : {"0,1", "0,0,0,1", "0,1,0,1,1,1,0", "0,1,0,-1"}) {
    auto bad = with({"--sun", sun});
    EXPECT_EQ(bad.exit_code, 2) << sun;
    EXPECT_NE(bad.err.find("--sun"), std::string::npos) << sun << ": " << bad.err;
  }
  for (const char* light : {"point:0,1", "spot:0,1,0,0,-1,0,1,1,1,30,40", "spot:0,1,0,0,0,0,1,1,1,30"}) {
    auto bad = with({"--light", light});
    EXPECT_EQ(bad.exit_code, 2) << light;
    EXPECT_NE(bad.err.find("--light"), std::string::npos) << light << ": " << bad.err;
  }
}

// Sky portals (docs/DESIGN.md §2.9): --portal on the window room's opening lights the room as the
// built-in window_room_portal does; bad quads and counts and a bad fallback name the option and
// exit 2, a bad JSON portal names its key (exit 1, a scene's error).
TEST(CliLight, PortalsLightTheRoomAndBadPortalsExit2) {
  auto dir = test::temp_dir_for_test();
  const std::string exr = (dir / "o.exr").string();
  const std::vector<std::string> small = {"--rays", "40000",    "--spp", "2",         "-o", exr, "--width",
                                          "16",     "--height", "12",    "--patches", "0",  "-q"};
  auto with = [&](std::string scene, std::vector<std::string> args) {
    args.insert(args.begin(), {"render", scene});
    args.insert(args.end(), small.begin(), small.end());
    return run_metrolux(args);
  };
  const std::string window = "1.2,0.9,0,2.8,0.9,0,2.8,2.1,0,1.2,2.1,0";
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--portal", window},
                                               std::vector<std::string>{"--portal", window, "--portal-fallback", "0.2"},
                                               std::vector<std::string>{"--preview"}}) {
    auto r = with(args[0] == "--preview" ? "window_room_portal" : "window_room", args);
    ASSERT_EQ(r.exit_code, 0) << args[0] << ": " << r.err;
    EXPECT_GT(mean_of(read_image(exr)), 0.0) << args[0];
  }
  const std::vector<std::pair<std::string, std::string>> bad = {{"1,2,3", "12 numbers"},
                                                                {window + ",1", "12 numbers"},
                                                                {"0,0,0,0,0,0,0,0,0,0,0,0", "degenerate"},
                                                                {"0,0,0,1,0,0,2,2,0,0,1,0", "parallelogram"},
                                                                {"0,0,0,1,0,0,1,1,0,x,1,0", "not a finite number"}};
  for (const auto& [portal, message] : bad) {
    auto r = with("window_room", {"--portal", portal});
    EXPECT_EQ(r.exit_code, 2) << portal;
    EXPECT_NE(r.err.find("--portal"), std::string::npos) << portal << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << portal << ": " << r.err;
  }
  auto fallback = with("window_room", {"--portal", window, "--portal-fallback", "1.5"});
  EXPECT_EQ(fallback.exit_code, 2);
  EXPECT_NE(fallback.err.find("--portal-fallback"), std::string::npos) << fallback.err;
  const std::string json = (dir / "scene.json").string();
  {
    std::ofstream f(json);
    f << R"({"meshes": [{"builtin": "window_room"}], "sky": [1, 1, 1],
             "portals": [[[1.2, 0.9, 0], [2.8, 0.9, 0], [2.8, 2.1, 0]]]})";
  }
  auto three = with(json, {});
  EXPECT_EQ(three.exit_code, 1);  // a scene file's error, as for every key of a scene (options: 2)
  EXPECT_NE(three.err.find("portals[0]"), std::string::npos) << three.err;
  EXPECT_NE(three.err.find("four corners"), std::string::npos) << three.err;
}

// Both tinyobjloader Cornell boxes are open toward -z and their walls face inward: the default
// view from +z sees the unlit outside of the back wall. The framing camera must see the lit
// inside instead.
TEST(CliCamera, TinyobjloaderCornellBoxesRenderLit) {
  auto dir = test::temp_dir_for_test();
  for (const char* name : {"cornell_box.obj", "cornell_box_multimaterial.obj"}) {
    const std::string exr = (dir / "box.exr").string();
    auto r = run_metrolux({"render", shared(std::string("cornell_box_tinyobjloader/") + name), "--rays", "60000",
                           "--spp", "2", "-o", exr, "--width", "24", "--height", "24"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err.find("image is black"), std::string::npos) << r.err;
    EXPECT_GT(lit_fraction(read_image(exr)), 0.3) << name;  // the box fills about half the view
  }
}

// A closed room (inward walls all round, emitter inside): the camera goes inside it.
TEST(CliCamera, ClosedRoomGetsAnInteriorCamera) {
  auto dir = test::temp_dir_for_test();
  // A 2 x 2 x 2 box of inward quads, the ceiling quad at the top emitting down.
  const std::string obj = (dir / "room.obj").string(), mtl = (dir / "room.mtl").string();
  {
    std::ofstream m(mtl);
    m << "newmtl wall\nKd 0.6 0.6 0.6\nnewmtl lamp\nKd 0 0 0\nKe 5 5 5\n";
    std::ofstream f(obj);
    f << "mtllib room.mtl\n"
         "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
         "v -0.3 0.99 -0.3\nv 0.3 0.99 -0.3\nv 0.3 0.99 0.3\nv -0.3 0.99 0.3\n"
         "usemtl wall\n"
         "f 5 6 2 1\nf 3 7 8 4\nf 4 8 5 1\nf 6 7 3 2\nf 2 3 4 1\nf 8 7 6 5\n"
         "usemtl lamp\nf 9 10 11 12\n";
  }
  const std::string exr = (dir / "room.exr").string();
  auto r = run_metrolux({"render", obj, "--rays", "60000", "--spp", "2", "-o", exr, "--width", "16", "--height", "16"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("camera: framed inside"), std::string::npos) << r.err;
  EXPECT_GT(lit_fraction(read_image(exr)), 0.9);
}

TEST(CliCamera, BlackImageIsExplained) {
  auto dir = test::temp_dir_for_test();
  const std::string exr = (dir / "black.exr").string();
  // The built-in Cornell box seen from far away, looking away from it.
  auto r = run_metrolux({"render", "cornell", "--eye=0,0,100000", "--target=0,0,200000", "--rays", "20000", "--spp",
                         "1", "-o", exr, "--width", "8", "--height", "8"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("the image is black: the camera sees no geometry"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace metrolux
