#include "keyrig/keypoints/humanoid.hpp"

#include <algorithm>
#include <cctype>

namespace keyrig::keypoints {

namespace {

constexpr std::array<std::string_view, kHumanBoneCount> kNames = {
    "hips",          "spine",         "chest",         "neck",          "head",
    "leftShoulder",  "leftUpperArm",  "leftLowerArm",  "leftHand",      "rightShoulder",
    "rightUpperArm", "rightLowerArm", "rightHand",     "leftUpperLeg",  "leftLowerLeg",
    "leftFoot",      "leftToes",      "rightUpperLeg", "rightLowerLeg", "rightFoot",
    "rightToes"};

enum class Side { None, Left, Right };

// A joint name split into lower-case word tokens: separators (_ . - : space digits kept as
// their own tokens) and camelCase boundaries ("LHipJoint" → l hip joint).
std::vector<std::string> tokens_of(std::string_view name) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(cur);
    cur.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const auto ch = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(ch)) {
      flush();
      continue;
    }
    if (!cur.empty()) {
      const auto prev = static_cast<unsigned char>(name[i - 1]);
      const bool next_lower = i + 1 < name.size() && std::islower(static_cast<unsigned char>(name[i + 1]));
      const bool boundary = (std::isupper(ch) && std::islower(prev)) ||
                            (std::isupper(ch) && std::isupper(prev) && next_lower) ||
                            (std::isdigit(ch) != 0) != (std::isdigit(prev) != 0);
      if (boundary) flush();
    }
    cur.push_back(static_cast<char>(std::tolower(ch)));
  }
  flush();
  return out;
}

struct NameInfo {
  Side side = Side::None;
  std::string joined;  // tokens without the side token and without vendor prefixes
};

NameInfo info_of(std::string_view name) {
  NameInfo info;
  for (const auto& t : tokens_of(name)) {
    if (t == "l" || t == "left") {
      if (info.side == Side::None) info.side = Side::Left;
      continue;
    }
    if (t == "r" || t == "right") {
      if (info.side == Side::None) info.side = Side::Right;
      continue;
    }
    if (t == "mixamorig" || t == "bip" || t == "bip01" || t == "j" || t == "def" || t == "skeleton" ||
        t == "b" || t == "c")
      continue;
    info.joined += t;
  }
  return info;
}

bool has(const std::string& s, std::string_view sub) { return s.find(sub) != std::string::npos; }

bool is_helper(const std::string& j) {
  return has(j, "ik") || has(j, "pole") || has(j, "target") || has(j, "socket") || has(j, "nub") ||
         has(j, "end") || has(j, "twist") || has(j, "roll");
}
bool is_finger(const std::string& j) {
  return has(j, "thumb") || has(j, "index") || has(j, "middle") || has(j, "ring") || has(j, "pinky") ||
         has(j, "little") || has(j, "finger");
}
bool is_leg_word(const std::string& j) {
  return has(j, "leg") || has(j, "thigh") || has(j, "knee") || has(j, "calf") || has(j, "shin") ||
         has(j, "foot") || has(j, "ankle") || has(j, "toe") || has(j, "ball") || has(j, "hip");
}
bool is_arm_word(const std::string& j) {
  return has(j, "arm") || has(j, "shoulder") || has(j, "clavicle") || has(j, "collar") ||
         has(j, "elbow") || has(j, "hand") || has(j, "wrist") || has(j, "palm");
}

