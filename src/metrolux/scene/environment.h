#pragma once
// The light arriving from infinitely far away (docs/DESIGN.md §2.6): a uniform sky, an
// equirectangular HDR image, a sun, or a sum of a sky and a sun. One class serves all of them:
// the uniform sky is the 1x1 image.
//
// Directions d are unit vectors from the scene toward the sky. The image (width W, height H,
// row 0 at the top) covers the sphere with +Y up: column u in [0,1) is the azimuth
// phi = 2 pi (u - 1/2), row v in [0,1) the polar angle theta = pi v, and
//     d_env = (sin theta sin phi, cos theta, -sin theta cos phi)
// (the image's centre lies toward -Z, the default camera's view). rotate_deg turns the image
// about +Y by that angle (counter-clockwise seen from above): d = R_y(rotate) d_env. Texels are
// piecewise constant in direction (nearest texel, no filtering).
//
// The sun is a disk of directions around `toward` of angular diameter `diameter_deg`
// (half-angle a) with uniform radiance L_sun = E / (pi sin^2 a), where E is the irradiance it
// gives a surface facing it (W/m^2 in scene units; Blender's and glTF's "strength" of a sun).
//
// Sampling (sample/pdf): with probability p_sun (the sun's share of the power integral
// int Lum(L) dw, held in [0.05, 0.95] when there is also a sky) a direction uniform in the sun's
// cone; else a texel by the 2D distribution of Lum(texel) times its solid angle (math/
// distribution2d.h) and a direction uniform in solid angle within it (cos theta uniform over the
// row, phi uniform over the column). pdf(d) is the density of that mixture per unit solid angle,
// so for the image alone radiance(d) / pdf(d) is constant in luminance: a 1x1 image (the uniform
// sky) is sampled uniformly over the sphere, pdf = 1 / (4 pi).
#include "metrolux/image/image.h"
#include "metrolux/math/distribution2d.h"
#include "metrolux/math/vec.h"

#include <optional>
#include <string>

namespace metrolux {

inline constexpr float kDefaultSunDiameterDeg = 0.53f;

struct Sun {
  Vec3 toward{0, 1, 0};                         // unit direction from the scene toward the sun
  Rgb irradiance{0.0f};                         // on a surface facing the sun
  float diameter_deg = kDefaultSunDiameterDeg;  // in (0, 90]
};

class Environment {
 public:
  // No sky (a sun alone, after add_sun).
  Environment() = default;
  // A uniform sky of radiance L.
  explicit Environment(Rgb L) : Environment(Image(1, 1, L), 0.0f, 1.0f) {}
  // An equirectangular image (layout above), scaled by `scale`, turned by rotate_deg. Negative
  // or non-finite texels count as 0. Throws Error naming `name` if the image is empty.
  Environment(Image image, float rotate_deg, float scale, const std::string& name = "sky");
  // Adds a sun (replacing one added before). Throws Error naming `name` if its direction is zero
  // or not finite, its irradiance negative or not finite, or its diameter outside (0, 90].
  void add_sun(const Sun& sun, const std::string& name = "--sun");

  // Radiance arriving from direction d (unit): the image's texel plus the sun's if d is in it.
  Rgb radiance(Vec3 d) const;
  // A direction from (u1, u2) in [0,1)^2 and its density per unit solid angle (> 0), or
  // pdf 0 if the environment is black.
  Vec3 sample(float u1, float u2, float& pdf) const;
  // The density sample() produces d with.
  float pdf(Vec3 d) const;

  bool black() const { return !(power_ > 0); }
  // True for a uniform sky without a sun: radiance the same from every direction.
  bool uniform() const { return has_image_ && image_.width == 1 && image_.height == 1 && !sun_; }
  // (1 / 4 pi) int L dw: the mean radiance over the sphere.
  Rgb mean_radiance() const { return mean_; }
  bool has_image() const { return has_image_; }
  const std::optional<Sun>& sun() const { return sun_; }
  float sun_radiance_scale() const { return sun_L_; }  // L_sun = irradiance * this

 private:
  Vec3 to_env(Vec3 d) const;    // world -> image frame (R_y(-rotate))
  Vec3 from_env(Vec3 d) const;  // image frame -> world
  // The texel of an image-frame direction.
  std::pair<int, int> texel_of(Vec3 d_env) const;
  // The texel's probability per unit solid angle under the image's distribution.
  float image_pdf(int x, int y) const;
  void update_power();

  bool has_image_ = false;
  Image image_;  // scaled
  float cos_rot_ = 1, sin_rot_ = 0;
  Distribution2D texels_;
  std::optional<Sun> sun_;
  float sun_cos_ = 1;          // cos of the half-angle
  float sun_L_ = 0;            // 1 / (pi sin^2 a)
  float sun_solid_angle_ = 0;  // 2 pi (1 - cos a)
  float p_sun_ = 0;
  double image_power_ = 0, power_ = 0;  // int Lum(L) dw of the image, of all
  Rgb mean_{0.0f};
};

}  // namespace metrolux
