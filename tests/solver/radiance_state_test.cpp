// The glossy index of RadianceState (radiance_state.h): a GlossySide exactly for the sides of
// glossy patches, densely numbered, and an all-zero one read back for diffuse sides.
#include "solver_test_util.h"

#include <gtest/gtest.h>

#include <vector>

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
    if (state.has_glossy(s)) state.glossy(s).C = static_cast<float>(s + 1);
  const RadianceState& cs = state;
  for (size_t s = 0; s < cs.side_count(); ++s) {
    const GlossySide& g = cs.glossy(s);
    EXPECT_EQ(g.C, cs.has_glossy(s) ? static_cast<float>(s + 1) : 0.0f) << "side " << s;
    if (!cs.has_glossy(s)) {
      EXPECT_FALSE(g.rep.valid());
    }
  }
}

TEST(RadianceState, ADiffuseWorldHasNoGlossyPartsAndItsFigureCountsNone) {
  const World world = make_world("cornell", 700);
  RadianceState state(world);
  EXPECT_EQ(state.glossy_side_count(), 0u);
  const double per_patch = RadianceState::bytes_per_patch(world.patch_count(), 0);
  EXPECT_LT(per_patch, 2.0 * sizeof(SideState) + 1.0);
  EXPECT_NEAR(state.bytes_per_patch(), per_patch, 0.5);
  const World mixed = cornell_with_glossy("red");
  const RadianceState glossy_state(mixed);
  EXPECT_GT(glossy_state.bytes_per_patch(), RadianceState::bytes_per_patch(mixed.patch_count(), 0));
}

}  // namespace
}  // namespace metrolux::test