// The longest parent→child chain inside `set` (joints in skeleton order, parents first).
std::vector<int> longest_chain(const skeleton::Skeleton& skel, const std::vector<bool>& in_set) {
  const int n = skel.joint_count();
  std::vector<int> len(static_cast<size_t>(n), 0), next(static_cast<size_t>(n), -1);
  for (int j = n - 1; j >= 0; --j) {
    if (!in_set[static_cast<size_t>(j)]) continue;
    len[static_cast<size_t>(j)] = 1;
    for (int c : skel.children(j)) {
      if (!in_set[static_cast<size_t>(c)]) continue;
      if (len[static_cast<size_t>(c)] + 1 > len[static_cast<size_t>(j)]) {
        len[static_cast<size_t>(j)] = len[static_cast<size_t>(c)] + 1;
        next[static_cast<size_t>(j)] = c;
      }
    }
  }
  int best = -1;
  for (int j = 0; j < n; ++j)
    if (in_set[static_cast<size_t>(j)] && (skel.parent(j) < 0 || !in_set[static_cast<size_t>(skel.parent(j))]))
      if (best < 0 || len[static_cast<size_t>(j)] > len[static_cast<size_t>(best)]) best = j;
  std::vector<int> chain;
  for (int j = best; j >= 0; j = next[static_cast<size_t>(j)]) chain.push_back(j);
  return chain;
}

bool is_ancestor(const skeleton::Skeleton& skel, int a, int j) {
  for (int p = j; p >= 0; p = skel.parent(p))
    if (p == a) return true;
  return false;
}

int common_ancestor(const skeleton::Skeleton& skel, int a, int b) {
  if (a < 0 || b < 0) return -1;
  for (int p = a; p >= 0; p = skel.parent(p))
    if (is_ancestor(skel, p, b)) return p;
  return -1;
}

void set(HumanoidMatch& m, HumanBone b, int j) { m.joint[static_cast<size_t>(b)] = j; }

}  // namespace

std::string_view human_bone_name(HumanBone bone) { return kNames[static_cast<size_t>(bone)]; }

bool HumanoidMatch::has_core_bones() const {
  auto f = [&](HumanBone b) { return (*this)[b] >= 0; };
  return f(HumanBone::Hips) && f(HumanBone::LeftUpperLeg) && f(HumanBone::RightUpperLeg) &&
         f(HumanBone::LeftUpperArm) && f(HumanBone::RightUpperArm) && (f(HumanBone::Head) || f(HumanBone::Neck));
}

int HumanoidMatch::found_count() const {
  return static_cast<int>(std::count_if(joint.begin(), joint.end(), [](int j) { return j >= 0; }));
}

