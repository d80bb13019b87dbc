// The exact materials of material/bsdf.h: closed forms (Fresnel, GGX normalisation), white
// furnace (directional albedo <= 1, = 1 where lossless), reciprocity, and a chi-square test of
// each model's sampling against its density over the whole sphere (reflection and
// transmission), after pbrt-v4's bsdfs_test and Mitsuba's chi2 (odd resolutions, pooled bins).
#include "metrolux/material/brdf.h"
#include "metrolux/material/bsdf.h"
#include "metrolux/material/conductors.h"
#include "metrolux/material/fresnel.h"
#include "metrolux/material/microfacet.h"
#include "metrolux/material/phong_fit.h"
#include "metrolux/math/sampling.h"
#include "metrolux/util/rng.h"
#include "stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace metrolux {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

Vec3 at_angle(double degrees) {
  const double t = degrees * std::numbers::pi / 180;
  return {float(std::sin(t)), 0.0f, float(std::cos(t))};
}

Vec3 sample_cosine_hemisphere_test(Rng& rng) {
  const float u1 = rng.uniform(), u2 = rng.uniform();
  return sample_cosine_hemisphere(u1, u2);
}

BsdfParams prepared(BsdfParams p) {
  prepare_bsdf(p);
  return p;
}

BsdfParams lambert(Rgb a) {
  BsdfParams p;
  p.type = BsdfType::lambert;
  p.albedo = a;
  return p;
}
BsdfParams conductor(float alpha, const char* metal = "Au") {
  BsdfParams p;
  p.type = BsdfType::conductor;
  p.alpha = alpha;
  const auto c = named_conductor(metal);
  p.eta = c->eta;
  p.k = c->k;
  return p;
}
BsdfParams dielectric(float alpha, float ior = 1.5f) {
  BsdfParams p;
  p.type = BsdfType::dielectric;
  p.alpha = alpha;
  p.ior = ior;
  return p;
}
BsdfParams thin(float ior = 1.5f) {
  BsdfParams p;
  p.type = BsdfType::thin_dielectric;
  p.ior = ior;
  return p;
}
BsdfParams coated(float alpha, Rgb a, float ior = 1.5f) {
  BsdfParams p;
  p.type = BsdfType::coated_diffuse;
  p.alpha = alpha;
  p.albedo = a;
  p.ior = ior;
  return prepared(p);
}
BsdfParams gltf(float alpha, float metallic, float transmission, Rgb base) {
  BsdfParams p;
  p.type = BsdfType::gltf_pbr;
  p.alpha = alpha;
  p.metallic = metallic;
  p.transmission = transmission;
  p.albedo = base;
  return p;
}

// ---- closed forms ---------------------------------------------------------------------------

TEST(Fresnel, NormalIncidenceClosedForms) {
  EXPECT_NEAR(fresnel_dielectric(1.0f, 1.5f), 0.04f, 1e-6f);         // ((n-1)/(n+1))^2
  EXPECT_NEAR(fresnel_dielectric(1.0f, 1.0f / 1.5f), 0.04f, 1e-6f);  // the same from inside
  EXPECT_NEAR(fresnel_dielectric(1.0f, 1.333f), std::pow(0.333f / 2.333f, 2.0f), 1e-6f);
  EXPECT_FLOAT_EQ(fresnel_dielectric(0.0f, 1.5f), 1.0f);  // grazing: all reflected
  // Total internal reflection beyond the critical angle (sin = 1/1.5).
  EXPECT_FLOAT_EQ(fresnel_dielectric(std::cos(std::asin(1.0f / 1.5f)) - 1e-3f, 1.0f / 1.5f), 1.0f);
  EXPECT_LT(fresnel_dielectric(std::cos(std::asin(1.0f / 1.5f)) + 1e-3f, 1.0f / 1.5f), 1.0f);
  // Conductor at normal incidence: ((eta-1)^2 + k^2) / ((eta+1)^2 + k^2).
  const ComplexIor au = *named_conductor("Au");
  const Rgb r = fresnel_conductor(1.0f, au.eta, au.k);
  for (int c = 0; c < 3; ++c) {
    const float e = au.eta[c], k = au.k[c];
    EXPECT_NEAR(r[c], ((e - 1) * (e - 1) + k * k) / ((e + 1) * (e + 1) + k * k), 1e-5f);
  }
  EXPECT_GT(r.r, r.b);  // gold is yellow
  // k = 0: the conductor formula is the dielectric's.
  for (float c : {0.1f, 0.5f, 0.9f})
    EXPECT_NEAR(fresnel_conductor(c, Rgb(1.5f), Rgb(0.0f)).g, fresnel_dielectric(c, 1.5f), 1e-5f) << c;
}

