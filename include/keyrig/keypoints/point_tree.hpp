// keyrig/keypoints/point_tree.hpp — the bones between the points of a keypoint layout, as a tree
// (one parent per point, -1 for a root), used by bone-length calibration and depth repair.
// Unit-free: indices only. Parents come before children in no particular order; use
// point_tree_order for a parents-first walk.
#pragma once

#include <utility>
#include <vector>

#include "keyrig/keypoints/layouts.hpp"

namespace keyrig::keypoints {

// Parent point index per point of `layout` (layout_names order); -1 for the root (H36M: pelvis;
// BODY_25: mid_hip; MediaPipe and COCO, which have no pelvis point: left_hip). Every point of the built-in
// layouts is in the tree. Custom: empty.
std::vector<int> layout_point_parents(Layout layout);

// Points in an order where every parent comes before its children (roots first).
std::vector<int> point_tree_order(const std::vector<int>& parents);

// The (parent, child) pairs of a tree, in point_tree_order.
std::vector<std::pair<int, int>> point_tree_bones(const std::vector<int>& parents);

}  // namespace keyrig::keypoints