HumanoidMatch match_humanoid(const skeleton::Skeleton& skel) {
  HumanoidMatch m;
  m.joint.fill(-1);
  const int n = skel.joint_count();
  std::vector<NameInfo> info;
  for (int j = 0; j < n; ++j) info.push_back(info_of(skel.name(j)));

  // Legs and arms per side.
  std::array<std::vector<int>, 2> legs, arms;
  for (int s = 0; s < 2; ++s) {
    const Side side = s == 0 ? Side::Left : Side::Right;
    std::vector<bool> leg(static_cast<size_t>(n), false), arm(static_cast<size_t>(n), false);
    for (int j = 0; j < n; ++j) {
      const NameInfo& ni = info[static_cast<size_t>(j)];
      if (ni.side != side || is_helper(ni.joined) || is_finger(ni.joined)) continue;
      if (is_arm_word(ni.joined)) arm[static_cast<size_t>(j)] = true;
      else if (is_leg_word(ni.joined)) leg[static_cast<size_t>(j)] = true;
    }
    // A hand made of several sibling "palm" bones is really the fingers' roots.
    for (int j = 0; j < n; ++j) {
      if (!arm[static_cast<size_t>(j)] || !has(info[static_cast<size_t>(j)].joined, "palm")) continue;
      const int p = skel.parent(j);
      if (p < 0) continue;
      int palms = 0;
      for (int c : skel.children(p)) palms += has(info[static_cast<size_t>(c)].joined, "palm") ? 1 : 0;
      if (palms > 1) arm[static_cast<size_t>(j)] = false;
    }
    legs[static_cast<size_t>(s)] = longest_chain(skel, leg);
    arms[static_cast<size_t>(s)] = longest_chain(skel, arm);
    auto& lc = legs[static_cast<size_t>(s)];
    // CMU's LHipJoint, greenman's hip_L: a pelvis-to-hip bone before the thigh, named so or
    // lying sideways (a thigh hangs down at rest).
    // A bone as long as the next one is a thigh whatever its rest direction: Bandai Namco's BVH
    // rest pose lays every bone along X, and dropping its UpperLeg shifted the whole leg by one
    // joint (the "hip" keypoint at the knee, knees bending backwards).
    if (lc.size() >= 2) {
      auto at = [&](size_t k) { return math::translation_of(skel.rest_world()[static_cast<size_t>(lc[k])]); };
      const math::Vec3 d = at(1) - at(0);
      const bool short_bone = lc.size() < 3 || d.norm() < 0.6 * (at(2) - at(1)).norm();
      const bool sideways = d.norm() > 1e-9 && std::abs(d.normalized().y()) < 0.5 && short_bone;
      if ((lc.size() >= 3 && has(info[static_cast<size_t>(lc[0])].joined, "hipjoint")) || sideways)
        lc.erase(lc.begin());
    }
  }
  const int lul = legs[0].empty() ? -1 : legs[0][0];
  const int rul = legs[1].empty() ? -1 : legs[1][0];
  const int hips = common_ancestor(skel, lul, rul);
  set(m, HumanBone::Hips, hips);
  for (int s = 0; s < 2; ++s) {
    const bool left = s == 0;
    const auto& lc = legs[static_cast<size_t>(s)];
    const HumanBone leg_bones[4] = {left ? HumanBone::LeftUpperLeg : HumanBone::RightUpperLeg,
                                    left ? HumanBone::LeftLowerLeg : HumanBone::RightLowerLeg,
                                    left ? HumanBone::LeftFoot : HumanBone::RightFoot,
                                    left ? HumanBone::LeftToes : HumanBone::RightToes};
    for (size_t k = 0; k < std::min<size_t>(4, lc.size()); ++k) set(m, leg_bones[k], lc[k]);
    // A leg chain that ends at the lower leg: the foot may be a bone elsewhere in the tree (an IK
    // target such as the Quaternius robot's Foot.L, a child of the armature root): the longest
    // chain of same-side foot, ankle, toe or ball bones below the knee that neither contains nor
    // hangs below the lower leg.
    if (lc.size() == 2) {
      const Side side = left ? Side::Left : Side::Right;
      const double knee_y = math::translation_of(skel.rest_world()[static_cast<size_t>(lc[1])]).y();
      std::vector<bool> foot(static_cast<size_t>(n), false);
      for (int j = 0; j < n; ++j) {
        const NameInfo& ni = info[static_cast<size_t>(j)];
        if (ni.side != side || is_helper(ni.joined) || is_finger(ni.joined)) continue;
        if (!(has(ni.joined, "foot") || has(ni.joined, "ankle") || has(ni.joined, "toe") || has(ni.joined, "ball")))
          continue;
        if (is_ancestor(skel, lc[1], j) || is_ancestor(skel, j, lc[0])) continue;
        if (!(math::translation_of(skel.rest_world()[static_cast<size_t>(j)]).y() < knee_y)) continue;
        foot[static_cast<size_t>(j)] = true;
      }
      const std::vector<int> fc = longest_chain(skel, foot);
      for (size_t k = 0; k < std::min<size_t>(2, fc.size()); ++k) set(m, leg_bones[2 + k], fc[k]);
    }
    auto ac = arms[static_cast<size_t>(s)];
    // Arms must hang off the body (not IK helpers or sockets elsewhere in the joint list).
    if (!ac.empty() && hips >= 0 && !is_ancestor(skel, hips, ac[0])) ac.clear();
    if (!ac.empty()) {
      const std::string& first = info[static_cast<size_t>(ac[0])].joined;
      const bool has_shoulder = ac.size() >= 3 && (has(first, "shoulder") || has(first, "clavicle") || has(first, "collar")) &&
                                !has(first, "upperarm");
      size_t k = 0;
      if (has_shoulder) set(m, left ? HumanBone::LeftShoulder : HumanBone::RightShoulder, ac[k++]);
      const HumanBone arm_bones[3] = {left ? HumanBone::LeftUpperArm : HumanBone::RightUpperArm,
                                      left ? HumanBone::LeftLowerArm : HumanBone::RightLowerArm,
                                      left ? HumanBone::LeftHand : HumanBone::RightHand};
      for (size_t a = 0; a < 3 && k < ac.size(); ++a, ++k) set(m, arm_bones[a], ac[k]);
    }
  }
  // Chest: common ancestor of both arms' first bones; spine: the chain from hips to chest.
  const int la = m[HumanBone::LeftShoulder] >= 0 ? m[HumanBone::LeftShoulder] : m[HumanBone::LeftUpperArm];
  const int ra = m[HumanBone::RightShoulder] >= 0 ? m[HumanBone::RightShoulder] : m[HumanBone::RightUpperArm];
  int chest = common_ancestor(skel, la, ra);
  if (chest >= 0 && hips >= 0 && chest != hips && is_ancestor(skel, hips, chest)) {
    set(m, HumanBone::Chest, chest);
    int first_spine = chest;
    while (skel.parent(first_spine) >= 0 && skel.parent(first_spine) != hips) first_spine = skel.parent(first_spine);
    if (first_spine != chest) set(m, HumanBone::Spine, first_spine);
  } else {
    chest = hips;
  }
  // Neck and head: the side-less chain above the chest.
  if (chest >= 0) {
    std::vector<bool> up(static_cast<size_t>(n), false);
    for (int j = 0; j < n; ++j) {
      const NameInfo& ni = info[static_cast<size_t>(j)];
      if (j == chest || ni.side != Side::None || !is_ancestor(skel, chest, j)) continue;
      if (is_helper(ni.joined) && !has(ni.joined, "hat")) continue;
      if (is_leg_word(ni.joined) || is_arm_word(ni.joined) || has(ni.joined, "eye") || has(ni.joined, "jaw")) continue;
      up[static_cast<size_t>(j)] = true;
    }
    // Only chains that start at a child of the chest.
    for (int j = 0; j < n; ++j)
      if (up[static_cast<size_t>(j)] && skel.parent(j) != chest && !up[static_cast<size_t>(skel.parent(j))])
        up[static_cast<size_t>(j)] = false;
    const std::vector<int> chain = longest_chain(skel, up);
    int head = -1, neck = -1;
    for (int j : chain) {
      const std::string& s = info[static_cast<size_t>(j)].joined;
      if (has(s, "head") && !has(s, "top") && head < 0) head = j;
      if (has(s, "neck") && neck < 0) neck = j;
    }
    if (head < 0 && !chain.empty()) head = chain.size() >= 2 ? chain[1] : chain[0];
    if (neck < 0 && chain.size() >= 2 && chain[0] != head) neck = chain[0];
    set(m, HumanBone::Head, head);
    set(m, HumanBone::Neck, neck);
  }
  // Upright at rest: the spine rises (a quadruped's runs along the ground).
  std::vector<math::Vec3> rest(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) rest[static_cast<size_t>(j)] = math::translation_of(skel.rest_world()[static_cast<size_t>(j)]);
  const auto spine = spine_direction(m, rest);
  m.upright = spine && spine->y() > 0.5;
  return m;
}