TEST(Fresnel, DiffuseFresnelIdentityAndKnownValue) {
  // The hemispherical average of n = 1.5 is 0.0918 (e.g. d'Eon & Irving 2011's fit: 0.0919).
  EXPECT_NEAR(diffuse_fresnel(1.5), 0.0918, 5e-4);
  // Energy balance across the interface: 1 - Fdr(n) = n^2 (1 - Fdr(1/n)).
  for (double n : {1.2, 1.5, 2.0}) EXPECT_NEAR(1 - diffuse_fresnel(n), n * n * (1 - diffuse_fresnel(1 / n)), 2e-4) << n;
}

TEST(Ggx, DistributionAndVisibleNormalsNormalised) {
  for (float alpha : {0.05f, 0.3f, 0.8f}) {
    const Ggx ggx{alpha};
    const Vec3 wo = at_angle(60);
    auto integrate = [&](auto&& f) {  // over the hemisphere in (cos, phi), midpoint in mu^... fine grid
      const int nc = 4000, np = 64;
      double sum = 0;
      for (int i = 0; i < nc; ++i) {
        // concentrate nodes near the pole: cos = 1 - t^2
        const double t0 = double(i) / nc, t1 = double(i + 1) / nc, t = 0.5 * (t0 + t1);
        const double c = 1 - t * t, dc = 2 * t * (t1 - t0);
        const double s = std::sqrt(std::max(0.0, 1 - c * c));
        for (int j = 0; j < np; ++j) {
          const double phi = kTwoPi * (j + 0.5) / np;
          const Vec3 m{float(s * std::cos(phi)), float(s * std::sin(phi)), float(c)};
          sum += f(m) * dc * kTwoPi / np;
        }
      }
      return sum;
    };
    EXPECT_NEAR(integrate([&](Vec3 m) { return ggx.D(m) * m.z; }), 1.0, 2e-3) << alpha;
    EXPECT_NEAR(integrate([&](Vec3 m) { return ggx.visible_pdf(wo, m); }), 1.0, 2e-3) << alpha;
  }
}

// ---- white furnace ----------------------------------------------------------------------------

struct Albedo {
  Rgb reflected, transmitted;  // energy (transmission times eta^2 for a refracting dielectric)
};
Albedo furnace(const BsdfParams& p, bool front, Vec3 wo, int n = 200000, uint64_t seed = 1) {
  Rng rng(seed, 3);
  Rgbd refl, trans;
  const float eta = front ? p.ior : 1.0f / p.ior;
  for (int i = 0; i < n; ++i) {
    BsdfSample s;
    const float us = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
    if (!bsdf_sample(p, front, wo, us, u1, u2, s)) continue;
    const Rgb w = s.f * (std::abs(s.wi.z) / s.pdf_w);
    if (s.wi.z > 0)
      refl += w;
    else
      trans += p.type == BsdfType::dielectric ? w * (eta * eta) : w;
  }
  return {refl.to_rgb(1.0 / n), trans.to_rgb(1.0 / n)};
}

TEST(BsdfFurnace, LosslessModelsConserveEnergy) {
  for (double angle : {0.0, 40.0, 75.0}) {
    const Vec3 wo = at_angle(angle);
    const Albedo l = furnace(lambert(Rgb(1.0f)), true, wo);
    EXPECT_NEAR(l.reflected.g, 1.0f, 1e-6f);
    for (bool front : {true, false}) {  // smooth glass: exactly R + T = 1 (TIR inside too)
      const Albedo d = furnace(dielectric(0.0f), front, wo);
      EXPECT_NEAR(d.reflected.g + d.transmitted.g, 1.0f, 1e-5f) << angle << " front " << front;
    }
    const Albedo t = furnace(thin(), true, wo);
    EXPECT_NEAR(t.reflected.g + t.transmitted.g, 1.0f, 1e-5f) << angle;
    // A white glTF dielectric base (smooth and rough coat, opaque and half transmitting) keeps
    // all but the microfacet lobe's own loss.
    const Albedo g0 = furnace(gltf(0.0f, 0.0f, 0.5f, Rgb(1.0f)), true, wo);
    EXPECT_NEAR(g0.reflected.g + g0.transmitted.g, 1.0f, 1e-2f) << angle;
    EXPECT_LT(t.reflected.g, 0.5f);  // a window mostly transmits at these angles
    // Smooth coat over a white base: no loss (the internal reflections are summed).
    const Albedo c = furnace(coated(0.0f, Rgb(1.0f)), true, wo);
    EXPECT_NEAR(c.reflected.g, 1.0f, 1e-2f) << angle;
  }
  // Thin sheet at normal incidence: 2R/(1+R), R = 0.04 (a Monte Carlo count of reflections: 3 sigma).
  const Albedo t0 = furnace(thin(), true, at_angle(0));
  EXPECT_NEAR(t0.reflected.g, 2 * 0.04f / 1.04f, 2e-3f);
}

