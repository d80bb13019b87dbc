// BasicMethod directly (docs/DESIGN.md §4, §5.1): map() is deterministic in u, its importance is
// |Lum(E ⊙ rho)| / pi of the transfer it returns, and with only emitters carrying power every
// transfer carries E = Le pi A_emit / A_i (a diffuse emitter sampled by power and cosine) and no
// indirect part; carry_over() keeps the transfer across a change of the radiance.
#include "metrolux/solver/basic_method.h"

#include "metrolux/solver/metropolis_chain.h"
#include "metrolux/solver/solver.h"
#include "solver_test_util.h"

#include <gtest/gtest.h>

namespace metrolux::test {
namespace {

double emitting_area(const World& world) {
  double a = 0;
  for (size_t p = 0; p < world.patch_count(); ++p)
    if (world.material(p).emits_from(true)) a += world.open_area_of(side_index(p, true));
  return a;
}

Rgb emitted_radiance(const World& world) {
  for (size_t p = 0; p < world.patch_count(); ++p)
    if (world.material(p).emits_from(true)) return world.material(p).Le;
  return Rgb{0};
}

// A solved state of the room at 3000 patches (glossy floor, contacts).
RadianceState solved_room(const World& world) {
  SolverOptions o;
  o.rays = 60000;
  o.threads = 1;
  return solve(world, o);
}

// Halves Ld on every other slot: the caps (and so R) change there; the representatives stay.
void halve_every_other_slot(RadianceState& state) {
  for (size_t k = 0; k < state.slot_count(); k += 2) {
    const size_t s = state.side_of_slot(k);
    SideState st = state.side(s);
    st.Ld = st.Ld * 0.5f;
    state.set_side(s, st);
  }
}

TEST(BasicMethod, MapIsDeterministicAndCarriesTheShootingEstimateAndItsImportance) {
  const World world = make_world("cornell", 400);
  const RadianceState state(world);  // Ld = 0: only the light carries power
  const BasicMethod basic(world, state);
  ASSERT_TRUE(basic.can_shoot());
  const double A_emit = emitting_area(world);
  const Rgb Le = emitted_radiance(world);
  Rng rng(5, 0);
  int valid = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const UnitPoint u = uniform_point(rng);
    const Transfer t = basic.map(u);
    const Transfer again = basic.map(u);
    ASSERT_EQ(t.valid, again.valid);
    if (!t.valid) continue;
    ++valid;
    EXPECT_EQ(t.side, again.side);
    EXPECT_EQ(t.importance, again.importance);
    EXPECT_TRUE(t.E == again.E);
    ASSERT_LT(t.side, state.side_count());
    EXPECT_GT(t.cos_x, 0.0f);
    EXPECT_LE(t.cos_x, 1.0f + 1e-6f);
    EXPECT_NEAR(length(t.wi_world), 1.0f, 1e-5f);
    // No reflected radiance anywhere yet: nothing indirect.
    EXPECT_TRUE(is_black(t.E_ind)) << "side " << t.side;
    // E = Le cos_y / (A_i (P_j / A_j) cos_y / pi) with P_j = A_j / A_emit.
    const double A_i = world.open_area_of(t.side);  // the open part of the receiver (§4.1)
    const double expected = luminance(Le) * kPi * A_emit / A_i;
    EXPECT_NEAR(luminance(t.E), expected, 2e-4 * expected);
    const Rgb rho = world.brdfs().rho(world.material_id(RadianceState::patch_of(t.side)), t.cos_x);
    EXPECT_NEAR(t.importance, std::abs(luminance(t.E * rho)) * kInvPi, 1e-5 * t.importance);
  }
  // The box is open at the front only: most rays from the ceiling light land inside it.
  EXPECT_GT(valid, n / 2);
}

// map_batch and make_ray + cast + finish give map's transfers bit for bit, on a solved state with
// glossy sources and receivers (the room's floor) and contacts, for batches of every size.
TEST(BasicMethod, BatchAndHalvesGiveMapBitForBit) {
  const World world = make_world("room", 3000);
  const RadianceState state = solved_room(world);
  const BasicMethod basic(world, state);
  ASSERT_TRUE(basic.can_shoot());
  auto same = [](const Transfer& a, const Transfer& b) {
    return a.valid == b.valid &&
           (!a.valid ||
            (a.side == b.side && a.source == b.source && a.importance == b.importance && a.E == b.E &&
             a.E_ind == b.E_ind && a.wi_world == b.wi_world && a.cos_x == b.cos_x && a.distance == b.distance &&
             a.pdf_w_cosine == b.pdf_w_cosine && a.rho == b.rho && a.glossy_receiver == b.glossy_receiver));
  };
  Rng rng(11, 0);
  std::vector<UnitPoint> u(4000);
  for (UnitPoint& p : u) p = uniform_point(rng);
  int valid = 0, glossy_receivers = 0;
  for (size_t batch : {size_t{1}, size_t{5}, BasicMethod::kBatch}) {
    std::vector<Transfer> t(batch);
    for (size_t begin = 0; begin + batch <= u.size(); begin += batch) {
      basic.map_batch(std::span<const UnitPoint>(u.data() + begin, batch), t);
      for (size_t i = 0; i < batch; ++i) {
        const Transfer one = basic.map(u[begin + i]);
        ASSERT_TRUE(same(one, t[i])) << "point " << begin + i << ", batch " << batch;
        TransferRay r;
        Hit hit;
        Transfer halves;
        if (basic.make_ray(u[begin + i], r) && world.caster().intersect(r.ray, hit)) halves = basic.finish(r, hit);
        ASSERT_TRUE(same(one, halves)) << "point " << begin + i;
        valid += one.valid;
        glossy_receivers += one.valid && one.glossy_receiver;
      }
    }
  }
  EXPECT_GT(valid, 3 * 4000 / 2);  // most points transfer
  EXPECT_GT(glossy_receivers, 0);
}

// The mapping keeps a glossy source's capped weight R from its rebuild (BasicMethod::GlossySource):
// the source radiance of every ray is RadianceState::reflected_radiance bit for bit, on a solved
// state with glossy sources (the room's floor), and again after the state changed and the mapping
// was rebuilt (the frozen R follows the state; a side's entry is not left from the last rebuild).
TEST(BasicMethod, FrozenGlossySourcesGiveTheStatesRadianceBitForBit) {
  const World world = make_world("room", 3000);
  RadianceState state = solved_room(world);
  BasicMethod basic(world, state);
  ASSERT_TRUE(basic.can_shoot());
  auto check = [&](const char* when) {
    Rng rng(13, 0);
    int glossy = 0;
    for (int k = 0; k < 20000; ++k) {
      TransferRay r;
      if (!basic.make_ray(uniform_point(rng), r)) continue;
      const Rgb expected = state.reflected_radiance(r.source, r.ray.dir, false);
      ASSERT_TRUE(r.L_refl == expected) << when << ": ray " << k << ", source side " << r.source;
      glossy += !(expected == state.side(r.source).Ld);  // a non-zero difference term
    }
    EXPECT_GT(glossy, 500) << when;  // the glossy path is exercised
  };
  check("solved state");
  halve_every_other_slot(state);
  basic.rebuild();
  check("changed state, rebuilt");
}

// A mapping with more glossy slots than rays per iteration computes a glossy source's lobe
// probability and R per ray instead of freezing them at rebuild: the same rays, radiance and
// densities bit for bit as the frozen ones, in map_batch and one at a time, and the same lobe
// probabilities for every side, on a solved state and after it changed and both were rebuilt.
TEST(BasicMethod, GlossySourcesComputedPerRayAreTheFrozenOnesBitForBit) {
  const World world = make_world("room", 3000);
  RadianceState state = solved_room(world);
  ASSERT_GT(state.glossy_slot_count(), 0u);
  BasicMethod frozen(world, state), per_ray(world, state, 0);
  auto check = [&](const char* when) {
    for (size_t s = 0; s < state.side_count(); ++s)
      ASSERT_EQ(frozen.lobe_probability(s), per_ray.lobe_probability(s)) << when << ": side " << s;
    Rng rng(17, 0);
    std::vector<UnitPoint> u(BasicMethod::kBatch);
    std::vector<Transfer> a(u.size()), b(u.size());
    int rays = 0, glossy = 0;
    for (int batch = 0; batch < 300; ++batch) {
      for (UnitPoint& p : u) p = uniform_point(rng);
      frozen.map_batch(u, a);
      per_ray.map_batch(u, b);
      for (size_t i = 0; i < u.size(); ++i) {
        ASSERT_EQ(a[i].valid, b[i].valid) << when;
        ASSERT_TRUE(!a[i].valid || (a[i].E == b[i].E && a[i].E_ind == b[i].E_ind && a[i].side == b[i].side &&
                                    a[i].importance == b[i].importance && a[i].pdf_w_cosine == b[i].pdf_w_cosine))
            << when << ": batch " << batch << ", point " << i;
        TransferRay ra, rb;
        const bool ok = frozen.make_ray(u[i], ra);
        ASSERT_EQ(ok, per_ray.make_ray(u[i], rb)) << when;
        if (!ok) continue;
        ++rays;
        ASSERT_TRUE(ra.ray.dir == rb.ray.dir && ra.pdf_w == rb.pdf_w && ra.L_refl == rb.L_refl &&
                    ra.L_emit == rb.L_emit)
            << when << ": source side " << ra.source;
        glossy += frozen.lobe_probability(ra.source) > 0;
      }
    }
    EXPECT_GT(rays, 5000) << when;
    EXPECT_GT(glossy, 500) << when;  // the lobe path is exercised
  };
  check("solved state");
  halve_every_other_slot(state);
  frozen.rebuild();
  per_ray.rebuild();
  check("changed state, rebuilt");
}

TEST(BasicMethod, CarryOverKeepsTheTransferAcrossAChangeOfRadiance) {
  const World world = make_world("cornell", 400);
  const RadianceState before(world);
  RadianceState after(world);
  for (size_t s = 0; s < after.side_count(); ++s)
    after.set_side(s, SideState{Rgb{0.05f * static_cast<float>(1 + s % 7)}, Rgb{0}});
  const BasicMethod old_mapping(world, before), new_mapping(world, after);
  Rng rng(6, 0);
  int valid = 0, same = 0;
  for (int k = 0; k < 20000; ++k) {
    const UnitPoint u = uniform_point(rng);
    const Transfer t = old_mapping.map(u);
    if (!t.valid) continue;
    ++valid;
    // The same mapping: carry_over is the identity (up to the rounding of the rescaled u1).
    const UnitPoint same_u = old_mapping.carry_over(u, old_mapping);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(same_u[i], u[i], 1e-12);
    const UnitPoint v = new_mapping.carry_over(u, old_mapping);
    for (int i = 0; i < 4; ++i) {
      ASSERT_GE(v[i], 0.0);
      ASSERT_LT(v[i], 1.0);
    }
    const Transfer t2 = new_mapping.map(v);
    if (t2.valid && t2.side == t.side && dot(t2.wi_world, t.wi_world) > 1.0f - 1e-5f) ++same;
  }
  ASSERT_GT(valid, 1000);
  // Only rays grazing an edge may land elsewhere after the float rounding of the point.
  EXPECT_GE(same, valid - valid / 1000) << same << " of " << valid;
  // And without carry_over the same u names a different transfer most of the time: the CDF moved.
  int unchanged = 0;
  Rng rng2(6, 0);
  for (int k = 0; k < 2000; ++k) {
    const UnitPoint u = uniform_point(rng2);
    const Transfer t = old_mapping.map(u), t2 = new_mapping.map(u);
    unchanged += t.valid && t2.valid && t.side == t2.side && dot(t2.wi_world, t.wi_world) > 1.0f - 1e-5f;
  }
  EXPECT_LT(unchanged, 200);
}

}  // namespace
}  // namespace metrolux::test
