#include "metrolux/render/emitters.h"

#include "metrolux/math/sampling.h"
#include "metrolux/geometry/barycentric.h"

namespace metrolux {

EmitterSampler::EmitterSampler(const World& world) {
  const size_t n = world.patch_count();
  pdf_a_of_side_.assign(2 * n, 0.0f);
  std::vector<double> weights;
  double sky_area = 0;
  for (size_t p = 0; p < n; ++p) {
    const Material& m = world.material(p);
    if (world.is_sky(p)) {
      if (world.patch(p).area > 0 && std::isfinite(world.patch(p).area)) sky_area += world.patch(p).area;
      continue;
    }
    const float area = world.patch(p).area;
    if (!(area > 0) || !std::isfinite(area)) continue;
    for (bool front : {true, false}) {
      if (!m.emits_from(front)) continue;
      const double power = double(kPi) * area * luminance(world.own_emission(p, front));
      if (!(power > 0) || !std::isfinite(power)) continue;
      sides_.push_back(static_cast<uint32_t>(side_index(p, front)));
      weights.push_back(power);
    }
  }
  const Environment* env = world.environment();
  if (env && !env->black()) {
    const double power = double(kPi) * sky_area * luminance(env->mean_radiance());
    if (power > 0 && std::isfinite(power)) {
      env_ = env;
      env_item_ = sides_.size();
      sides_.push_back(UINT32_MAX);
      weights.push_back(power);
    }
  }
  lights_ = &world.point_lights();
  lights_begin_ = sides_.size();
  for (const PointLight& light : *lights_) {
    sides_.push_back(UINT32_MAX);
    weights.push_back(std::max(0.0, double(luminance(light.power()))));
  }
  distribution_.build(weights);
  if (world.textures().emission_textured()) emission_textures_ = &world.textures();
  if (env_) env_pmf_ = static_cast<float>(distribution_.pmf(env_item_));
  for (size_t k = 0; k < sides_.size(); ++k) {
    if (k == env_item_ || k >= lights_begin_) {
      side_data_.push_back({});
      continue;
    }
    const size_t patch = sides_[k] / 2;
    pdf_a_of_side_[sides_[k]] = static_cast<float>(distribution_.pmf(k) / world.patch(patch).area);
    const PatchGeometry g = world.patch(patch);
    const bool front = (sides_[k] % 2) == 0;
    side_data_.push_back(
        {g.p0, g.e1, g.e2, front ? g.normal : -g.normal, world.material(patch).Le, pdf_a_of_side_[sides_[k]]});
  }
}

EmitterSample EmitterSampler::sample(double u_select, float u1, float u2) const {
  const size_t k = distribution_.sample(u_select);
  if (k >= lights_begin_) {
    EmitterSample s;
    s.light = &(*lights_)[k - lights_begin_];
    s.point = s.light->position;
    s.pdf_w = static_cast<float>(distribution_.pmf(k));
    return s;
  }
  if (k == env_item_) {
    EmitterSample s;
    s.environment = true;
    float pdf = 0;
    s.direction = env_->sample(u1, u2, pdf);
    s.pdf_w = env_pmf_ * pdf;
    s.Le = env_->radiance(s.direction);
    return s;
  }
  const uint32_t side = sides_[k];
  const SideData& d = side_data_[k];
  auto [b1, b2] = sample_uniform_triangle(u1, u2);
  inset_barycentrics(b1, b2);
  EmitterSample s;
  s.point = d.p0 + d.e1 * b1 + d.e2 * b2;  // PatchGeometry::point
  s.normal = d.normal;
  s.Le = d.Le;
  s.pdf_a = d.pdf_a;
  s.patch = side / 2;
  if (emission_textures_) s.Le = s.Le * emission_textures_->emission_tint(s.patch, b1, b2);
  s.front = (side % 2) == 0;
  return s;
}

}  // namespace metrolux