TEST(BsdfFurnace, RoughAndAbsorbingModelsLoseEnergyOnly) {
  const std::vector<BsdfParams> models = {conductor(0.3f),
                                          conductor(0.0f, "Cu"),
                                          dielectric(0.3f),
                                          dielectric(0.1f, 1.33f),
                                          coated(0.1f, Rgb(1.0f)),
                                          coated(0.3f, Rgb(0.6f, 0.3f, 0.1f)),
                                          gltf(0.25f, 1.0f, 0.0f, Rgb(1.0f)),
                                          gltf(0.25f, 0.0f, 0.0f, Rgb(1.0f)),
                                          gltf(0.1f, 0.0f, 1.0f, Rgb(1.0f)),
                                          gltf(0.0f, 0.0f, 0.5f, Rgb(1.0f))};
  for (size_t m = 0; m < models.size(); ++m)
    for (bool front : {true, false})
      for (double angle : {0.0, 45.0, 80.0}) {
        const Albedo a = furnace(models[m], front, at_angle(angle), 100000, m + 1);
        const Rgb sum = a.reflected + a.transmitted;
        EXPECT_LE(max_component(sum), 1.0f + 0.01f)
            << bsdf_type_name(models[m].type) << " #" << m << " front " << front << " angle " << angle;
        // Single-scattering microfacets lose a few percent at these widths seen from the air; from
        // inside glass, the microfacets' total internal reflections that leave below the horizon
        // are lost (10-25% at alpha 0.3, as in pbrt-v4's and Mitsuba's rough dielectrics).
        if (models[m].type == BsdfType::dielectric || (models[m].type == BsdfType::coated_diffuse && m == 4)) {
          const float floor = !front && models[m].type == BsdfType::dielectric ? 0.7f : angle < 60 ? 0.95f : 0.85f;
          EXPECT_GT(sum.g, floor) << "#" << m << " front " << front << " angle " << angle;
        }
      }
}

// ---- reciprocity ----------------------------------------------------------------------------

TEST(BsdfReciprocity, ReflectionSymmetricTransmissionScalesByEtaSquared) {
  Rng rng(5, 1);
  const std::vector<BsdfParams> reflectors = {lambert(Rgb(0.7f)), conductor(0.2f), coated(0.15f, Rgb(0.5f)),
                                              gltf(0.3f, 0.4f, 0.0f, Rgb(0.8f, 0.5f, 0.2f)), dielectric(0.25f)};
  for (const BsdfParams& p : reflectors)
    for (int i = 0; i < 200; ++i) {
      const Vec3 a = sample_cosine_hemisphere_test(rng), b = sample_cosine_hemisphere_test(rng);
      const Rgb f1 = bsdf_eval(p, true, a, b), f2 = bsdf_eval(p, true, b, a);
      EXPECT_NEAR(f1.g, f2.g, 1e-4f * std::max(1.0f, f1.g)) << bsdf_type_name(p.type);
    }
  // Rough glass: f(i -> o) / eta_o^2 = f(o -> i) / eta_i^2 (Veach 1997, 5.2). Viewer in air on the
  // front, light inside: the reverse has the viewer inside (back side, its frame flipped).
  const BsdfParams g = dielectric(0.3f);
  int compared = 0;
  for (int i = 0; i < 400; ++i) {
    const Vec3 wo = sample_cosine_hemisphere_test(rng);
    Vec3 wi = sample_cosine_hemisphere_test(rng);
    wi.z = -wi.z;
    const Rgb f_front = bsdf_eval(g, true, wo, wi);
    const Rgb f_back = bsdf_eval(g, false, Vec3{wi.x, wi.y, -wi.z}, Vec3{wo.x, wo.y, -wo.z});
    if (f_front.g < 1e-4f) continue;
    ++compared;
    EXPECT_NEAR(f_back.g, 1.5f * 1.5f * f_front.g, 2e-3f * f_back.g);
  }
  EXPECT_GT(compared, 50);
}

