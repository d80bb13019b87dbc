// `metrolux bench compare`: the rows and ratios it reports, finite errors, the reference cache
// (written once, then reused unchanged), and usage errors for absurd options.
#include "run_cli.h"

#include "metrolux/image/image.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <set>

namespace metrolux {
namespace {

using test::run_metrolux;

// --json: the report as JSON on stdout, the markdown tables on stderr.
std::vector<std::string> tiny_args(const std::filesystem::path& cache) {
  return {"bench", "compare", "cornell", "--width",         "16", "--height", "16",           "--times",
          "0.2",   "--rays",  "20000",   "--reference-spp", "16", "--cache",  cache.string(), "--json"};
}

TEST(CliBenchCompare, RowsRatiosAndCacheReuse) {
  const auto dir = test::temp_dir_for_test();
  const auto cache = dir / "cache";
  auto r = run_metrolux(tiny_args(cache));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("loaded from cache"), std::string::npos) << "the cache directory was empty";

  // One reference in the cache: a 16x16 linear EXR whose name says scene, size and spp.
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(cache)) files.push_back(e.path());
  ASSERT_EQ(files.size(), 1u);
  const auto ref_path = files[0];
  EXPECT_EQ(ref_path.extension(), ".exr");
  EXPECT_EQ(ref_path.filename().string().rfind("cornell-16x16-16spp-", 0), 0u) << ref_path;
  Image ref = read_image(ref_path.string());
  EXPECT_EQ(ref.width, 16);
  EXPECT_EQ(ref.height, 16);

  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["bench"], "compare");
  ASSERT_EQ(j["references"].size(), 1u);
  EXPECT_FALSE(j["references"][0]["from_cache"].get<bool>());
  EXPECT_EQ(j["references"][0]["path"].get<std::string>(), ref_path.string());

  // Equal time: metropolis, shooting, path at 0.2 s; equal rays: metropolis, shooting.
  std::set<std::pair<std::string, std::string>> seen;
  ASSERT_EQ(j["rows"].size(), 5u) << j["rows"].dump(1);
  for (const auto& row : j["rows"]) {
    const std::string method = row["method"], kind = row["budget_kind"];
    seen.insert({method, kind});
    EXPECT_EQ(row["scene"], "cornell");
    ASSERT_TRUE(row["rmse"].is_number()) << row.dump();
    ASSERT_TRUE(row["rel_mse"].is_number()) << row.dump();
    EXPECT_TRUE(std::isfinite(row["rmse"].get<double>()));
    EXPECT_GT(row["rmse"].get<double>(), 0.0) << "a short run cannot match a 16 spp reference exactly";
    EXPECT_GT(row["rel_mse"].get<double>(), 0.0);
    EXPECT_GT(row["seconds"].get<double>(), 0.0);
    EXPECT_GT(row["camera_samples"].get<long long>(), 0);
    EXPECT_GT(row["raw_mrays_per_s"].get<double>(), 0.0);
    EXPECT_GT(row["ratio_to_raw"].get<double>(), 0.0);
    EXPECT_NEAR(row["ratio_to_raw"].get<double>(),
                row["mrays_per_s"].get<double>() / row["raw_mrays_per_s"].get<double>(), 1e-9);
    if (method == "path") {
      EXPECT_GE(row["image_seconds"].get<double>(), 0.2) << "the film runs until the budget has passed";
      // Every camera sample casts its primary ray, most also shadow and bounce rays.
      EXPECT_GT(row["rays"].get<long long>(), row["camera_samples"].get<long long>());
    } else {
      EXPECT_GE(row["rays"].get<long long>(), row["steps"].get<long long>());
    }
    if (kind == "rays") {
      EXPECT_EQ(row["budget"].get<double>(), 20000.0);
      EXPECT_EQ(row["steps"].get<long long>(), 20000) << method;
    } else {
      EXPECT_EQ(row["budget"].get<double>(), 0.2);
    }
  }
  const std::set<std::pair<std::string, std::string>> expected = {
      {"metropolis", "time"}, {"shooting", "time"}, {"path", "time"}, {"metropolis", "rays"}, {"shooting", "rays"}};
  EXPECT_EQ(seen, expected);

  // Ratios: one for the time budget (both), one for the ray budget (shooting only), equal to the
  // quotients of the rows' relMSE.
  auto rel = [&](const std::string& method, const std::string& kind) {
    for (const auto& row : j["rows"])
      if (row["method"] == method && row["budget_kind"] == kind) return row["rel_mse"].get<double>();
    return std::nan("");
  };
  ASSERT_EQ(j["ratios"].size(), 2u);
  for (const auto& q : j["ratios"]) {
    const std::string kind = q["budget_kind"];
    EXPECT_NEAR(q["metropolis_over_shooting"].get<double>(), rel("metropolis", kind) / rel("shooting", kind), 1e-9);
    if (kind == "time")
      EXPECT_NEAR(q["metropolis_over_path"].get<double>(), rel("metropolis", kind) / rel("path", kind), 1e-9);
    else
      EXPECT_TRUE(q["metropolis_over_path"].is_null());
  }
  EXPECT_NE(r.err.find("| cornell | metropolis | 0.2 s |"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("relMSE metropolis / shooting"), std::string::npos) << r.err;

  // Second run: the reference comes from the cache, untouched.
  const auto mtime = std::filesystem::last_write_time(ref_path);
  const std::string md = (dir / "compare.md").string();
  auto args = tiny_args(cache);
  args.insert(args.end(), {"--markdown", md});
  r = run_metrolux(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("loaded from cache"), std::string::npos) << r.err;
  EXPECT_EQ(std::filesystem::last_write_time(ref_path), mtime);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(cache), {}), 1);
  j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["references"][0]["from_cache"].get<bool>());
  EXPECT_NE(r.err.find(test::read_text(md)), std::string::npos) << r.err;

  // Another reference spp is another cache entry.
  args = tiny_args(cache);
  args[12] = "8";  // --reference-spp 8
  ASSERT_EQ(args[11], "--reference-spp");
  r = run_metrolux(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(cache), {}), 2);
}

TEST(CliBenchCompare, AbsurdOptionsAreUsageErrors) {
  const auto dir = test::temp_dir_for_test();
  const std::string cache = (dir / "cache").string();
  const std::vector<std::vector<std::string>> bad = {{"--times", "0"},       {"--times", "1,0,4"},
                                                     {"--times", "-1"},      {"--times", "abc"},
                                                     {"--times", "1e9"},     {"--width", "0"},
                                                     {"--height", "100000"}, {"--reference-spp", "0"},
                                                     {"--rays", "0"},        {"--threads", "-1"},
                                                     {"--image-spp", "0"},   {"--image-fraction", "1"},
                                                     {"--glossy-spp", "-1"}, {"--cache", (dir / "file").string()}};
  std::ofstream(dir / "file") << "x";  // a file where the cache directory should be
  for (const auto& extra : bad) {
    std::vector<std::string> args = {"bench", "compare", "cornell", "--cache", cache, "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto r = run_metrolux(args);
    EXPECT_EQ(r.exit_code, 2) << extra[0] << " " << extra[1] << ": " << r.err;
    EXPECT_NE(r.err.find(extra[0]), std::string::npos) << r.err;
    EXPECT_LT(r.seconds, 5.0) << "rejected before any rendering";
  }
  auto r = run_metrolux({"bench", "compare", (dir / "missing.obj").string(), "--cache", cache, "-q"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("missing.obj"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace metrolux
