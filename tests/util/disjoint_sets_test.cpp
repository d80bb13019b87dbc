#include "metrolux/util/disjoint_sets.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

TEST(DisjointSets, UnitesAndTheSmallestMemberIsTheRoot) {
  DisjointSets sets(6);
  sets.unite(4, 2);
  sets.unite(5, 4);
  sets.unite(1, 3);
  EXPECT_EQ(sets.find(5), 2u);
  EXPECT_EQ(sets.find(4), 2u);
  EXPECT_EQ(sets.find(2), 2u);
  EXPECT_EQ(sets.find(3), 1u);
  EXPECT_EQ(sets.find(0), 0u);
  sets.unite(3, 5);  // joins {1, 3} and {2, 4, 5}
  for (uint32_t x : {1u, 2u, 3u, 4u, 5u}) EXPECT_EQ(sets.find(x), 1u) << x;
  sets.reset(3);
  for (uint32_t x = 0; x < 3; ++x) EXPECT_EQ(sets.find(x), x);
}

}  // namespace
}  // namespace metrolux