// ---- chi-square: sampling against the density ------------------------------------------------

constexpr int kCosBins = 2 * 15, kPhiBins = 31;  // over the sphere; odd phi: the lobe in a bin centre
constexpr long kChiSamples = 300000;

struct Chi2 {
  double chi2 = 0, p_value = 0;
  int dof = 0;
};

Chi2 chi2_test(const BsdfParams& p, bool front, Vec3 wo, uint64_t seed) {
  const int cells = kCosBins * kPhiBins;
  std::vector<double> observed(cells + 1, 0.0), expected(cells + 1, 0.0);  // last: delta or failed
  Rng rng(seed, 11);
  for (long i = 0; i < kChiSamples; ++i) {
    BsdfSample s;
    const float us = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
    if (!bsdf_sample(p, front, wo, us, u1, u2, s) || s.delta) {
      observed.back() += 1;
      continue;
    }
    double phi = std::atan2(double(s.wi.y), double(s.wi.x));
    if (phi < 0) phi += kTwoPi;
    const int ci = std::clamp(int((s.wi.z + 1) * 0.5 * kCosBins), 0, kCosBins - 1);
    const int pj = std::min(int(phi / kTwoPi * kPhiBins), kPhiBins - 1);
    observed[size_t(ci * kPhiBins + pj)] += 1;
  }
  double total = 0;
  constexpr int kSub = 12;  // midpoint rule per bin
  for (int ci = 0; ci < kCosBins; ++ci)
    for (int pj = 0; pj < kPhiBins; ++pj) {
      double prob = 0;
      const double c0 = -1 + 2.0 * ci / kCosBins, dc = 2.0 / kCosBins / kSub;
      const double p0 = kTwoPi * pj / kPhiBins, dp = kTwoPi / kPhiBins / kSub;
      for (int a = 0; a < kSub; ++a)
        for (int b = 0; b < kSub; ++b) {
          const double c = c0 + (a + 0.5) * dc, ph = p0 + (b + 0.5) * dp;
          const double sn = std::sqrt(std::max(0.0, 1 - c * c));
          const Vec3 wi{float(sn * std::cos(ph)), float(sn * std::sin(ph)), float(c)};
          prob += double(bsdf_pdf(p, front, wo, wi)) * dc * dp;
        }
      expected[size_t(ci * kPhiBins + pj)] = prob * kChiSamples;
      total += prob;
    }
  expected.back() = std::max(0.0, 1.0 - total) * kChiSamples;
  double pool_e = 0, pool_o = 0;
  Chi2 r;
  int used = 0;
  for (size_t k = 0; k < observed.size(); ++k) {
    if (expected[k] < 5) {
      pool_e += expected[k];
      pool_o += observed[k];
      continue;
    }
    r.chi2 += (observed[k] - expected[k]) * (observed[k] - expected[k]) / expected[k];
    ++used;
  }
  if (pool_e >= 5 || pool_o > 20) {  // a pool of rare cells (a large count there is a failure too)
    const double e = std::max(pool_e, 1.0);
    r.chi2 += (pool_o - e) * (pool_o - e) / e;
    ++used;
  }
  r.dof = used - 1;
  r.p_value = test::chi2_p_value(r.chi2, r.dof);
  return r;
}

TEST(BsdfChi2, SamplingMatchesDensity) {
  const std::vector<BsdfParams> models = {lambert(Rgb(0.5f)),
                                          conductor(0.2f),
                                          conductor(0.6f, "Cu"),
                                          dielectric(0.2f),
                                          dielectric(0.5f, 1.33f),
                                          coated(0.2f, Rgb(0.5f)),
                                          coated(0.0f, Rgb(0.8f, 0.4f, 0.2f)),  // delta coat + diffuse base
                                          gltf(0.3f, 0.5f, 0.0f, Rgb(0.8f, 0.6f, 0.3f)),
                                          gltf(0.3f, 0.0f, 0.6f, Rgb(0.9f))};
  const double alpha = test::sidak(0.01, int(models.size()) * 4);
  for (size_t m = 0; m < models.size(); ++m)
    for (bool front : {true, false})
      for (double angle : {20.0, 55.0}) {  // (70 degrees: the quadrature misses the sharp edge of
                                           // the 1.33 refraction lobe, measured: expected counts
                                           // converge to the observed ones as bins are refined)
        if (!front && models[m].type != BsdfType::dielectric) continue;
        const Chi2 r = chi2_test(models[m], front, at_angle(angle), 100 * m + uint64_t(angle));
        EXPECT_GT(r.p_value, alpha) << bsdf_type_name(models[m].type) << " #" << m << " front " << front << " angle "
                                    << angle << ": chi2 " << r.chi2 << " dof " << r.dof;
        EXPECT_GT(r.dof, 5) << "#" << m;
      }
}