std::optional<math::Vec3> spine_direction(const HumanoidMatch& m, std::span<const math::Vec3> world) {
  const int top = m[HumanBone::Neck] >= 0 ? m[HumanBone::Neck] : m[HumanBone::Head];
  if (m[HumanBone::Hips] < 0 || top < 0) return std::nullopt;
  const math::Vec3 d = world[static_cast<size_t>(top)] - world[static_cast<size_t>(m[HumanBone::Hips])];
  if (!(d.norm() > 1e-9)) return std::nullopt;
  return math::Vec3(d.normalized());
}

namespace {

PointExpr pt(std::initializer_list<const char*> names) {
  PointExpr e;
  for (const char* s : names) e.mean_of.emplace_back(s);
  return e;
}

}  // namespace

JointMap humanoid_map(const skeleton::Skeleton& skel, const HumanoidMatch& match, Layout layout) {
  JointMap map;
  if (layout == Layout::Custom) return map;
  map.source = "built-in " + std::string(layout_id(layout)) + " humanoid map";
  // What each layout offers: MediaPipe has everything; COCO lacks hand and toe points; H36M has
  // a pelvis, thorax and head top but no ears, nose, hand or toe points; BODY_25 is COCO plus a
  // mid hip, a neck and toe and heel points (no hand points).
  // OpenPose BODY_25 has a mid_hip, a neck between the shoulders and big/small toe points.
  const bool h36m = layout == Layout::H36M17;
  const bool body25 = layout == Layout::Body25;
  const bool hand_tips = layout == Layout::MediaPipe33;
  const bool toes_points = layout == Layout::MediaPipe33 || body25;
  map.named_points["hip_center"] = h36m ? pt({"pelvis"}) : body25 ? pt({"mid_hip"}) : pt({"left_hip", "right_hip"});
  map.named_points["shoulder_center"] =
      h36m ? pt({"thorax"}) : body25 ? pt({"neck"}) : pt({"left_shoulder", "right_shoulder"});
  if (body25) {
    // The toe tip MediaPipe calls foot_index: between the big and the small toe.
    map.named_points["left_foot_index"] = pt({"left_big_toe", "left_small_toe"});
    map.named_points["right_foot_index"] = pt({"right_big_toe", "right_small_toe"});
  }
  map.named_points["head_center"] = h36m ? pt({"neck"}) : pt({"left_ear", "right_ear"});
  if (hand_tips) {
    map.named_points["left_hand_tip"] = pt({"left_index", "left_pinky"});
    map.named_points["right_hand_tip"] = pt({"right_index", "right_pinky"});
  }
  auto name = [&](HumanBone b) -> std::string {
    const int j = match[b];
    return j >= 0 ? skel.name(j) : std::string();
  };
  auto add = [&](HumanBone b, std::optional<PointExpr> p, std::vector<Reference> refs = {}) {
    if (name(b).empty()) return;
    JointMapping jm;
    jm.joint = name(b);
    jm.point = std::move(p);
    jm.refs = std::move(refs);
    map.joints.push_back(std::move(jm));
  };
  auto joints_ref = [&](HumanBone from, bool from_tail, HumanBone to, bool to_tail, PointExpr pf, PointExpr pto,
                        double w) -> std::optional<Reference> {
    if (name(from).empty() || name(to).empty()) return std::nullopt;
    Reference r;
    r.rig.kind = RigVector::Kind::Joints;
    r.rig.from = name(from);
    r.rig.to = name(to);
    r.rig.from_tail = from_tail;
    r.rig.to_tail = to_tail;
    r.points.from = std::move(pf);
    r.points.to = std::move(pto);
    r.weight = w;
    return r;
  };
  auto bend_ref = [&](HumanBone a, HumanBone b, BodyAxis toward, double free_twist_from_deg, PointExpr pa, PointExpr pb,
                      PointExpr pc, double w) -> std::optional<Reference> {
    if (name(a).empty() || name(b).empty()) return std::nullopt;
    Reference r;
    r.rig.kind = RigVector::Kind::Bend;
    r.rig.from = name(a);
    r.rig.to = name(b);
    r.rig.axis = toward;
    r.rig.free_twist_from_deg = free_twist_from_deg;
    r.points.kind = PointVector::Kind::Bend;
    r.points.a = std::move(pa);
    r.points.b = std::move(pb);
    r.points.c = std::move(pc);
    r.weight = w;
    return r;
  };
  auto refs = [](std::initializer_list<std::optional<Reference>> list) {
    std::vector<Reference> out;
    for (const auto& r : list)
      if (r) out.push_back(*r);
    return out;
  };
  const HumanBone top = match[HumanBone::Neck] >= 0 ? HumanBone::Neck : HumanBone::Head;
  const PointExpr top_point = top == HumanBone::Neck ? pt({"shoulder_center"}) : pt({"head_center"});

  // The spine direction: the rig's rest body up against hips → shoulders (or head).
  auto spine_ref = [&]() {
    Reference r;
    r.rig.kind = RigVector::Kind::BodyAxis;
    r.rig.axis = BodyAxis::Up;
    r.points.from = pt({"hip_center"});
    r.points.to = top_point;
    return std::optional<Reference>(r);
  };
  // Pelvis: the hip line (automatic, through the upper legs) plus the spine direction.
  add(HumanBone::Hips, pt({"hip_center"}), refs({spine_ref()}));
  // Chest: the shoulder line and the spine direction (twist of the upper body).
  if (match[HumanBone::Chest] >= 0) {
    const HumanBone ls = match[HumanBone::LeftShoulder] >= 0 ? HumanBone::LeftShoulder : HumanBone::LeftUpperArm;
    const HumanBone rs = match[HumanBone::RightShoulder] >= 0 ? HumanBone::RightShoulder : HumanBone::RightUpperArm;
    add(HumanBone::Chest, std::nullopt,
        refs({spine_ref(),
              joints_ref(rs == HumanBone::RightShoulder ? HumanBone::RightUpperArm : rs, false,
                         ls == HumanBone::LeftShoulder ? HumanBone::LeftUpperArm : ls, false,
                         pt({"right_shoulder"}), pt({"left_shoulder"}), 1.0)}));
  }
  add(HumanBone::Neck, pt({"shoulder_center"}));
  // Head: facing (ears' midpoint → nose) and the ear line; H36M: the head's own bone direction.
  if (h36m) {
    add(HumanBone::Head, pt({"head_center"}),
        refs({joints_ref(HumanBone::Head, false, HumanBone::Head, true, pt({"neck"}), pt({"head_top"}), 1.0)}));
  } else {
    Reference facing;
    facing.rig.kind = RigVector::Kind::BodyAxis;
    facing.rig.axis = BodyAxis::Forward;
    facing.points.from = pt({"head_center"});
    facing.points.to = pt({"nose"});
    Reference ears;
    ears.rig.kind = RigVector::Kind::BodyAxis;
    ears.rig.axis = BodyAxis::Left;
    ears.points.from = pt({"right_ear"});
    ears.points.to = pt({"left_ear"});
    add(HumanBone::Head, pt({"head_center"}), {facing, ears});
  }
  for (int s = 0; s < 2; ++s) {
    const bool L = s == 0;
    auto P = [&](const char* base) { return pt({(std::string(L ? "left_" : "right_") + base).c_str()}); };
    const HumanBone upper_arm = L ? HumanBone::LeftUpperArm : HumanBone::RightUpperArm;
    const HumanBone lower_arm = L ? HumanBone::LeftLowerArm : HumanBone::RightLowerArm;
    const HumanBone hand = L ? HumanBone::LeftHand : HumanBone::RightHand;
    const HumanBone upper_leg = L ? HumanBone::LeftUpperLeg : HumanBone::RightUpperLeg;
    const HumanBone lower_leg = L ? HumanBone::LeftLowerLeg : HumanBone::RightLowerLeg;
    const HumanBone foot = L ? HumanBone::LeftFoot : HumanBone::RightFoot;
    const HumanBone toes = L ? HumanBone::LeftToes : HumanBone::RightToes;
    // Arms: shoulder → elbow → wrist chains; the upper arm's twist from the elbow's bend plane.
    if (match[lower_arm] < 0) {
      // A one-bone arm: from the shoulder to the wrist.
      add(upper_arm, P("shoulder"), refs({joints_ref(upper_arm, false, upper_arm, true, P("shoulder"), P("wrist"), 1.0)}));
    } else {
      add(upper_arm, P("shoulder"),
          // An elbow bent 20° or more is always read as bent forwards (RigVector::free_twist_from_deg).
          refs({bend_ref(upper_arm, lower_arm, BodyAxis::Forward, 20.0, P("shoulder"), P("elbow"), P("wrist"), 0.5)}));
      add(lower_arm, P("elbow"));
    }
    if (match[hand] >= 0 && hand_tips) {
      add(hand, P("wrist"),
          refs({joints_ref(hand, false, hand, true, P("wrist"), pt({L ? "left_hand_tip" : "right_hand_tip"}), 1.0)}));
    } else if (match[hand] >= 0) {
      add(hand, P("wrist"));  // no hand points: the hand follows the forearm
    } else if (match[lower_arm] >= 0 && map.joints.back().joint == name(lower_arm)) {
      // No hand bone: the wrist is the lower arm's end.
      map.joints.back().refs = refs({joints_ref(lower_arm, false, lower_arm, true, P("elbow"), P("wrist"), 1.0)});
    }
    // Legs: hip → knee → ankle → toe; the thigh's twist from the knee's bend plane.
    if (match[lower_leg] < 0) {
      add(upper_leg, P("hip"), refs({joints_ref(upper_leg, false, upper_leg, true, P("hip"), P("ankle"), 1.0)}));
      continue;
    }
    add(upper_leg, P("hip"),
        refs({bend_ref(upper_leg, lower_leg, BodyAxis::Backward, 180.0, P("hip"), P("knee"), P("ankle"), 0.5)}));
    add(lower_leg, P("knee"));
    const bool foot_detached = match[foot] >= 0 && !is_ancestor(skel, match[lower_leg], match[foot]);
    if (foot_detached) {
      // A foot that is not below the shin (an IK target): the shin aims at its own bone end, the
      // foot moves with the shin (detached_leg_bones, solve::attach_joints) and, with toe points,
      // aims ankle → toe on top. It gets no point: its origin need not be at the ankle (the
      // robot's is at the sole), and a mapped parent must not aim at it.
      map.joints.back().refs = refs({joints_ref(lower_leg, false, lower_leg, true, P("knee"), P("ankle"), 1.0)});
      if (toes_points && match[toes] >= 0 && is_ancestor(skel, match[foot], match[toes])) {
        add(foot, std::nullopt, refs({joints_ref(foot, false, toes, false, P("ankle"), P("foot_index"), 1.0)}));
      } else if (toes_points) {
        add(foot, std::nullopt, refs({joints_ref(foot, false, foot, true, P("ankle"), P("foot_index"), 1.0)}));
      }
    } else if (match[foot] >= 0 && !toes_points) {
      add(foot, P("ankle"));  // no toe points: the foot follows the shin
    } else if (match[foot] >= 0) {
      if (match[toes] >= 0) {
        add(foot, P("ankle"));
        add(toes, P("foot_index"));
      } else {
        add(foot, P("ankle"), refs({joints_ref(foot, false, foot, true, P("ankle"), P("foot_index"), 1.0)}));
      }
    } else if (map.joints.back().joint == name(lower_leg)) {
      map.joints.back().refs = refs({joints_ref(lower_leg, false, lower_leg, true, P("knee"), P("ankle"), 1.0)});
    }
  }
  map.root = name(HumanBone::Hips);
  // The hip-centre point stands for the middle of the hip joints on the rig.
  if (!name(HumanBone::LeftUpperLeg).empty() && !name(HumanBone::RightUpperLeg).empty())
    map.root_point_on_rig = {name(HumanBone::LeftUpperLeg), name(HumanBone::RightUpperLeg)};
  // The legs carry the hips: the rig's hip height above its floor (the lowest of y = 0 and its
  // joints) against the subject's hip → knee → ankle sets how far and how high the root moves,
  // whatever the rig's thigh/shin proportions.
  {
    double floor_y = 0.0;
    for (const auto& w : skel.rest_world()) floor_y = std::min(floor_y, math::translation_of(w).y());
    for (int s = 0; s < 2; ++s) {
      const HumanBone ul = s == 0 ? HumanBone::LeftUpperLeg : HumanBone::RightUpperLeg;
      if (match[ul] < 0) continue;
      const double h = math::translation_of(skel.rest_world()[static_cast<size_t>(match[ul])]).y() - floor_y;
      if (!(h > 1e-6)) continue;
      const std::string side = s == 0 ? "left_" : "right_";
      JointMap::ScaleChain sc;
      sc.rig_length = h;
      sc.points = {pt({(side + "hip").c_str()}), pt({(side + "knee").c_str()}), pt({(side + "ankle").c_str()})};
      map.scale_chains.push_back(std::move(sc));
    }
  }
  for (int b = 0; b < kHumanBoneCount; ++b)
    if (match.joint[static_cast<size_t>(b)] < 0) map.unmatched.emplace_back(human_bone_name(static_cast<HumanBone>(b)));
  return map;
}

