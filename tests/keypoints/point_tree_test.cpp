#include "keyrig/keypoints/point_tree.hpp"

#include <gtest/gtest.h>

namespace keyrig::keypoints {
namespace {

TEST(PointTree, EveryLayoutPointIsInOneTreeWithOneRoot) {
  for (Layout layout : {Layout::MediaPipe33, Layout::H36M17, Layout::Coco17, Layout::Body25}) {
    const std::vector<int> parents = layout_point_parents(layout);
    ASSERT_EQ(parents.size(), layout_names(layout).size());
    int roots = 0;
    for (int p : parents) roots += p < 0 ? 1 : 0;
    EXPECT_EQ(roots, 1) << layout_id(layout);
    const std::vector<int> order = point_tree_order(parents);
    ASSERT_EQ(order.size(), parents.size()) << layout_id(layout) << ": a point is unreachable (cycle?)";
    std::vector<int> seen(parents.size(), 0);
    for (int i : order) {
      const int p = parents[static_cast<size_t>(i)];
      if (p >= 0) {
        EXPECT_TRUE(seen[static_cast<size_t>(p)]) << "parent after child in " << layout_id(layout);
      }
      seen[static_cast<size_t>(i)] = 1;
    }
    EXPECT_EQ(point_tree_bones(parents).size(), parents.size() - 1);
  }
  EXPECT_TRUE(layout_point_parents(Layout::Custom).empty());
}

TEST(PointTree, H36MLegChainsRunHipKneeAnkle) {
  const auto names = layout_names(Layout::H36M17);
  const std::vector<int> parents = layout_point_parents(Layout::H36M17);
  auto idx = [&](std::string_view n) {
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) return static_cast<int>(i);
    return -1;
  };
  EXPECT_EQ(parents[static_cast<size_t>(idx("left_ankle"))], idx("left_knee"));
  EXPECT_EQ(parents[static_cast<size_t>(idx("left_knee"))], idx("left_hip"));
  EXPECT_EQ(parents[static_cast<size_t>(idx("left_hip"))], idx("pelvis"));
  EXPECT_EQ(parents[static_cast<size_t>(idx("pelvis"))], -1);
}

}  // namespace
}  // namespace keyrig::keypoints
