// The glossy index of RadianceState (radiance_state.h): a GlossySide exactly for the sides of
// glossy patches, densely numbered, and an all-zero one read back for diffuse sides.
#include "solver_test_util.h"

#include <gtest/gtest.h>

#include <vector>
#include <utility>

namespace metrolux::test {
namespace {

World cornell_with_glossy(const std::string& material) {
  Scene scene = make_builtin_scene("cornell");
  for (Material& m : scene.materials)
    if (m.name == material) {
      m.ks = Rgb{0.3f};
      m.exponent = 30;
    }
  WorldOptions wo;
  wo.tessellation.target_patches = 700;
  return World(std::move(scene), wo);
}

TEST(RadianceState, GlossyIndexIsDenseOverTheSidesOfGlossyPatches) {
  const World world = cornell_with_glossy("red");
  RadianceState state(world);
  size_t glossy_patches = 0;
  std::vector<int> hits(state.glossy_side_count(), 0);
  for (size_t s = 0; s < state.side_count(); ++s) {
    const bool glossy = world.material(RadianceState::patch_of(s)).is_glossy();
    ASSERT_EQ(state.has_glossy(s), glossy) << "side " << s;
    if (!glossy) continue;
    glossy_patches += RadianceState::is_front(s) ? 1 : 0;
    const size_t g = state.glossy_index(s);
    ASSERT_LT(g, hits.size());
    ++hits[g];
  }
  EXPECT_GT(glossy_patches, 0u);
  EXPECT_LT(glossy_patches, world.patch_count());
  EXPECT_EQ(state.glossy_side_count(), 2 * glossy_patches);
  for (int h : hits) EXPECT_EQ(h, 1);
}

TEST(RadianceState, GlossyPartsAreSeparateAndDiffuseSidesReadZero) {
  const World world = cornell_with_glossy("red");
  RadianceState state(world);
  // Write a distinct C into every glossy side, then read all sides back.
  for (size_t s = 0; s < state.side_count(); ++s)
    if (state.has_glossy(s)) state.set_C(s, static_cast<float>(s + 1), 0.0f);
  const RadianceState& cs = state;
  for (size_t s = 0; s < cs.side_count(); ++s) {
    const GlossySide& g = cs.glossy(s);
    EXPECT_EQ(cs.C(s, false), cs.has_glossy(s) ? static_cast<float>(s + 1) : 0.0f) << "side " << s;
    if (!cs.has_glossy(s)) {
      EXPECT_FALSE(g.rep.valid());
    }
  }
}

TEST(RadianceState, ADiffuseWorldHasNoGlossyPartsAndItsFigureCountsNone) {
  const World world = make_world("cornell", 700);
  RadianceState state(world);
  EXPECT_EQ(state.glossy_side_count(), 0u);
  // Nothing reached yet: the slot index only.
  const double empty = RadianceState::bytes_per_patch(world.patch_count(), 0, 0.0);
  EXPECT_LT(empty, 2.0 * sizeof(uint32_t) + 1.5);
  EXPECT_NEAR(state.bytes_per_patch(), empty, 0.5);
  const World mixed = cornell_with_glossy("red");
  const RadianceState glossy_state(mixed);
  EXPECT_GT(glossy_state.bytes_per_patch(), RadianceState::bytes_per_patch(mixed.patch_count(), 0, 0.0));
}

TEST(RadianceState, OnlySidesGivenAValueHaveASlotAndTheFigureCountsThem) {
  const World world = make_world("cornell", 700);
  RadianceState state(world);
  state.set_side(3, SideState{});  // a zero value on a side without a slot: none given
  EXPECT_EQ(state.slot_count(), 0u);
  EXPECT_TRUE(is_black(std::as_const(state).side(3).Ld));  // reading does not give one either
  state.set_side(5, SideState{Rgb{0.5f}, Rgb{0}});
  state.set_side(2, SideState{Rgb{0.25f}, Rgb{0.125f}});
  ASSERT_EQ(state.slot_count(), 2u);
  EXPECT_EQ(state.side_of_slot(0), 5u);
  EXPECT_EQ(state.side_of_slot(1), 2u);
  EXPECT_EQ(state.slot_of(3), RadianceState::kNoSlot);
  EXPECT_FLOAT_EQ(std::as_const(state).side(2).Ld_ind.g, 0.125f);
  const RadianceState copy = state;
  EXPECT_FLOAT_EQ(copy.side(5).Ld.r, 0.5f);
  for (size_t s = 0; s < state.side_count(); ++s) state.set_side(s, SideState{Rgb{1.0f}, Rgb{0}});
  EXPECT_EQ(state.slot_count(), state.side_count());
  // Every side reached: the figure for 2 sides per patch, up to the last chunk's rounding (1/64).
  const double full = RadianceState::bytes_per_patch(world.patch_count(), 0, 2.0, /*scaled=*/false);
  EXPECT_GE(state.bytes_per_patch(), full - 0.5);
  EXPECT_LE(state.bytes_per_patch(), full * (1 + 1.0 / 32));
}

}  // namespace
}  // namespace metrolux::test