TEST(BsdfChi2, DetectsAWrongDensity) {
  // The sampler of alpha 0.2 against the density of alpha 0.22.
  BsdfParams sampler = conductor(0.2f), wrong = conductor(0.22f);
  const Vec3 wo = at_angle(30);
  const Chi2 right = chi2_test(sampler, true, wo, 9);
  EXPECT_GT(right.p_value, 1e-3);
  // Sampling alpha 0.2 into the bins of alpha 0.22 must fail: compare two histograms directly.
  long diff_cells = 0;
  {
    Rng rng(9, 11);
    std::vector<double> hist(size_t(kCosBins * kPhiBins), 0.0);
    for (long i = 0; i < kChiSamples; ++i) {
      BsdfSample s;
      const float us = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
      if (!bsdf_sample(sampler, true, wo, us, u1, u2, s)) continue;
      double phi = std::atan2(double(s.wi.y), double(s.wi.x));
      if (phi < 0) phi += kTwoPi;
      const int ci = std::clamp(int((s.wi.z + 1) * 0.5 * kCosBins), 0, kCosBins - 1);
      const int pj = std::min(int(phi / kTwoPi * kPhiBins), kPhiBins - 1);
      hist[size_t(ci * kPhiBins + pj)] += 1;
    }
    double chi2 = 0;
    int used = 0;
    for (int ci = 0; ci < kCosBins; ++ci)
      for (int pj = 0; pj < kPhiBins; ++pj) {
        const double c = -1 + 2.0 * (ci + 0.5) / kCosBins, ph = kTwoPi * (pj + 0.5) / kPhiBins;
        const double sn = std::sqrt(std::max(0.0, 1 - c * c));
        const Vec3 wi{float(sn * std::cos(ph)), float(sn * std::sin(ph)), float(c)};
        const double e = double(bsdf_pdf(wrong, true, wo, wi)) * (2.0 / kCosBins) * (kTwoPi / kPhiBins) * kChiSamples;
        if (e < 50) continue;  // the lobe's centre only, where the midpoint value is accurate
        const double o = hist[size_t(ci * kPhiBins + pj)];
        chi2 += (o - e) * (o - e) / e;
        ++used;
        if (std::abs(o - e) > 4 * std::sqrt(e)) ++diff_cells;
      }
    EXPECT_LT(test::chi2_p_value(chi2, used - 1), 1e-6) << chi2 << " over " << used;
  }
  EXPECT_GT(diff_cells, 0);
}

// ---- delta lobes ------------------------------------------------------------------------------

TEST(BsdfDelta, MirrorGlassAndSheetDirections) {
  const Vec3 wo = at_angle(30);
  BsdfSample s;
  ASSERT_TRUE(bsdf_sample(conductor(0.0f), true, wo, 0.5f, 0.5f, 0.5f, s));
  EXPECT_TRUE(s.delta);
  EXPECT_NEAR(s.wi.x, -wo.x, 1e-6f);
  EXPECT_NEAR(s.wi.z, wo.z, 1e-6f);
  // Glass: refraction obeys Snell's law, sin_t = sin_i / 1.5.
  ASSERT_TRUE(bsdf_sample(dielectric(0.0f), true, wo, 0.99f, 0.5f, 0.5f, s));
  EXPECT_TRUE(s.delta);
  EXPECT_LT(s.wi.z, 0);
  EXPECT_NEAR(std::sqrt(s.wi.x * s.wi.x + s.wi.y * s.wi.y), 0.5f / 1.5f, 1e-5f);
  EXPECT_NEAR(-s.wi.x, 0.5f / 1.5f, 1e-5f);  // on the far side of the normal
  // Thin sheet: straight through.
  ASSERT_TRUE(bsdf_sample(thin(), true, wo, 0.99f, 0.5f, 0.5f, s));
  EXPECT_TRUE(s.delta);
  EXPECT_NEAR(s.wi.x, -wo.x, 1e-6f);
  EXPECT_NEAR(s.wi.z, -wo.z, 1e-6f);
  EXPECT_TRUE(bsdf_is_delta(thin()) && bsdf_is_delta(dielectric(0.0f)) && !bsdf_is_delta(dielectric(0.2f)));
  EXPECT_TRUE(bsdf_transmits(thin()) && !bsdf_transmits(conductor(0.1f)));
}