std::vector<DetachedBone> detached_leg_bones(const skeleton::Skeleton& skel, const HumanoidMatch& match) {
  std::vector<DetachedBone> out;
  for (int s = 0; s < 2; ++s) {
    const int lower = match[s == 0 ? HumanBone::LeftLowerLeg : HumanBone::RightLowerLeg];
    const int foot = match[s == 0 ? HumanBone::LeftFoot : HumanBone::RightFoot];
    const int toes = match[s == 0 ? HumanBone::LeftToes : HumanBone::RightToes];
    if (lower < 0) continue;
    auto detached = [&](int j) { return j >= 0 && !is_ancestor(skel, lower, j) && !is_ancestor(skel, j, lower); };
    if (detached(foot)) out.push_back({foot, lower});
    if (detached(toes)) {
      if (foot < 0) out.push_back({toes, lower});
      else if (!is_ancestor(skel, foot, toes) && !is_ancestor(skel, toes, foot)) out.push_back({toes, foot});
    }
  }
  return out;
}

std::optional<math::Mat3> humanoid_body_axes(const skeleton::Skeleton& skel, const HumanoidMatch& match) {
  auto pos = [&](HumanBone b) { return math::translation_of(skel.rest_world()[static_cast<size_t>(match[b])]); };
  // Left: the hip line (the upper legs), else the shoulder line. Never distal joints: a rest pose
  // need not be neutral (girl.glb rests mid-stride).
  math::Vec3 left = math::Vec3::Zero();
  if (match[HumanBone::LeftUpperLeg] >= 0 && match[HumanBone::RightUpperLeg] >= 0)
    left = pos(HumanBone::LeftUpperLeg) - pos(HumanBone::RightUpperLeg);
  if (left.norm() < 1e-9 && match[HumanBone::LeftUpperArm] >= 0 && match[HumanBone::RightUpperArm] >= 0)
    left = pos(HumanBone::LeftUpperArm) - pos(HumanBone::RightUpperArm);
  const HumanBone top = match[HumanBone::Neck] >= 0 ? HumanBone::Neck : HumanBone::Head;
  if (left.norm() < 1e-9 || match[HumanBone::Hips] < 0 || match[top] < 0) return std::nullopt;
  left.normalize();
  // Up: the world's +Y (glTF rigs stand on it) unless the rig's spine says otherwise.
  math::Vec3 up = pos(top) - pos(HumanBone::Hips);
  if (up.norm() < 1e-9) return std::nullopt;
  up.normalize();
  if (up.y() > 0.5) up = math::Vec3::UnitY();
  up = up - up.dot(left) * left;
  if (up.norm() < 1e-6) return std::nullopt;
  up.normalize();
  const math::Vec3 forward = left.cross(up);
  return math::mat3_from_columns(left, up, forward);
}

JointMap identity_map(const skeleton::Skeleton& skel, const std::vector<std::string>& point_names) {
  JointMap map;
  map.source = "identity map (keypoint names = joint names)";
  for (int j = 0; j < skel.joint_count(); ++j) {
    if (std::find(point_names.begin(), point_names.end(), skel.name(j)) == point_names.end()) continue;
    JointMapping jm;
    jm.joint = skel.name(j);
    jm.point = PointExpr{{skel.name(j)}};
    map.joints.push_back(std::move(jm));
  }
  return map;
}

}  // namespace keyrig::keypoints
