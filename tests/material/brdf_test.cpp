// Brdfs (docs/DESIGN.md §2.2, §11.1): reciprocity, energy, the horizon, sample() consistency with f and
// pdf, a furnace-like check of ∫ f cos dw = rho, ∫ Δf cos dw = 0 and ∫ |Δf| cos dw = Δa.
#include "metrolux/material/brdf.h"
#include "metrolux/util/rng.h"
#include "stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace metrolux {
namespace {

Vec3 random_upper(Rng& rng) {  // uniform on H+
  float z = rng.uniform(), phi = 2 * kPi * rng.uniform(), r = std::sqrt(std::max(0.0f, 1 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

Material glossy(Rgb kd, Rgb ks, float n) {
  Material m;
  m.kd = kd;
  m.ks = ks;
  m.exponent = n;
  return m;
}

std::vector<Material> test_materials() {
  return {glossy(Rgb(0.5f), Rgb(0.0f), 1),  // diffuse
          glossy(Rgb(0.3f), Rgb(0.7f), 1),   glossy(Rgb(0.2f, 0.5f, 0.8f), Rgb(0.8f, 0.5f, 0.2f), 20),
          glossy(Rgb(0.1f), Rgb(0.9f), 500), glossy(Rgb(0.0f), Rgb(1.0f), 20),  // pure glossy
          glossy(Rgb(0.4f), Rgb(0.6f), 0)};
}

TEST(Brdfs, OneTablePerDistinctExponent) {
  Brdfs b(test_materials());
  EXPECT_EQ(b.table_count(), 4u);  // 1, 20, 500, 0 (the diffuse material's exponent 1 is unused)
  EXPECT_EQ(b.table(0), nullptr);
  ASSERT_NE(b.table(2), nullptr);
  EXPECT_EQ(b.table(2), b.table(4));
  EXPECT_EQ(b.table(3)->exponent(), 500.0f);
}

TEST(Brdfs, Reciprocity) {
  Brdfs b(test_materials());
  Rng rng(1);
  for (uint32_t m = 0; m < b.size(); ++m)
    for (int i = 0; i < 20000; ++i) {
      Vec3 wi = random_upper(rng), wo = random_upper(rng);
      EXPECT_EQ(b.f(m, wi, wo), b.f(m, wo, wi));
    }
}

TEST(Brdfs, ZeroBelowHorizon) {
  Brdfs b(test_materials());
  Rng rng(2);
  for (uint32_t m = 0; m < b.size(); ++m)
    for (int i = 0; i < 2000; ++i) {
      Vec3 up = random_upper(rng), down = random_upper(rng);
      down.z = -down.z;
      for (auto [wi, wo] : {std::pair{up, down}, std::pair{down, up}, std::pair{down, down}}) {
        EXPECT_TRUE(is_black(b.f(m, wi, wo)));
        EXPECT_TRUE(is_black(b.delta_f(m, wi, wo)));
        EXPECT_EQ(b.pdf(m, wi, wo), 0.0f);
        EXPECT_EQ(phong_lobe(b.material(m).exponent, wi, wo), 0.0f);
      }
      Brdfs::Sample s;
      EXPECT_FALSE(b.sample(m, down, rng.uniform(), rng.uniform(), rng.uniform(), s));
      EXPECT_TRUE(is_black(b.rho(m, down.z)));
      EXPECT_TRUE(is_black(b.delta_a(m, down.z)));
    }
}

TEST(Brdfs, EnergyConservedForRandomMaterials) {
  Rng rng(3);
  std::vector<Material> mats;
  for (int i = 0; i < 200; ++i) {
    Material m = glossy(Rgb(rng.uniform(), rng.uniform(), rng.uniform()),
                        Rgb(rng.uniform(), rng.uniform(), rng.uniform()), std::pow(10.0f, 4 * rng.uniform()));
    enforce_energy_conservation(m, "test");
    mats.push_back(m);
  }
  Brdfs b(mats);
  for (uint32_t m = 0; m < b.size(); ++m) {
    Rgb bound = b.material(m).kd + b.material(m).ks;
    for (int k = 1; k <= 200; ++k) {
      float c = k / 200.0f;
      Rgb rho = b.rho(m, c);
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_LE(rho[ch], bound[ch] + 1e-6f);
        EXPECT_LE(rho[ch], 1.0f + 1e-6f);
      }
    }
  }
}

TEST(Brdfs, LobePeakAndSymmetry) {
  for (float n : {0.0f, 1.0f, 50.0f, 5000.0f}) {
    Vec3 wi = normalize(Vec3{0.3f, -0.4f, 0.7f});
    EXPECT_NEAR(phong_lobe(n, wi, reflect_local(wi)), (n + 2) / (2 * kPi), 1e-4f * (n + 2));
    EXPECT_NEAR(phong_lobe_pdf_w(n, reflect_local(wi), reflect_local(wi)), (n + 1) / (2 * kPi), 1e-4f * (n + 2));
    Vec3 axis = normalize(Vec3{0.1f, 0.9f, -0.2f});
    Rng rng(uint64_t(n) + 5);
    for (int i = 0; i < 1000; ++i) {
      Vec3 w = sample_phong_lobe(n, axis, rng.uniform(), rng.uniform());
      EXPECT_NEAR(length(w), 1.0f, 1e-5f);
      EXPECT_GE(dot(w, axis), -1e-6f);
    }
  }
}

TEST(Brdfs, SampleReturnsFullBrdfAndMixturePdf) {
  Brdfs b(test_materials());
  Rng rng(4);
  for (uint32_t m = 0; m < b.size(); ++m)
    for (int i = 0; i < 5000; ++i) {
      Vec3 wi = random_upper(rng);
      Brdfs::Sample s;
      if (!b.sample(m, wi, rng.uniform(), rng.uniform(), rng.uniform(), s)) {
        EXPECT_LE(s.wo.z, 0.0f);
        EXPECT_EQ(s.pdf_w, 0.0f);
        continue;
      }
      EXPECT_GT(s.wo.z, 0.0f);
      EXPECT_NEAR(length(s.wo), 1.0f, 1e-5f);
      EXPECT_EQ(s.f, b.f(m, wi, s.wo));
      EXPECT_EQ(s.pdf_w, b.pdf(m, wi, s.wo));
      EXPECT_GT(s.pdf_w, 0.0f);
      // The mixture, spelled out (§3 step 3).
      const Material& mat = b.material(m);
      float g = b.table(m) ? b.table(m)->g(wi.z) : 0.0f;
      float lum_d = luminance(mat.kd), lum_g = b.table(m) ? luminance(mat.ks * g) : 0.0f;
      float p = lum_g / (lum_d + lum_g);
      float expected =
          (1 - p) * s.wo.z / kPi + (p > 0 ? p * phong_lobe_pdf_w(mat.exponent, reflect_local(wi), s.wo) : 0.0f);
      EXPECT_NEAR(s.pdf_w, expected, 1e-5f * expected);
    }
}

TEST(Brdfs, BlackMaterialHasNoSample) {
  Brdfs b({glossy(Rgb(0.0f), Rgb(0.0f), 10)});
  Brdfs::Sample s;
  EXPECT_FALSE(b.sample(0, Vec3{0, 0, 1}, 0.5f, 0.5f, 0.5f, s));
  EXPECT_EQ(b.pdf(0, Vec3{0, 0, 1}, Vec3{0, 0, 1}), 1.0f / kPi);  // p_glossy = 0: cosine part
}

// ---- Monte Carlo over Brdfs::sample --------------------------------------------------------------
// For each material and a few incident directions, with 200k samples each: the estimators
// f cos/pdf, Δf cos/pdf and |Δf| cos/pdf (0 for rejected samples), against rho, 0 and Δa.
// Tolerance: 4.5 standard errors plus 5e-4 (the tables' interpolation error bound).
TEST(Brdfs, FurnaceAlbedoAndDifferenceIntegrals) {
  std::vector<Material> mats = test_materials();
  Brdfs b(mats);
  Rng rng(5);
  constexpr int kN = 200000;
  for (uint32_t m = 0; m < b.size(); ++m) {
    for (int k = 0; k < 4; ++k) {
      Vec3 wi = k == 0 ? Vec3{0, 0, 1} : random_upper(rng);
      if (k == 3) wi = normalize(Vec3{wi.x, wi.y, 0.05f});  // near grazing
      metrolux::test::MeanError albedo[3], diff[3], absdiff[3];
      for (int i = 0; i < kN; ++i) {
        Brdfs::Sample s;
        Rgb f(0.0f), df(0.0f);
        float w = 0;
        if (b.sample(m, wi, rng.uniform(), rng.uniform(), rng.uniform(), s)) {
          w = s.wo.z / s.pdf_w;
          f = s.f;
          df = b.delta_f(m, wi, s.wo);
        }
        for (int ch = 0; ch < 3; ++ch) {
          albedo[ch].add(f[ch] * w);
          diff[ch].add(df[ch] * w);
          absdiff[ch].add(std::abs(df[ch]) * w);
        }
      }
      Rgb rho = b.rho(m, wi.z), da = b.delta_a(m, wi.z);
      for (int ch = 0; ch < 3; ++ch) {
        auto tol = [](const metrolux::test::MeanError& e) { return 4.5 * e.standard_error() + 5e-4; };
        EXPECT_NEAR(albedo[ch].mean(), rho[ch], tol(albedo[ch])) << "mat " << m << " wi.z " << wi.z << " ch " << ch;
        if (luminance(mats[m].kd) == 0) continue;  // without a diffuse part the samples miss Δf < 0 off the lobe
        EXPECT_NEAR(diff[ch].mean(), 0.0, tol(diff[ch])) << "mat " << m << " wi.z " << wi.z << " ch " << ch;
        EXPECT_NEAR(absdiff[ch].mean(), da[ch], tol(absdiff[ch])) << "mat " << m << " wi.z " << wi.z << " ch " << ch;
      }
    }
  }
}

}  // namespace
}  // namespace metrolux

// lobe_power against the extended-precision power: squaring (2n an integer <= 32768) within
// ~2n ulp of double relative (the bound in brdf.h), std::pow elsewhere; and in float (what the
// lobe keeps) the same value as std::pow but for a rare last-bit rounding.
TEST(Brdfs, LobePowerMatchesPow) {
  int float_differences = 0, evaluations = 0;
  for (double n : {0.0, 0.5, 1.0, 3.3, 7.5, 48.0, 128.0, 198.0, 1000.0, 5000.5, 10000.0, 16384.0, 20000.0}) {
    const double bound = (2 * n + 4) * 0x1p-52;
    for (int i = 1; i <= 4000; ++i) {
      const double x = 1.0 - std::pow(double(i) / 4000, 3.0) * 0.999;  // dense near 1
      const long double exact = std::pow(static_cast<long double>(x), static_cast<long double>(n));
      const double value = metrolux::lobe_power(x, n);
      if (exact > 1e-290L) {
        EXPECT_LE(std::abs(static_cast<long double>(value) / exact - 1), bound) << "n=" << n << " x=" << x;
      }
      float_differences += static_cast<float>(value) != static_cast<float>(std::pow(x, n));
      ++evaluations;
    }
  }
  EXPECT_LE(float_differences, evaluations / 1000);
}