// ---- the solver's fit -------------------------------------------------------------------------

TEST(PhongFit, MatchesAlbedoAndStaysEnergyConserving) {
  const PhongFit l = fit_phong(lambert(Rgb(0.3f, 0.5f, 0.7f)));
  EXPECT_FLOAT_EQ(l.kd.b, 0.7f);
  EXPECT_FLOAT_EQ(max_component(l.ks), 0.0f);
  for (const BsdfParams& p : {coated(0.1f, Rgb(0.5f, 0.3f, 0.2f)), conductor(0.1f), conductor(0.0f, "Ag"),
                              conductor(0.1f, "VN"), dielectric(0.0f), thin()}) {
    const PhongFit f = fit_phong(p);
    for (int c = 0; c < 3; ++c) EXPECT_LE(f.kd[c] + f.ks[c], 1.0f + 1e-5f);
    // Where nothing was clamped, the fit reflects the material's energy in diffuse light: the
    // cosine-weighted means (over mu^2) of the two directional albedos agree.
    if (max_component(f.kd + f.ks) < 0.999f) {
      const GlossyTable table(f.exponent);
      double model = 0, exact = 0;
      const int n = 16;
      for (int i = 0; i < n; ++i) {
        const float c = std::sqrt((i + 0.5f) / n);
        model += luminance(f.kd + f.ks * table.g(c));
        exact += luminance(reflection_albedo(p, c, 32));
      }
      EXPECT_NEAR(model / n, exact / n, 0.01) << bsdf_type_name(p.type);
    }
  }
  // The fit's albedo error (DESIGN.md §2.4): small for the coated diffuse, whose base dominates.
  EXPECT_LT(fit_phong(coated(0.1f, Rgb(0.5f, 0.3f, 0.2f))).albedo_error, 0.2f);  // measured 0.167
  // The coat's lobe width: alpha 0.1 -> n = 2/alpha^2 - 2 = 198 (the staircase's floors).
  EXPECT_NEAR(fit_phong(coated(0.1f, Rgb(0.5f))).exponent, 198.0f, 0.5f);
  const PhongFit gold = fit_phong(conductor(0.0f, "Au"));
  EXPECT_GT(gold.ks.r, gold.ks.b + 0.2f);  // the metallic colour survives the fit
  EXPECT_LT(max_component(gold.kd), 0.02f);
}

// The table of docs/DESIGN.md §2.4 (the staircase's materials): printed, and held to it.
TEST(PhongFit, StaircaseTable) {
  struct Row {
    const char* name;
    BsdfParams p;
    float kd, ks_r, n, error;
  };
  BsdfParams al = conductor(0.1f, "Al"), vn = conductor(0.1f, "VN"), au = conductor(0.0f, "Au");
  const Row rows[] = {{"rough_plastic 0.579 a0.1", coated(0.1f, Rgb(0.578596f)), 0.326f, 0.115f, 198, 0.12f},
                      {"rough_plastic 0.579 a0.2", coated(0.2f, Rgb(0.578596f)), 0.325f, 0.095f, 48, 0.05f},
                      {"plastic 0.579", coated(0.0f, Rgb(0.578596f)), 0.325f, 0.131f, 1e4f, 0.22f},
                      {"rough_conductor VN a0.1", vn, 0.0f, 0.75f, 198, 0.31f},
                      {"conductor Au", au, 0.0f, 1.0f, 1e4f, 0.66f},
                      {"rough_conductor Al a0.1", al, 0.0f, 1.0f, 198, 0.59f},
                      {"dielectric 1.5", dielectric(0.0f), 0.0f, 0.13f, 1e4f, 0.31f},
                      {"thin sheet 1.5", thin(), 0.0f, 0.23f, 1e4f, 0.45f}};
  for (const Row& r : rows) {
    const PhongFit f = fit_phong(r.p);
    std::printf("%-26s kd %.3f %.3f %.3f  ks %.3f %.3f %.3f  n %.0f  albedo error %.3f  with the table %.3f\n", r.name,
                f.kd.r, f.kd.g, f.kd.b, f.ks.r, f.ks.g, f.ks.b, f.exponent, f.albedo_error, f.table_error);
    EXPECT_NEAR(f.kd.g, r.kd, 0.006f) << r.name;
    EXPECT_NEAR(f.ks.r, r.ks_r, 0.006f) << r.name;
    EXPECT_NEAR(f.exponent, r.n, 0.5f) << r.name;
    EXPECT_NEAR(f.albedo_error, r.error, 0.011f) << r.name;
  }
}

