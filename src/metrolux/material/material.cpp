#include "metrolux/material/material.h"

#include "metrolux/util/log.h"

namespace metrolux {

void offset_texture_ids(Material& m, int32_t offset) {
  for (TextureRef* r : {&m.kd_map, &m.ks_map, &m.Le_map, &m.alpha_map})
    if (r->valid()) r->id += offset;
}

bool enforce_energy_conservation(Material& m, const std::string& where) {
  bool changed = false;
  auto sanitize = [&](float& v) {
    if (!std::isfinite(v) || v < 0) {
      v = 0;
      changed = true;
    }
  };
  for (int c = 0; c < 3; ++c) {
    sanitize(m.kd[c]);
    sanitize(m.ks[c]);
    sanitize(m.Le[c]);
    float sum = m.kd[c] + m.ks[c];
    if (sum > 1.0f) {
      m.kd[c] /= sum;
      m.ks[c] /= sum;
      changed = true;
    }
  }
  if (!std::isfinite(m.exponent) || m.exponent < 0) {
    m.exponent = 0;
    changed = true;
  }
  if (changed)
    log::warn("{}: material '{}' is not energy conserving or has invalid values; clamped to kd={} {} {}, ks={} {} {}",
              where, m.name, m.kd.r, m.kd.g, m.kd.b, m.ks.r, m.ks.g, m.ks.b);
  return changed;
}

}  // namespace metrolux
