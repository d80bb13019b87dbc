// Per-scene BRDF evaluation and sampling (docs/DESIGN.md §2.2: f, rho, Δf, Δa; §2.3: choosing
// the diffuse or glossy part by luminance).
#include "metrolux/material/brdf.h"

#include "metrolux/material/phong_fit.h"
#include "metrolux/math/sampling.h"

namespace metrolux {

Brdfs::Brdfs(const std::vector<Material>& materials) : materials_(materials) {
  table_of_.assign(materials_.size(), -1);
  for (size_t m = 0; m < materials_.size(); ++m) {
    const Material& mat = materials_[m];
    if (!mat.is_glossy()) continue;
    for (size_t t = 0; t < tables_.size(); ++t)
      if (tables_[t]->exponent() == mat.exponent) table_of_[m] = static_cast<int>(t);
    if (table_of_[m] < 0) {
      table_of_[m] = static_cast<int>(tables_.size());
      tables_.push_back(std::make_unique<GlossyTable>(mat.exponent));
    }
  }
  albedo_.assign(materials_.size(), {});
  for (size_t m = 0; m < materials_.size(); ++m) {
    const Material& mat = materials_[m];
    if (mat.is_glossy() && mat.solver_albedo.size() == static_cast<size_t>(kSolverAlbedoNodes))
      albedo_[m] = mat.solver_albedo;
  }
  transmits_.assign(materials_.size(), 0);
  for (Material& mat : materials_) {
    prepare_bsdf(mat.bsdf);
    if (mat.bsdf.type == BsdfType::mixture &&
        (mat.bsdf.mix_a >= materials_.size() || mat.bsdf.mix_b >= materials_.size() ||
         materials_[mat.bsdf.mix_a].bsdf.type == BsdfType::mixture ||
         materials_[mat.bsdf.mix_b].bsdf.type == BsdfType::mixture))
      mat.bsdf.type = BsdfType::phong;  // loaders build mixtures of plain models only; never recurse
  }
  for (size_t m = 0; m < materials_.size(); ++m) {
    const BsdfParams& b = materials_[m].bsdf;
    transmits_[m] = b.type == BsdfType::mixture
                        ? (bsdf_transmits(materials_[b.mix_a].bsdf) || bsdf_transmits(materials_[b.mix_b].bsdf))
                        : bsdf_transmits(b);
  }
}

BsdfParams tinted_params(const BsdfParams& b, const AlbedoTint& t) {
  if (t.kd == Rgb(1.0f)) return b;
  BsdfParams p = b;
  p.albedo = p.albedo * t.kd;
  if (p.type == BsdfType::dielectric || p.type == BsdfType::thin_dielectric) p.transmittance = p.transmittance * t.kd;
  return p;
}

namespace {
// The modified Phong value f = kd/pi + ks lobe of material m with kd ⊙ t.kd and ks ⊙ t.ks:
// fd ⊙ t.kd + (f - fd) ⊙ t.ks with fd = kd/pi (f's glossy part is ks times a scalar lobe). f is
// 0 exactly where the directions are below the surface, and so is the result.
Rgb tinted_phong(const Material& m, Rgb f, const AlbedoTint& t) {
  if (t.identity() || is_black(f)) return f;
  const Rgb fd = m.kd * kInvPi;
  const Rgb fs = f - fd;
  return fd * t.kd + Rgb{std::max(0.0f, fs.r), std::max(0.0f, fs.g), std::max(0.0f, fs.b)} * t.ks;
}

// call(b) for an untinted point (no copy on the untextured path), else call(tinted_params(b, t)).
template <class Call>
auto with_tint(const BsdfParams& b, const AlbedoTint& t, Call call) {
  if (t.kd == Rgb(1.0f)) return call(b);
  const BsdfParams p = tinted_params(b, t);
  return call(p);
}
}  // namespace

Rgb Brdfs::eval(uint32_t mat, bool front, Vec3 wo, Vec3 wi, const AlbedoTint& tint) const {
  const BsdfParams& b = materials_[mat].bsdf;
  switch (b.type) {
    case BsdfType::phong:
      return tinted_phong(materials_[mat], f(mat, wi, wo), tint);
    case BsdfType::mixture:
      return eval(b.mix_a, front, wo, wi, tint) * b.mix_weight +
             eval(b.mix_b, front, wo, wi, tint) * (1.0f - b.mix_weight);
    default:
      return with_tint(b, tint, [&](const BsdfParams& p) { return bsdf_eval(p, front, wo, wi); });
  }
}

float Brdfs::density(uint32_t mat, bool front, Vec3 wo, Vec3 wi, const AlbedoTint& tint) const {
  const BsdfParams& b = materials_[mat].bsdf;
  switch (b.type) {
    case BsdfType::phong:
      return pdf(mat, wo, wi);  // sampling does not see the tint
    case BsdfType::mixture:
      return density(b.mix_a, front, wo, wi, tint) * b.mix_weight +
             density(b.mix_b, front, wo, wi, tint) * (1.0f - b.mix_weight);
    default:
      return with_tint(b, tint, [&](const BsdfParams& p) { return bsdf_pdf(p, front, wo, wi); });
  }
}

Rgb Brdfs::eval_density(uint32_t mat, bool front, Vec3 wo, Vec3 wi, float* pdf_w, const AlbedoTint& tint) const {
  if (materials_[mat].bsdf.type == BsdfType::phong)
    return tinted_phong(materials_[mat], f_and_pdf(mat, wi, wo, pdf_w), tint);
  *pdf_w = density(mat, front, wo, wi, tint);
  return eval(mat, front, wo, wi, tint);
}

bool Brdfs::sample_bsdf(uint32_t mat, bool front, Vec3 wo, float u_select, float u1, float u2, BsdfSample& out,
                        const AlbedoTint& tint) const {
  out = BsdfSample{};
  const BsdfParams& b = materials_[mat].bsdf;
  if (b.type == BsdfType::phong) {
    Sample s;
    if (!sample(mat, wo, u_select, u1, u2, s)) return false;
    out.wi = s.wo;
    out.f = tinted_phong(materials_[mat], s.f, tint);
    out.pdf_w = s.pdf_w;
    return true;
  }
  if (b.type != BsdfType::mixture)
    return with_tint(b, tint, [&](const BsdfParams& p) { return bsdf_sample(p, front, wo, u_select, u1, u2, out); });
  const float w = std::clamp(b.mix_weight, 0.0f, 1.0f);
  const bool first = u_select < w;
  const float u = first ? u_select / w : (u_select - w) / (1.0f - w);
  if (!sample_bsdf(first ? b.mix_a : b.mix_b, front, wo, std::min(u, 0x1.fffffep-1f), u1, u2, out, tint)) return false;
  if (out.delta) {
    const float pick = first ? w : 1.0f - w;
    out.pdf_w *= pick;
    out.f = out.f * pick;
    return out.pdf_w > 0;
  }
  out.f = eval(mat, front, wo, out.wi, tint);
  out.pdf_w = density(mat, front, wo, out.wi, tint);
  return out.pdf_w > 0;
}

Rgb Brdfs::f(uint32_t mat, Vec3 wi, Vec3 wo) const {
  if (wi.z <= 0 || wo.z <= 0) return Rgb(0.0f);
  const Material& m = materials_[mat];
  Rgb value = m.kd * kInvPi;
  if (table_of_[mat] >= 0) value += m.ks * phong_lobe(m.exponent, wi, wo);
  return value;
}

Rgb Brdfs::lobe_albedo(uint32_t mat, float cos_i) const {
  const Rgb a = interpolate_solver_albedo(albedo_[mat], cos_i) - materials_[mat].kd;
  return Rgb{std::max(0.0f, a.r), std::max(0.0f, a.g), std::max(0.0f, a.b)};
}

Rgb Brdfs::rho(uint32_t mat, float cos_i) const {
  if (cos_i <= 0) return Rgb(0.0f);
  const Material& m = materials_[mat];
  const GlossyTable* t = table(mat);
  if (t && has_solver_albedo(mat)) return interpolate_solver_albedo(albedo_[mat], cos_i);
  return t ? m.kd + m.ks * t->g(cos_i) : m.kd;
}

// With a table: A (lobe - g/pi) / g, i.e. the lobe scaled to carry A (0 where g vanishes, at
// exact grazing).
Rgb Brdfs::delta_f(uint32_t mat, Vec3 wi, Vec3 wo) const {
  const GlossyTable* t = table(mat);
  if (!t || wi.z <= 0 || wo.z <= 0) return Rgb(0.0f);
  const Material& m = materials_[mat];
  const float g = t->g(wi.z);
  if (!has_solver_albedo(mat)) return m.ks * (phong_lobe(m.exponent, wi, wo) - g * kInvPi);
  if (!(g > 0)) return Rgb(0.0f);
  return lobe_albedo(mat, wi.z) * ((phong_lobe(m.exponent, wi, wo) - g * kInvPi) / g);
}

Rgb Brdfs::delta_a(uint32_t mat, float cos_i) const {
  const GlossyTable* t = table(mat);
  if (!t || cos_i <= 0) return Rgb(0.0f);
  if (!has_solver_albedo(mat)) return materials_[mat].ks * t->h(cos_i);
  const float g = t->g(cos_i);
  return g > 0 ? lobe_albedo(mat, cos_i) * (t->h(cos_i) / g) : Rgb(0.0f);
}

float Brdfs::glossy_probability(uint32_t mat, float cos_i) const {
  const GlossyTable* t = table(mat);
  if (!t || cos_i <= 0) return 0.0f;
  const Material& m = materials_[mat];
  float glossy = luminance(m.ks) * t->g(cos_i);  // Lum is linear: Lum(ks g) = Lum(ks) g
  float total = luminance(m.kd) + glossy;
  return total > 0 ? glossy / total : 0.0f;
}

bool Brdfs::sample(uint32_t mat, Vec3 wi, float u_select, float u1, float u2, Sample& out) const {
  out = Sample{};
  if (wi.z <= 0) return false;
  const Material& m = materials_[mat];
  float p_glossy = glossy_probability(mat, wi.z);
  if (p_glossy <= 0 && !(luminance(m.kd) > 0)) return false;  // black BRDF
  if (u_select < p_glossy) {
    out.wo = sample_phong_lobe(m.exponent, reflect_local(wi), u1, u2);
  } else {
    out.wo = sample_cosine_hemisphere(u1, u2);
  }
  if (out.wo.z <= 0) return false;  // lobe sample below the horizon: absorbed
  // f and pdf share the lobe value: pdf_lobe = lobe (n+1)/(n+2) (same normalised cosine).
  float lobe = table_of_[mat] >= 0 ? phong_lobe(m.exponent, wi, out.wo) : 0.0f;
  out.pdf_w = (1.0f - p_glossy) * cosine_hemisphere_pdf_w(out.wo.z);
  if (p_glossy > 0) out.pdf_w += p_glossy * lobe * ((m.exponent + 1.0f) / (m.exponent + 2.0f));
  if (!(out.pdf_w > 0)) {
    out.pdf_w = 0;
    return false;
  }
  out.f = m.kd * kInvPi + m.ks * lobe;
  return true;
}

Rgb Brdfs::f_and_pdf(uint32_t mat, Vec3 wi, Vec3 wo, float* pdf_w) const {
  *pdf_w = 0.0f;
  if (wi.z <= 0 || wo.z <= 0) return Rgb(0.0f);
  const Material& m = materials_[mat];
  const float lobe = table_of_[mat] >= 0 ? phong_lobe(m.exponent, wi, wo) : 0.0f;  // = phong_lobe(wo, wi)
  // pdf(mat, wo, wi), as written there.
  const float p_glossy = glossy_probability(mat, wo.z);
  float value = (1.0f - p_glossy) * cosine_hemisphere_pdf_w(wi.z);
  if (p_glossy > 0) value += p_glossy * lobe * ((m.exponent + 1.0f) / (m.exponent + 2.0f));
  *pdf_w = value;
  Rgb f = m.kd * kInvPi;
  if (table_of_[mat] >= 0) f += m.ks * lobe;
  return f;
}

float Brdfs::pdf(uint32_t mat, Vec3 wi, Vec3 wo) const {
  if (wi.z <= 0 || wo.z <= 0) return 0.0f;
  float p_glossy = glossy_probability(mat, wi.z);
  float value = (1.0f - p_glossy) * cosine_hemisphere_pdf_w(wo.z);
  if (p_glossy > 0) {
    // phong_lobe_pdf_w(n, reflect(wi), wo), written as sample() computes it (bit-identical).
    float n = materials_[mat].exponent;
    value += p_glossy * phong_lobe(n, wi, wo) * ((n + 1.0f) / (n + 2.0f));
  }
  return value;
}

}  // namespace metrolux