// The solver's reflection of a fitted material follows the exact directional albedo at every
// incidence (docs/DESIGN.md §2.4 "The albedo per incidence"), where the Phong fit alone is off by
// up to 0.5 (a metal toward grazing): Brdfs::rho against the exact albedo, the difference term
// still integrating to 0 against the cosine and delta_a its absolute albedo (lobe-sampled
// quadrature), and a Phong material untouched.
TEST(PhongFit, SolverFollowsTheExactAlbedoAtEveryIncidence) {
  for (const BsdfParams& p : {coated(0.1f, Rgb(0.578596f)), coated(0.2f, Rgb(0.5f, 0.3f, 0.2f)), conductor(0.1f, "VN"),
                              conductor(0.1f, "Al"), conductor(0.0f, "Au"), dielectric(0.0f)}) {
    Material m;
    m.bsdf = p;
    apply_phong_fit(m);
    const PhongFit fit = fit_phong(p);
    ASSERT_EQ(m.solver_albedo.size(), size_t(kSolverAlbedoNodes));
    const Brdfs brdfs(std::vector<Material>{m});
    ASSERT_TRUE(brdfs.has_solver_albedo(0));
    const GlossyTable table(m.exponent);
    for (float c : {0.03f, 0.1f, 0.25f, 0.5f, 0.75f, 1.0f}) {
      const float exact = luminance(reflection_albedo(p, c, 32));
      const float phong = luminance(m.kd + m.ks * table.g(c));
      // Within the table's interpolation error.
      EXPECT_NEAR(luminance(brdfs.rho(0, c)), exact, 0.01f + fit.table_error)
          << bsdf_type_name(p.type) << " cos " << c << " (Phong alone " << phong << ")";
    }
    for (float c : {0.15f, 0.6f}) {
      const Vec3 wi{std::sqrt(1 - c * c), 0.0f, c};
      Rng rng(5, 1);
      const int n = 200000;
      double sum = 0, abs_sum = 0;
      for (int i = 0; i < n; ++i) {  // lobe samples around the mirror direction, plus cosine samples
        const bool lobe = (i & 1) == 0;
        const float u1 = rng.uniform(), u2 = rng.uniform();
        const Vec3 w =
            lobe ? sample_phong_lobe(m.exponent, Vec3{-wi.x, -wi.y, wi.z}, u1, u2) : sample_cosine_hemisphere(u1, u2);
        if (w.z <= 0) continue;
        const double pdf = 0.5 * phong_lobe_pdf_w(m.exponent, Vec3{-wi.x, -wi.y, wi.z}, w) + 0.5 * w.z * kInvPi;
        const double d = luminance(brdfs.delta_f(0, wi, w)) * w.z / pdf;
        sum += d;
        abs_sum += std::abs(d);
      }
      const double da = luminance(brdfs.delta_a(0, c));
      EXPECT_NEAR(sum / n, 0.0, 0.01 * da + 1e-4) << bsdf_type_name(p.type) << " cos " << c;
      EXPECT_NEAR(abs_sum / n, da, 0.02 * da + 1e-4) << bsdf_type_name(p.type) << " cos " << c;
    }
  }
  Material phong;
  phong.kd = Rgb(0.3f);
  phong.ks = Rgb(0.4f);
  phong.exponent = 30.0f;
  const Brdfs brdfs(std::vector<Material>{phong});
  EXPECT_FALSE(brdfs.has_solver_albedo(0));
  EXPECT_FLOAT_EQ(brdfs.rho(0, 0.5f).g, 0.3f + 0.4f * GlossyTable(30.0f).g(0.5f));
}

// ---- Brdfs: the exact interface of the render layer --------------------------------------------

