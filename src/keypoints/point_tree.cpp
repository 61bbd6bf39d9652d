#include "keyrig/keypoints/point_tree.hpp"

#include <string_view>

namespace keyrig::keypoints {

namespace {

using Edge = std::pair<std::string_view, std::string_view>;  // child, parent

// MediaPipe: legs and arms off the hips and shoulders; shoulders off the hips (the torso sides
// are the most rigid segments the layout has); the face off the nose, the nose off the left
// shoulder.
constexpr Edge kMediaPipeEdges[] = {
    {"right_hip", "left_hip"},          {"left_knee", "left_hip"},         {"right_knee", "right_hip"},
    {"left_ankle", "left_knee"},        {"right_ankle", "right_knee"},     {"left_heel", "left_ankle"},
    {"right_heel", "right_ankle"},      {"left_foot_index", "left_ankle"}, {"right_foot_index", "right_ankle"},
    {"left_shoulder", "left_hip"},      {"right_shoulder", "right_hip"},   {"left_elbow", "left_shoulder"},
    {"right_elbow", "right_shoulder"},  {"left_wrist", "left_elbow"},      {"right_wrist", "right_elbow"},
    {"left_pinky", "left_wrist"},       {"right_pinky", "right_wrist"},    {"left_index", "left_wrist"},
    {"right_index", "right_wrist"},     {"left_thumb", "left_wrist"},      {"right_thumb", "right_wrist"},
    {"nose", "left_shoulder"},          {"left_eye_inner", "nose"},        {"left_eye", "nose"},
    {"left_eye_outer", "nose"},         {"right_eye_inner", "nose"},       {"right_eye", "nose"},
    {"right_eye_outer", "nose"},        {"left_ear", "nose"},              {"right_ear", "nose"},
    {"mouth_left", "nose"},             {"mouth_right", "nose"}};

constexpr Edge kH36MEdges[] = {
    {"right_hip", "pelvis"},         {"left_hip", "pelvis"},        {"spine", "pelvis"},
    {"right_knee", "right_hip"},     {"left_knee", "left_hip"},     {"right_ankle", "right_knee"},
    {"left_ankle", "left_knee"},     {"thorax", "spine"},           {"neck", "thorax"},
    {"head_top", "neck"},            {"left_shoulder", "thorax"},   {"right_shoulder", "thorax"},
    {"left_elbow", "left_shoulder"}, {"right_elbow", "right_shoulder"}, {"left_wrist", "left_elbow"},
    {"right_wrist", "right_elbow"}};

constexpr Edge kCocoEdges[] = {
    {"right_hip", "left_hip"},         {"left_knee", "left_hip"},          {"right_knee", "right_hip"},
    {"left_ankle", "left_knee"},       {"right_ankle", "right_knee"},      {"left_shoulder", "left_hip"},
    {"right_shoulder", "right_hip"},   {"left_elbow", "left_shoulder"},    {"right_elbow", "right_shoulder"},
    {"left_wrist", "left_elbow"},      {"right_wrist", "right_elbow"},     {"nose", "left_shoulder"},
    {"left_eye", "nose"},              {"right_eye", "nose"},              {"left_ear", "left_eye"},
    {"right_ear", "right_eye"}};

// OpenPose BODY_25: rooted at mid_hip; the neck off the mid hip, the face off the nose.
constexpr Edge kBody25Edges[] = {
    {"right_hip", "mid_hip"},          {"left_hip", "mid_hip"},            {"neck", "mid_hip"},
    {"right_knee", "right_hip"},       {"left_knee", "left_hip"},          {"right_ankle", "right_knee"},
    {"left_ankle", "left_knee"},       {"left_big_toe", "left_ankle"},     {"left_small_toe", "left_ankle"},
    {"left_heel", "left_ankle"},       {"right_big_toe", "right_ankle"},   {"right_small_toe", "right_ankle"},
    {"right_heel", "right_ankle"},     {"right_shoulder", "neck"},         {"left_shoulder", "neck"},
    {"right_elbow", "right_shoulder"}, {"left_elbow", "left_shoulder"},    {"right_wrist", "right_elbow"},
    {"left_wrist", "left_elbow"},      {"nose", "neck"},                   {"right_eye", "nose"},
    {"left_eye", "nose"},              {"right_ear", "right_eye"},         {"left_ear", "left_eye"}};

template <size_t N>
std::vector<int> parents_from(Layout layout, const Edge (&edges)[N]) {
  const auto names = layout_names(layout);
  auto index = [&](std::string_view n) {
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) return static_cast<int>(i);
    return -1;
  };
  std::vector<int> parents(names.size(), -1);
  for (const Edge& e : edges) parents[static_cast<size_t>(index(e.first))] = index(e.second);
  return parents;
}

}  // namespace

std::vector<int> layout_point_parents(Layout layout) {
  switch (layout) {
    case Layout::MediaPipe33: return parents_from(layout, kMediaPipeEdges);
    case Layout::H36M17: return parents_from(layout, kH36MEdges);
    case Layout::Coco17: return parents_from(layout, kCocoEdges);
    case Layout::Body25: return parents_from(layout, kBody25Edges);
    case Layout::Custom: return {};
  }
  return {};
}

std::vector<int> point_tree_order(const std::vector<int>& parents) {
  std::vector<int> order;
  std::vector<bool> placed(parents.size(), false);
  // Repeated sweeps: trees here are small (≤ 33 points); a cycle would stop the growth.
  for (bool grew = true; grew;) {
    grew = false;
    for (size_t i = 0; i < parents.size(); ++i) {
      if (placed[i]) continue;
      const int p = parents[i];
      if (p < 0 || placed[static_cast<size_t>(p)]) {
        order.push_back(static_cast<int>(i));
        placed[i] = true;
        grew = true;
      }
    }
  }
  return order;
}

std::vector<std::pair<int, int>> point_tree_bones(const std::vector<int>& parents) {
  std::vector<std::pair<int, int>> bones;
  for (int i : point_tree_order(parents))
    if (parents[static_cast<size_t>(i)] >= 0) bones.emplace_back(parents[static_cast<size_t>(i)], i);
  return bones;
}

}  // namespace keyrig::keypoints
