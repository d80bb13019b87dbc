#include "metrolux/scene/environment.h"

#include "metrolux/math/frame.h"
#include "metrolux/util/error.h"

#include <algorithm>
#include <cmath>

namespace metrolux {

namespace {
constexpr double kPiD = 3.14159265358979323846;
// The rows' polar bounds: row y covers theta in [pi y / H, pi (y+1) / H].
double cos_theta_at(int y, int h) { return std::cos(kPiD * y / h); }
}  // namespace

Environment::Environment(Image image, float rotate_deg, float scale, const std::string& name) {
  if (image.width < 1 || image.height < 1 || image.pixels.size() != size_t(image.width) * image.height)
    fail("{}: the environment image is empty", name);
  if (!(scale >= 0) || !std::isfinite(scale)) fail("{}: the sky scale must be finite and >= 0 (got {})", name, scale);
  if (!std::isfinite(rotate_deg)) fail("{}: the sky rotation must be finite (got {})", name, rotate_deg);
  const double rot = double(rotate_deg) * kPiD / 180.0;
  cos_rot_ = static_cast<float>(std::cos(rot));
  sin_rot_ = static_cast<float>(std::sin(rot));
  for (Rgb& c : image.pixels)
    for (float* ch : {&c.r, &c.g, &c.b}) *ch = (*ch > 0 && std::isfinite(*ch)) ? *ch * scale : 0.0f;
  image_ = std::move(image);
  has_image_ = true;
  const int w = image_.width, h = image_.height;
  std::vector<double> weights(size_t(w) * h);
  Rgbd sum;
  image_power_ = 0;
  for (int y = 0; y < h; ++y) {
    const double solid = (cos_theta_at(y, h) - cos_theta_at(y + 1, h)) * 2.0 * kPiD / w;
    for (int x = 0; x < w; ++x) {
      const Rgb c = image_.at(x, y);
      const double lum = std::max(0.0f, luminance(c));
      // A texel that is coloured but of zero luminance cannot occur (positive coefficients).
      weights[size_t(y) * w + x] = lum * solid;
      image_power_ += lum * solid;
      sum += Rgbd{c.r * solid, c.g * solid, c.b * solid};
    }
  }
  texels_.build(w, h, weights);
  mean_ = (w == 1 && h == 1) ? image_.at(0, 0) : sum.to_rgb(1.0 / (4.0 * kPiD));  // uniform: exactly L
  update_power();
}

void Environment::add_sun(const Sun& sun, const std::string& name) {
  const float len = length(sun.toward);
  if (!(len > 0) || !std::isfinite(len)) fail("{}: the sun's direction must be a non-zero finite vector", name);
  for (float c : {sun.irradiance.r, sun.irradiance.g, sun.irradiance.b})
    if (!(c >= 0) || !std::isfinite(c)) fail("{}: the sun's irradiance must be finite and >= 0", name);
  if (!(sun.diameter_deg > 0 && sun.diameter_deg <= 90))
    fail("{}: the sun's angular diameter must be in (0, 90] degrees (got {})", name, sun.diameter_deg);
  Sun s = sun;
  s.toward = sun.toward / len;
  const double a = 0.5 * double(s.diameter_deg) * kPiD / 180.0;
  sun_cos_ = static_cast<float>(std::cos(a));
  sun_L_ = static_cast<float>(1.0 / (kPiD * std::sin(a) * std::sin(a)));
  sun_solid_angle_ = static_cast<float>(2.0 * kPiD * (1.0 - std::cos(a)));
  sun_ = s;
  const Rgb L = s.irradiance * sun_L_;
  mean_ = mean_ + L * (sun_solid_angle_ / (4.0f * kPi));
  update_power();
}

void Environment::update_power() {
  const double sun_power = sun_ ? double(luminance(sun_->irradiance)) * sun_L_ * sun_solid_angle_ : 0.0;
  const double image_power = texels_.empty() ? 0.0 : image_power_;
  power_ = sun_power + image_power;
  if (!(sun_power > 0))
    p_sun_ = 0;
  else if (!(image_power > 0))
    p_sun_ = 1;
  else
    p_sun_ = static_cast<float>(std::clamp(sun_power / power_, 0.05, 0.95));
}

Vec3 Environment::to_env(Vec3 d) const {  // R_y(-rotate)
  return {cos_rot_ * d.x - sin_rot_ * d.z, d.y, sin_rot_ * d.x + cos_rot_ * d.z};
}
Vec3 Environment::from_env(Vec3 d) const {  // R_y(rotate): x' = cos x + sin z, z' = -sin x + cos z
  return {cos_rot_ * d.x + sin_rot_ * d.z, d.y, -sin_rot_ * d.x + cos_rot_ * d.z};
}

std::pair<int, int> Environment::texel_of(Vec3 e) const {
  const int w = image_.width, h = image_.height;
  const float cos_t = std::clamp(e.y, -1.0f, 1.0f);
  const float theta = std::acos(cos_t);
  const float phi = std::atan2(e.x, -e.z);  // in [-pi, pi]
  float u = phi * (0.5f * kInvPi) + 0.5f, v = theta * kInvPi;
  int x = std::clamp(static_cast<int>(u * w), 0, w - 1);
  int y = std::clamp(static_cast<int>(v * h), 0, h - 1);
  return {x, y};
}

float Environment::image_pdf(int x, int y) const {
  const int w = image_.width, h = image_.height;
  const double solid = (cos_theta_at(y, h) - cos_theta_at(y + 1, h)) * 2.0 * kPiD / w;
  return solid > 0 ? static_cast<float>(texels_.pmf(x, y) / solid) : 0.0f;
}

Rgb Environment::radiance(Vec3 d) const {
  Rgb L{0.0f};
  if (has_image_) {
    const auto [x, y] = texel_of(to_env(d));
    L = image_.at(x, y);
  }
  if (sun_ && dot(d, sun_->toward) >= sun_cos_) L += sun_->irradiance * sun_L_;
  return L;
}

Vec3 Environment::sample(float u1, float u2, float& pdf_out) const {
  pdf_out = 0;
  if (black()) return {0, 1, 0};
  Vec3 d;
  if (u1 < p_sun_) {
    const float u = p_sun_ < 1 ? u1 / p_sun_ : u1;
    const float cos_t = 1.0f - u * (1.0f - sun_cos_);
    const float sin_t = std::sqrt(std::max(0.0f, 1.0f - cos_t * cos_t));
    const float phi = 2.0f * kPi * u2;
    d = Frame(sun_->toward).to_world({sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t});
  } else {
    const double u = p_sun_ > 0 ? (u1 - p_sun_) / (1.0 - p_sun_) : u1;
    const Distribution2D::Sample s = texels_.sample(std::min(u, std::nextafter(1.0, 0.0)), u2);
    const int w = image_.width, h = image_.height;
    const double c0 = cos_theta_at(s.y, h), c1 = cos_theta_at(s.y + 1, h);
    const double cos_t = c0 - s.fy * (c0 - c1);
    const double sin_t = std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
    const double phi = 2.0 * kPiD * ((s.x + s.fx) / w - 0.5);
    d = from_env(Vec3{static_cast<float>(sin_t * std::sin(phi)), static_cast<float>(cos_t),
                      static_cast<float>(-sin_t * std::cos(phi))});
  }
  d = normalize(d);
  pdf_out = pdf(d);
  return d;
}

float Environment::pdf(Vec3 d) const {
  if (black()) return 0.0f;
  float p = 0;
  if (sun_ && p_sun_ > 0 && dot(d, sun_->toward) >= sun_cos_) p += p_sun_ / sun_solid_angle_;
  if (p_sun_ < 1 && has_image_) {
    const auto [x, y] = texel_of(to_env(d));
    p += (1.0f - p_sun_) * image_pdf(x, y);
  }
  return p;
}

}  // namespace metrolux