TEST(Brdfs, ExactInterfaceMatchesModelsAndMixes) {
  std::vector<Material> m(3);
  m[0].bsdf = conductor(0.2f);
  m[1].bsdf = lambert(Rgb(0.6f));
  m[2].bsdf.type = BsdfType::mixture;
  m[2].bsdf.mix_a = 0;
  m[2].bsdf.mix_b = 1;
  m[2].bsdf.mix_weight = 0.25f;
  for (Material& x : m) apply_phong_fit(x);
  const Brdfs brdfs(m);
  const Vec3 wo = at_angle(30), wi = at_angle(-20);
  const Rgb fa = brdfs.eval(0, true, wo, wi), fb = brdfs.eval(1, true, wo, wi), fm = brdfs.eval(2, true, wo, wi);
  EXPECT_NEAR(fm.g, 0.25f * fa.g + 0.75f * fb.g, 1e-6f);
  // The mixture's sampling is unbiased for its albedo: the weights' mean is the mixed albedo.
  Rng rng(3, 3);
  double mean = 0, mean_a = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    BsdfSample s;
    const float us = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
    if (brdfs.sample_bsdf(2, true, wo, us, u1, u2, s)) mean += s.f.g * std::abs(s.wi.z) / s.pdf_w;
    if (brdfs.sample_bsdf(0, true, wo, us, u1, u2, s)) mean_a += s.f.g * std::abs(s.wi.z) / s.pdf_w;
  }
  EXPECT_NEAR(mean / n, 0.25 * mean_a / n + 0.75 * 0.6, 0.01);
}

// A texture's tint (texel / mean) at a point scales an exact material's albedo: for a Lambertian
// the value is exactly albedo ⊙ tint / pi, for the coated and glTF models it is the model of
// the tinted albedo (not the untinted value times the tint: both are nonlinear in it), sampling
// under the tint estimates the tinted model's albedo, and a Phong material's kd and ks parts take
// tint.kd and tint.ks separately.
TEST(Brdfs, TextureTintScalesTheExactAlbedo) {
  std::vector<Material> m(4);
  m[0].bsdf = lambert(Rgb(0.4f));
  m[1].bsdf = coated(0.1f, Rgb(0.4f));
  m[2].bsdf = gltf(0.2f, 0.0f, 0.0f, Rgb(0.4f));
  m[3].kd = Rgb(0.3f), m[3].ks = Rgb(0.2f), m[3].exponent = 20.0f;
  for (int i = 0; i < 3; ++i) apply_phong_fit(m[size_t(i)]);
  const Brdfs brdfs(m);
  const AlbedoTint tint{Rgb{2.0f, 1.0f, 0.5f}, Rgb{0.5f}};
  const Vec3 wo = at_angle(30), wi = at_angle(-20);
  const Rgb fl = brdfs.eval(0, true, wo, wi, tint);
  EXPECT_FLOAT_EQ(fl.r, 0.8f / float(std::numbers::pi));
  EXPECT_FLOAT_EQ(fl.b, 0.2f / float(std::numbers::pi));
  for (uint32_t id : {1u, 2u}) {
    BsdfParams p = m[id].bsdf;
    prepare_bsdf(p);
    p.albedo = p.albedo * tint.kd;
    const Rgb want = bsdf_eval(p, true, wo, wi), got = brdfs.eval(id, true, wo, wi, tint);
    EXPECT_FLOAT_EQ(got.r, want.r) << id;
    EXPECT_FLOAT_EQ(got.b, want.b) << id;
    EXPECT_NE(got.r, brdfs.eval(id, true, wo, wi).r * 2.0f) << id;
  }
  // Sampling under the tint: the mean weight is the tinted Lambertian's albedo.
  Rng rng(5, 5);
  double mean_r = 0, mean_b = 0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    BsdfSample s;
    const float us = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
    if (!brdfs.sample_bsdf(0, true, wo, us, u1, u2, s, tint)) continue;
    mean_r += s.f.r * std::abs(s.wi.z) / s.pdf_w;
    mean_b += s.f.b * std::abs(s.wi.z) / s.pdf_w;
  }
  EXPECT_NEAR(mean_r / n, 0.8, 0.005);
  EXPECT_NEAR(mean_b / n, 0.2, 0.005);
  // Phong: kd/pi ⊙ tint.kd + (f - kd/pi) ⊙ tint.ks.
  const Vec3 mirror{-wo.x, -wo.y, wo.z};
  const Rgb f = brdfs.eval(3, true, wo, mirror), ft = brdfs.eval(3, true, wo, mirror, tint);
  const float fd = 0.3f / float(std::numbers::pi);
  EXPECT_NEAR(ft.r, fd * 2.0f + (f.r - fd) * 0.5f, 1e-5f);
  EXPECT_NEAR(ft.b, fd * 0.5f + (f.b - fd) * 0.5f, 1e-5f);
}

}  // namespace
}  // namespace metrolux
