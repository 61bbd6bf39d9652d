#include "keyrig/solve/solve.hpp"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <numbers>
#include <set>
#include <unordered_map>

#include "keyrig/core/parallel.hpp"
#include "keyrig/math/rotation.hpp"

namespace keyrig::solve {

using math::Mat3;
using math::Mat4;
using math::Quat;
using math::Vec3;

Status SolveParams::validate() const {
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0))
    return make_error(ErrorCode::InvalidArgument,
                      "confidence threshold must be in [0, 1], got " + std::to_string(min_confidence));
  if (!(root_scale >= 0.0) || !std::isfinite(root_scale))
    return make_error(ErrorCode::InvalidArgument,
                      "root scale must be a finite number >= 0 (0 = automatic), got " +
                          std::to_string(root_scale));
  if (!(min_bend_sine >= 0.0 && min_bend_sine < 1.0))
    return make_error(ErrorCode::InvalidArgument,
                      "min_bend_sine must be in [0, 1), got " + std::to_string(min_bend_sine));
  if (threads < 0)
    return make_error(ErrorCode::InvalidArgument,
                      "threads must be >= 0 (0 = one per hardware thread), got " + std::to_string(threads));
  return Ok{};
}

namespace {

struct Compiler {
  const skeleton::Skeleton& skel;
  const keypoints::JointMap& map;
  const std::vector<std::string>& point_names;
  const math::Mat3* body;
  SolvePlan plan;
  std::unordered_map<std::string, int> point_index;

  Result<SolvePlan::PointSlot> slot(const keypoints::PointExpr& e, const std::string& what) {
    SolvePlan::PointSlot s;
    s.begin = static_cast<int>(plan.point_indices.size());
    std::vector<std::string> stack(e.mean_of.rbegin(), e.mean_of.rend());
    int guard = 0;
    while (!stack.empty()) {
      if (++guard > 1000)
        return make_error(ErrorCode::Format, "named points refer to each other in a cycle (" + what + ")",
                          map.source);
      const std::string name = stack.back();
      stack.pop_back();
      if (auto it = point_index.find(name); it != point_index.end()) {
        plan.point_indices.push_back(it->second);
        continue;
      }
      if (auto np = map.named_points.find(name); np != map.named_points.end()) {
        for (auto r = np->second.mean_of.rbegin(); r != np->second.mean_of.rend(); ++r) stack.push_back(*r);
        continue;
      }
      return make_error(ErrorCode::NotFound,
                        "map uses point '" + name + "' (" + what +
                            ") but the keypoints have no such point and the map defines no such named point",
                        map.source);
    }
    s.count = static_cast<int>(plan.point_indices.size()) - s.begin;
    if (s.count == 0)
      return make_error(ErrorCode::Format, "empty point expression (" + what + ")", map.source);
    return s;
  }

  Result<int> joint(const std::string& name, const std::string& what) {
    const int j = skel.find(name);
    if (j < 0)
      return make_error(ErrorCode::NotFound,
                        "map names joint '" + name + "' (" + what + ") but the rig has no such joint",
                        map.source);
    return j;
  }

  Vec3 rest_end(int j, bool tail) const {
    const Mat4& w = skel.rest_world()[static_cast<size_t>(j)];
    return tail ? math::transform_point(w, skel.tail_local(j)) : math::translation_of(w);
  }

  Vec3 axis(keypoints::BodyAxis a) const {
    const Mat3& m = *body;
    switch (a) {
      case keypoints::BodyAxis::Left: return m.col(0);
      case keypoints::BodyAxis::Right: return -m.col(0);
      case keypoints::BodyAxis::Up: return m.col(1);
      case keypoints::BodyAxis::Down: return -m.col(1);
      case keypoints::BodyAxis::Forward: return m.col(2);
      case keypoints::BodyAxis::Backward: return -m.col(2);
    }
    return m.col(0);
  }

  // Rest direction of a RigVector in world coordinates.
  Result<Vec3> rig_world(const keypoints::RigVector& rv, const std::string& what) {
    using K = keypoints::RigVector::Kind;
    if (rv.kind == K::BodyAxis || rv.kind == K::Bend) {
      if (!body)
        return make_error(ErrorCode::Format,
                          "reference " + what + " uses a body axis but the rig's body frame is unknown "
                          "(not recognised as a humanoid)", map.source);
    }
    if (rv.kind == K::BodyAxis) return axis(rv.axis);
    if (rv.kind == K::Direction) return rv.direction;  // marker clusters: already a rest world direction
    auto a = joint(rv.from, what);
    if (!a) return a.error();
    auto b = joint(rv.to, what);
    if (!b) return b.error();
    const Vec3 d = rest_end(*b, rv.kind == K::Joints && rv.to_tail) - rest_end(*a, rv.from_tail);
    if (rv.kind == K::Joints) return d;
    return Vec3(d.normalized().cross(axis(rv.axis)));
  }
};

int depth_of(const skeleton::Skeleton& skel, int j) {
  int d = 0;
  while ((j = skel.parent(j)) >= 0) ++d;
  return d;
}

}  // namespace

Result<SolvePlan> compile_plan(const skeleton::Skeleton& skel, const keypoints::JointMap& map,
                               const std::vector<std::string>& point_names, const math::Mat3* body_axes) {
  Compiler c{skel, map, point_names, body_axes, {}, {}};
  for (size_t i = 0; i < point_names.size(); ++i) c.point_index.emplace(point_names[i], static_cast<int>(i));
  const int n = skel.joint_count();
  SolvePlan& plan = c.plan;
  plan.point_count = static_cast<int>(point_names.size());
  plan.joints.resize(static_cast<size_t>(n));
  plan.root_parent_rotation.resize(static_cast<size_t>(n), Quat::Identity());
  for (int j = 0; j < n; ++j)
    if (skel.parent(j) < 0)
      plan.root_parent_rotation[static_cast<size_t>(j)] = math::rotation_of(skel.world_from_root_parent(j));

  std::vector<std::optional<SolvePlan::PointSlot>> point_of(static_cast<size_t>(n));
  std::vector<double> weight_of(static_cast<size_t>(n), 1.0);
  std::vector<std::vector<SolvePlan::Ref>> explicit_refs(static_cast<size_t>(n));
  std::vector<std::pair<int, SolvePlan::LengthPair>> explicit_lengths, tail_lengths;
  std::set<int> seen;
  for (const auto& jm : map.joints) {
    auto j = c.joint(jm.joint, "joint entry");
    if (!j) return j.error();
    if (!seen.insert(*j).second)
      return make_error(ErrorCode::Format, "joint '" + jm.joint + "' is mapped twice", map.source);
    if (!(jm.weight >= 0.0) || !std::isfinite(jm.weight))
      return make_error(ErrorCode::Format, "joint '" + jm.joint + "' has an invalid weight", map.source);
    const auto uj = static_cast<size_t>(*j);
    weight_of[uj] = jm.weight;
    if (jm.point) {
      auto s = c.slot(*jm.point, "point of joint " + jm.joint);
      if (!s) return s.error();
      point_of[uj] = *s;
    }
    for (size_t r = 0; r < jm.refs.size(); ++r) {
      const auto& ref = jm.refs[r];
      const std::string what = jm.joint + " reference " + std::to_string(r);
      auto w = c.rig_world(ref.rig, what);
      if (!w) return w.error();
      if (w->norm() < 1e-9)
        return make_error(ErrorCode::Format, "reference " + what + " has zero length on the rig's rest pose",
                          map.source);
      if (!(ref.rig.free_twist_from_deg >= 0.0 && ref.rig.free_twist_from_deg <= 180.0))
        return make_error(ErrorCode::Format,
                          "reference " + what + ": free_twist_from_deg must be in [0, 180] degrees", map.source);
      SolvePlan::Ref out;
      out.weight = ref.weight * jm.weight;
      out.label = what;
      const Quat rest_world_rot = math::rotation_of(skel.rest_world()[uj]);
      out.rest_dir_local = rest_world_rot.conjugate() * w->normalized();
      if (ref.points.kind == keypoints::PointVector::Kind::Points) {
        auto f = c.slot(ref.points.from, what);
        if (!f) return f.error();
        auto t = c.slot(ref.points.to, what);
        if (!t) return t.error();
        out.from = *f;
        out.to = *t;
        if (ref.rig.kind == keypoints::RigVector::Kind::Joints) {
          // Bone tails of leaves are estimates: such lengths count only when nothing better exists.
          const bool uses_tail = ref.rig.from_tail || ref.rig.to_tail;
          (uses_tail ? tail_lengths : explicit_lengths).push_back({*j, {w->norm(), {*f, *t}}});
        }
      } else {
        auto a = c.slot(ref.points.a, what);
        if (!a) return a.error();
        auto b = c.slot(ref.points.b, what);
        if (!b) return b.error();
        auto cc = c.slot(ref.points.c, what);
        if (!cc) return cc.error();
        out.bend = true;
        if (ref.rig.kind == keypoints::RigVector::Kind::Bend) {
          auto from = c.joint(ref.rig.from, what);
          if (!from) return from.error();
          auto to = c.joint(ref.rig.to, what);
          if (!to) return to.error();
          const Vec3 bone = c.rest_end(*to, false) - c.rest_end(*from, ref.rig.from_tail);
          if (bone.norm() > 1e-9 && ref.rig.free_twist_from_deg > 0.0) {
            out.bend_sign_check = true;
            out.bend_twist_free = ref.rig.free_twist_from_deg < 180.0;
            out.bend_free_cos = out.bend_twist_free ? std::cos(ref.rig.free_twist_from_deg * std::numbers::pi / 180.0) : -1.0;
            out.bend_bone_local = rest_world_rot.conjugate() * bone.normalized();
          }
        }
        out.from = *a;
        out.to = *b;
        out.c = *cc;
      }
      explicit_refs[uj].push_back(out);
    }
  }

  // Automatic references: nearest descendants with a point, one search per child branch,
  // stopping at joints that carry explicit references.
  std::vector<std::vector<SolvePlan::Ref>> auto_refs(static_cast<size_t>(n));
  std::vector<std::pair<int, SolvePlan::LengthPair>> length_pairs;
  std::vector<int> branches(static_cast<size_t>(n), 0);
  // The map's root point stands for root_point_on_rig (a humanoid's hip centre), not for the root
  // joint's origin, which often sits higher (CesiumMan's, RiggedFigure's): automatic references
  // of that root start at root_point_on_rig, so that the subject's hip-centre → hip directions pair
  // with the rig's hip-centre → hip directions rather than ones tilted by tens of degrees.
  int named_root = -1;
  Vec3 named_root_origin = Vec3::Zero();
  if (!map.root.empty() && !map.root_point_on_rig.empty()) {
    auto r = c.joint(map.root, "root");
    if (!r) return r.error();
    named_root = *r;
    for (const auto& name : map.root_point_on_rig) {
      auto j = c.joint(name, "root_point_on_rig");
      if (!j) return j.error();
      named_root_origin += c.rest_end(*j, false);
    }
    named_root_origin /= static_cast<double>(map.root_point_on_rig.size());
  }
  for (int j = 0; j < n; ++j) {
    const auto uj = static_cast<size_t>(j);
    if (!point_of[uj]) continue;
    const Vec3 origin = j == named_root ? named_root_origin : c.rest_end(j, false);
    const Quat rest_world_rot = math::rotation_of(skel.rest_world()[uj]);
    for (int child : skel.children(j)) {
      std::vector<int> stack{child};
      bool branch_used = false;
      while (!stack.empty()) {
        const int k = stack.back();
        stack.pop_back();
        const auto uk = static_cast<size_t>(k);
        if (point_of[uk]) {
          const Vec3 d = c.rest_end(k, false) - origin;
          if (d.norm() > 1e-9) {
            SolvePlan::Ref r;
            r.rest_dir_local = rest_world_rot.conjugate() * d.normalized();
            r.from = *point_of[uj];
            r.to = *point_of[uk];
            r.weight = weight_of[uj];
            r.label = skel.name(j) + " -> " + skel.name(k);
            auto_refs[uj].push_back(r);
            length_pairs.push_back({j, {d.norm(), {*point_of[uj], *point_of[uk]}}});
            branch_used = true;
          }
          continue;
        }
        if (!explicit_refs[uk].empty()) continue;
        for (int g : skel.children(k)) stack.push_back(g);
      }
      if (branch_used) ++branches[uj];
    }
  }

  // Root: the map's choice, else the shallowest joint with a point and two or more mapped
  // branches (hips of a humanoid, the pelvis of a quadruped), else the shallowest with a point.
  if (!map.root.empty()) {
    auto r = c.joint(map.root, "root");
    if (!r) return r.error();
    plan.root_joint = *r;
  } else {
    int best = -1, best_depth = 1 << 30;
    for (int pass = 0; pass < 2 && best < 0; ++pass)
      for (int j = 0; j < n; ++j) {
        if (!point_of[static_cast<size_t>(j)]) continue;
        if (pass == 0 && branches[static_cast<size_t>(j)] < 2) continue;
        const int d = depth_of(skel, j);
        if (d < best_depth) best = j, best_depth = d;
      }
    plan.root_joint = best;
  }
  if (plan.root_joint >= 0 && point_of[static_cast<size_t>(plan.root_joint)]) {
    plan.root_point = *point_of[static_cast<size_t>(plan.root_joint)];
    plan.has_root_point = true;
    if (!map.root_point_on_rig.empty()) {
      Vec3 mean = Vec3::Zero();
      for (const auto& name : map.root_point_on_rig) {
        auto j = c.joint(name, "root_point_on_rig");
        if (!j) return j.error();
        mean += c.rest_end(*j, false);
      }
      mean /= static_cast<double>(map.root_point_on_rig.size());
      plan.root_point_local = math::transform_point(
          Mat4(skel.rest_world()[static_cast<size_t>(plan.root_joint)].inverse()), mean);
    }
  }
  std::vector<bool> above_root(static_cast<size_t>(n), false);
  if (plan.root_joint >= 0)
    for (int a = skel.parent(plan.root_joint); a >= 0; a = skel.parent(a)) above_root[static_cast<size_t>(a)] = true;

  // Only bones the solver moves measure the subject (above the root, lengths may be animated).
  // The root's own pairs are skipped too: its point (a hip centre) and the rig's root joint need
  // not be the same place.
  length_pairs.insert(length_pairs.end(), explicit_lengths.begin(), explicit_lengths.end());
  auto take = [&](const std::vector<std::pair<int, SolvePlan::LengthPair>>& pairs) {
    for (const auto& [j, lp] : pairs)
      if (!above_root[static_cast<size_t>(j)] && j != plan.root_joint) plan.length_pairs.push_back(lp);
  };
  if (!map.scale_chains.empty()) {
    for (size_t i = 0; i < map.scale_chains.size(); ++i) {
      const auto& sc = map.scale_chains[i];
      if (!(sc.rig_length > 0.0) || !std::isfinite(sc.rig_length) || sc.points.size() < 2)
        return make_error(ErrorCode::Format,
                          "scale chain " + std::to_string(i) + " needs a rig_length > 0 and at least two points",
                          map.source);
      SolvePlan::LengthPair lp;
      lp.rig_length = sc.rig_length;
      for (const auto& pe : sc.points) {
        auto sl = c.slot(pe, "scale chain " + std::to_string(i));
        if (!sl) return sl.error();
        lp.chain.push_back(*sl);
      }
      plan.length_pairs.push_back(std::move(lp));
    }
  } else {
    // Joint-to-joint lengths first; estimated bone tails only when nothing better exists.
    take(length_pairs);
    if (plan.length_pairs.empty()) take(tail_lengths);
  }
  for (int j = 0; j < n; ++j) {
    const auto uj = static_cast<size_t>(j);
    if (above_root[uj]) continue;
    auto& pj = plan.joints[uj];
    pj.ref_begin = static_cast<int>(plan.refs.size());
    for (auto& r : auto_refs[uj]) plan.refs.push_back(r);
    for (auto& r : explicit_refs[uj]) plan.refs.push_back(r);
    pj.ref_count = static_cast<int>(plan.refs.size()) - pj.ref_begin;
    pj.driven = pj.ref_count > 0;
    pj.multi = pj.ref_count > 1;
    if (pj.driven) plan.driven_joints.push_back(j);
  }
  if (plan.driven_joints.empty())
    return make_error(ErrorCode::InvalidArgument,
                      "the map drives no joint of this rig (no joint has a reference with known points)",
                      map.source);
  return plan;
}

SolveWorkspace::SolveWorkspace(const skeleton::Skeleton& skel) { reset(skel); }

void SolveWorkspace::reset(const skeleton::Skeleton& skel) {
  const auto n = static_cast<size_t>(skel.joint_count());
  previous_local.resize(n);
  for (size_t j = 0; j < n; ++j) previous_local[j] = skel.rest_local(static_cast<int>(j)).rotation;
  previous_root_translation = Vec3::Constant(std::nan(""));
  started = false;
  world_rotation.assign(n, Quat::Identity());
  world.assign(n, Mat4::Identity());
  from.reserve(64);
  to.reserve(64);
  weights.reserve(64);
}

namespace {

struct PointEval {
  Vec3 p = Vec3::Zero();
  float conf = 0.0f;
};

PointEval eval(const SolvePlan& plan, SolvePlan::PointSlot s, std::span<const Vec3> pts,
               std::span<const float> conf) {
  const int* idx = plan.point_indices.data() + s.begin;
  if (s.count == 1) {  // most slots: one point, no mean (x / 1 == x, so the same bits)
    const auto k = static_cast<size_t>(idx[0]);
    return {pts[k], std::min(1.0f, conf[k])};
  }
  PointEval e;
  e.conf = 1.0f;
  for (int i = 0; i < s.count; ++i) {
    const auto k = static_cast<size_t>(idx[i]);
    e.p += pts[k];
    e.conf = std::min(e.conf, conf[k]);
  }
  e.p /= static_cast<double>(std::max(1, s.count));
  return e;
}

}  // namespace

Status attach_joints(SolvePlan& plan, const skeleton::Skeleton& skel, std::span<const std::pair<int, int>> joint_to) {
  const int n = skel.joint_count();
  std::vector<SolvePlan::Attachment> attachments;
  std::vector<int> of_joint(static_cast<size_t>(n), -1);
  for (const auto& [j, to] : joint_to) {
    const std::string what = "joint " + std::to_string(j) + " to joint " + std::to_string(to);
    if (j < 0 || j >= n || to < 0 || to >= n)
      return make_error(ErrorCode::InvalidArgument, "attachment of " + what + ": no such joint", "attach_joints");
    if (j == to || of_joint[static_cast<size_t>(j)] >= 0)
      return make_error(ErrorCode::InvalidArgument,
                        "attachment of " + what + ": a joint is attached to itself or twice", "attach_joints");
    for (int a = to; a >= 0; a = skel.parent(a))
      if (a == j)
        return make_error(ErrorCode::InvalidArgument,
                          "attachment of " + skel.name(j) + " to its own descendant " + skel.name(to), "attach_joints");
    SolvePlan::Attachment at;
    at.joint = j;
    at.to = to;
    const Mat4 to_from_joint =
        skel.rest_world()[static_cast<size_t>(to)].inverse() * skel.rest_world()[static_cast<size_t>(j)];
    at.to_from_joint_rest.translation = math::translation_of(to_from_joint);
    at.to_from_joint_rest.rotation = math::rotation_of(to_from_joint);
    at.to_from_joint_rest.scale = Vec3::Constant(to_from_joint.block<3, 1>(0, 0).norm());
    of_joint[static_cast<size_t>(j)] = static_cast<int>(attachments.size());
    attachments.push_back(at);
  }
  // Solve order: a joint after its parent and after its virtual parent (Kahn, lowest index first).
  std::vector<int> order;
  std::vector<bool> placed(static_cast<size_t>(n), false);
  while (order.size() < static_cast<size_t>(n)) {
    bool progress = false;
    for (int j = 0; j < n; ++j) {
      if (placed[static_cast<size_t>(j)]) continue;
      const int p = skel.parent(j);
      const int a = of_joint[static_cast<size_t>(j)];
      const int t = a >= 0 ? attachments[static_cast<size_t>(a)].to : -1;
      if ((p >= 0 && !placed[static_cast<size_t>(p)]) || (t >= 0 && !placed[static_cast<size_t>(t)])) continue;
      placed[static_cast<size_t>(j)] = true;
      order.push_back(j);
      progress = true;
    }
    if (!progress)
      return make_error(ErrorCode::InvalidArgument, "attachments form a cycle", "attach_joints");
  }
  if (attachments.empty()) {
    plan.attachments.clear();
    plan.attachment_of_joint.clear();
    plan.order.clear();
    return Ok{};
  }
  plan.attachments = std::move(attachments);
  plan.attachment_of_joint = std::move(of_joint);
  plan.order = std::move(order);
  return Ok{};
}

void follow_attachments(const skeleton::Skeleton& skel, const SolvePlan& plan, skeleton::Pose& pose,
                        std::span<Mat4> world) {
  if (plan.attachments.empty()) return;
  const int n = skel.joint_count();
  assert(static_cast<int>(pose.local.size()) == n && static_cast<int>(world.size()) == n);
  for (int i = 0; i < n; ++i) {
    const int j = plan.order.empty() ? i : plan.order[static_cast<size_t>(i)];
    const auto uj = static_cast<size_t>(j);
    const int p = skel.parent(j);
    const Mat4& world_from_parent = p < 0 ? skel.world_from_root_parent(j) : world[static_cast<size_t>(p)];
    const int a = plan.attachment_of_joint[uj];
    math::Transform& local = pose.local[uj];
    if (a >= 0) {
      const SolvePlan::Attachment& at = plan.attachments[static_cast<size_t>(a)];
      const Mat4 rigid = world[static_cast<size_t>(at.to)] * at.to_from_joint_rest.to_matrix();
      local.translation = math::transform_point(Mat4(world_from_parent.inverse()), math::translation_of(rigid));
      if (!plan.joints[uj].driven)
        local.rotation = (math::rotation_of(world_from_parent).conjugate() * math::rotation_of(rigid)).normalized();
    }
    world[uj] = world_from_parent * local.to_matrix();
  }
}

void attach_joint_limits(SolvePlan& plan, const filter::JointLimits& limits) {
  plan.limits = limits.limits;
  plan.limit_softness_rad = limits.softness_rad;
  plan.limit_of_joint.assign(plan.joints.size(), -1);
  for (size_t k = 0; k < plan.limits.size(); ++k) {
    const int j = plan.limits[k].joint;
    if (j >= 0 && static_cast<size_t>(j) < plan.joints.size()) plan.limit_of_joint[static_cast<size_t>(j)] = static_cast<int>(k);
  }
}

FrameReport solve_frame(const skeleton::Skeleton& skel, const SolvePlan& plan, const SolveParams& params,
                        double root_scale, std::span<const Vec3> points, std::span<const float> confidence,
                        SolveWorkspace& ws, skeleton::Pose& out_pose) {
  const int n = skel.joint_count();
  assert(static_cast<int>(out_pose.local.size()) == n);
  assert(points.size() == confidence.size());
  FrameReport report;
  const auto min_conf = static_cast<float>(params.min_confidence);
  for (int i = 0; i < n; ++i) {
    const int j = plan.order.empty() ? i : plan.order[static_cast<size_t>(i)];
    const auto uj = static_cast<size_t>(j);
    const int p = skel.parent(j);
    const Mat4& real_world_from_parent = p < 0 ? skel.world_from_root_parent(j) : ws.world[static_cast<size_t>(p)];
    const Quat real_world_rot_parent =
        p < 0 ? plan.root_parent_rotation[uj] : ws.world_rotation[static_cast<size_t>(p)];
    // An attached joint is solved in its virtual parent's frame, from its rest offset to it.
    const int ai = plan.attachment_of_joint.empty() ? -1 : plan.attachment_of_joint[uj];
    const SolvePlan::Attachment* at = ai >= 0 ? &plan.attachments[static_cast<size_t>(ai)] : nullptr;
    const Mat4& world_from_parent = at ? ws.world[static_cast<size_t>(at->to)] : real_world_from_parent;
    const Quat world_rot_parent = at ? ws.world_rotation[static_cast<size_t>(at->to)] : real_world_rot_parent;
    const math::Transform& rest = at ? at->to_from_joint_rest : skel.rest_local(j);
    math::Transform local = rest;
    // The previous frame's rotation (in the frame above), or the rest rotation on the first frame.
    const Quat& previous = at && !ws.started ? rest.rotation : ws.previous_local[uj];

    const SolvePlan::Joint& pj = plan.joints[uj];
    if (pj.driven) {
      // Scratch written by index (sized once; no per-reference capacity checks).
      const auto ref_count = static_cast<size_t>(pj.ref_count);
      if (ws.weights.size() < ref_count) {
        ws.from.resize(ref_count);
        ws.to.resize(ref_count);
        ws.weights.resize(ref_count);
      }
      size_t valid = 0;
      const Quat parent_from_world = world_rot_parent.conjugate();
      const Quat& rest_rot = rest.rotation;
      int strongest = -1;
      for (int r = 0; r < pj.ref_count; ++r) {
        const SolvePlan::Ref& ref = plan.refs[static_cast<size_t>(pj.ref_begin + r)];
        const PointEval a = eval(plan, ref.from, points, confidence);
        const PointEval b = eval(plan, ref.to, points, confidence);
        if (a.conf < min_conf || b.conf < min_conf) continue;
        Vec3 target = b.p - a.p;
        double w = ref.weight;
        if (ref.bend) {
          const PointEval cc = eval(plan, ref.c, points, confidence);
          if (cc.conf < min_conf) continue;
          const Vec3 u = b.p - a.p, v = cc.p - b.p;
          const double nu = u.norm(), nv = v.norm();
          if (nu < 1e-9 || nv < 1e-9) continue;
          target = u.cross(v) / (nu * nv);
          const double sine = target.norm();
          if (sine < params.min_bend_sine) continue;
          w *= sine;
          if (ref.bend_sign_check && (!ref.bend_twist_free || u.dot(v) > ref.bend_free_cos * nu * nv)) {
            // The rig's hinge with the bone swung (no twist) from rest (a knee) or from the
            // previous frame's rotation (a small bend of a free-twist hinge: an elbow) onto the
            // subject's bone, in the posed parent's frame: a subject normal pointing away from it
            // (more than 90° of twist) is read as the limb bent the other way (docs/feet-and-depth.md).
            // A free-twist hinge bent free_twist_from_deg or more skips this: it bends its own way.
            const Quat& base = ref.bend_twist_free ? previous : rest_rot;
            if (ref.bend_twist_free) ++report.continued;
            const Vec3 expected =
                math::swing_rotation(base * ref.bend_bone_local, parent_from_world * u) * (base * ref.rest_dir_local);
            if ((parent_from_world * target).dot(expected) < 0.0) target = -target;
          }
        }
        if (!(target.norm() > 1e-9) || !target.allFinite() || !(w > 0.0)) continue;
        if (strongest < 0 || w > ws.weights[static_cast<size_t>(strongest)]) strongest = static_cast<int>(valid);
        ws.from[valid] = ref.rest_dir_local;  // in the joint's frame; rotated below
        ws.to[valid] = parent_from_world * target;
        ws.weights[valid] = w;
        ++valid;
      }
      if (valid == 0) {
        local.rotation = previous;
        ++report.held;
      } else {
        // Rest directions in the parent's frame with the joint at its rest rotation.
        for (size_t k = 0; k < valid; ++k) ws.from[k] = rest_rot * ws.from[k];
        bool done = false;
        if (valid >= 2) {
          const math::WahbaSolution sol = math::solve_wahba(std::span<const Vec3>(ws.from.data(), valid),
                                                            std::span<const Vec3>(ws.to.data(), valid),
                                                            std::span<const double>(ws.weights.data(), valid));
          if (sol.well_posed) {
            local.rotation = (sol.rotation * rest_rot).normalized();
            ++report.wahba;
            done = true;
          }
        }
        if (!done) {
          const auto s = static_cast<size_t>(strongest);
          if (pj.multi) {
            // Keep the previous frame's twist: swing from the previous orientation.
            const Quat& prev = previous;
            const Vec3 dir_prev = prev * (rest_rot.conjugate() * ws.from[s]);
            local.rotation = (math::swing_rotation(dir_prev, ws.to[s]) * prev).normalized();
            ++report.fallback;
          } else {
            local.rotation = (math::swing_rotation(ws.from[s], ws.to[s]) * rest_rot).normalized();
            ++report.swing;
          }
        }
      }
      if (!at && !plan.limit_of_joint.empty() && plan.limit_of_joint[uj] >= 0)
        filter::apply_joint_limit(plan.limits[static_cast<size_t>(plan.limit_of_joint[uj])], plan.limit_softness_rad,
                                  local.rotation);
      ws.previous_local[uj] = local.rotation;
    }

    if (j == plan.root_joint && plan.has_root_point) {
      // After the rotation: the rig's root point must land on the target, wherever the root
      // joint's own origin is relative to it.
      const PointEval e = eval(plan, plan.root_point, points, confidence);
      if (e.conf >= min_conf && e.p.allFinite()) {
        const Vec3 target_world = root_scale * e.p;
        const Vec3 offset = local.rotation * local.scale.cwiseProduct(plan.root_point_local);
        local.translation = math::transform_point(Mat4(world_from_parent.inverse()), target_world) - offset;
        ws.previous_root_translation = local.translation;
      } else if (ws.previous_root_translation.allFinite()) {
        local.translation = ws.previous_root_translation;
      }
    }

    // World matrices are read for the root joint's parent (the root translation above; its
    // ancestors come before it, parents first) and, on rigs with attached joints, for their
    // real and virtual parents: other joints skip the 4×4 products.
    if (j < plan.root_joint || !plan.attachments.empty()) ws.world[uj] = world_from_parent * local.to_matrix();
    ws.world_rotation[uj] = world_rot_parent * local.rotation;
    if (at) {
      // Back to the real parent's frame: parent_from_joint = (world_from_parent)⁻¹ · world_from_joint.
      math::Transform real = skel.rest_local(j);
      real.translation = math::transform_point(Mat4(real_world_from_parent.inverse()), math::translation_of(ws.world[uj]));
      real.rotation = (real_world_rot_parent.conjugate() * ws.world_rotation[uj]).normalized();
      local = real;
    }
    out_pose.local[uj] = local;
  }
  ws.started = true;
  return report;
}

double subject_chain_length(const SolvePlan& plan, size_t pair, std::span<const Vec3> points,
                            std::span<const float> confidence, double min_confidence) {
  const auto min_conf = static_cast<float>(min_confidence);
  const SolvePlan::LengthPair& lp = plan.length_pairs[pair];
  double len = 0.0;
  for (size_t k = 0; k + 1 < lp.chain.size(); ++k) {
    const PointEval a = eval(plan, lp.chain[k], points, confidence);
    const PointEval b = eval(plan, lp.chain[k + 1], points, confidence);
    if (a.conf < min_conf || b.conf < min_conf) return std::nan("");
    len += (b.p - a.p).norm();
  }
  return len;
}

double root_scale_from_lengths(const SolvePlan& plan, std::span<const double> subject_lengths) {
  assert(subject_lengths.size() == plan.length_pairs.size());
  double rig = 0.0, subject = 0.0;
  for (size_t i = 0; i < plan.length_pairs.size(); ++i) {
    const double len = subject_lengths[i];
    if (!(len > 1e-9) || !(plan.length_pairs[i].rig_length > 1e-9)) continue;
    rig += plan.length_pairs[i].rig_length;
    subject += len;
  }
  return subject > 0.0 ? rig / subject : 1.0;
}

double estimate_root_scale(const SolvePlan& plan, const keypoints::KeypointClip& clip, const SolveParams& params) {
  if (params.root_scale > 0.0) return params.root_scale;
  const auto np = static_cast<size_t>(clip.point_count());
  std::vector<double> lengths, medians(plan.length_pairs.size(), std::nan(""));
  for (size_t i = 0; i < plan.length_pairs.size(); ++i) {
    lengths.clear();
    for (size_t f = 0; f < static_cast<size_t>(clip.frame_count()); ++f) {
      const double len = subject_chain_length(plan, i, std::span<const Vec3>(clip.positions.data() + f * np, np),
                                              std::span<const float>(clip.confidence.data() + f * np, np),
                                              params.min_confidence);
      if (!std::isnan(len)) lengths.push_back(len);
    }
    if (lengths.empty()) continue;
    std::nth_element(lengths.begin(), lengths.begin() + static_cast<long>(lengths.size() / 2), lengths.end());
    medians[i] = lengths[lengths.size() / 2];
  }
  return root_scale_from_lengths(plan, medians);
}

namespace {

// True when solving frame `f` from a fresh workspace gives what any workspace state would: no
// driven joint held or falling back on the previous frame's rotation, no bend signed by it, and the root translation
// (when the plan places the root) taken from this frame's points. Then the state after `f` is
// the serial solve's too, so a frame range can start there.
bool starts_fresh(const skeleton::Skeleton& skel, const SolvePlan& plan, const SolveParams& params,
                  double root_scale, const keypoints::KeypointClip& clip, size_t f, SolveWorkspace& ws,
                  skeleton::Pose& pose) {
  const auto np = static_cast<size_t>(clip.point_count());
  ws.reset(skel);
  const FrameReport r = solve_frame(skel, plan, params, root_scale,
                                    std::span<const Vec3>(clip.positions.data() + f * np, np),
                                    std::span<const float>(clip.confidence.data() + f * np, np), ws, pose);
  const bool places_root = plan.has_root_point && plan.root_joint >= 0;
  return r.held == 0 && r.fallback == 0 && r.continued == 0 &&
         (!places_root || ws.previous_root_translation.allFinite());
}

}  // namespace

Result<SolvedClip> solve_clip(const skeleton::Skeleton& skel, const SolvePlan& plan,
                              const keypoints::KeypointClip& clip, const SolveParams& params,
                              const std::function<void(int, int)>& progress) {
  KEYRIG_TRY_STATUS(params.validate());
  const int np = clip.point_count();
  if (plan.point_indices.empty() && np == 0)
    return make_error(ErrorCode::InvalidArgument, "the keypoint clip has no points", clip.source);
  if (plan.point_count != np)
    return make_error(ErrorCode::InvalidArgument,
                      "the plan was compiled for " + std::to_string(plan.point_count) + " points, the clip has " +
                          std::to_string(np),
                      clip.source);
  SolvedClip out;
  out.times_s = clip.times_s;
  out.rotation_joints = plan.driven_joints;
  for (const SolvePlan::Attachment& at : plan.attachments) {
    out.translation_joints.push_back(at.joint);
    if (std::find(out.rotation_joints.begin(), out.rotation_joints.end(), at.joint) == out.rotation_joints.end())
      out.rotation_joints.push_back(at.joint);
  }
  std::sort(out.rotation_joints.begin(), out.rotation_joints.end());
  std::sort(out.translation_joints.begin(), out.translation_joints.end());
  out.root_joint = plan.has_root_point ? plan.root_joint : -1;
  out.root_scale = estimate_root_scale(plan, clip, params);
  const auto nf = static_cast<size_t>(clip.frame_count());
  const size_t nd = out.rotation_joints.size();
  const size_t nt = out.translation_joints.size();
  out.rotations.resize(nf * nd);
  out.translations.resize(nf * nt);
  if (out.root_joint >= 0) out.root_translations.resize(nf);

  // Frame ranges, one per thread. solve_frame carries state from frame to frame (held joints,
  // twist fallbacks, small elbow bends signed by the previous twist, the last root translation),
  // so a range starts only at a frame that starts_fresh(), searched from its even share onwards
  // (up to kMaxSearch frames: arms held nearly straight for longer give no split); where none is
  // found the range joins the previous one. Each range is then solved exactly as
  // the serial loop would, and the result does not depend on the thread count.
  constexpr size_t kMinFramesPerThread = 2048;
  constexpr size_t kMaxSearch = 4096;  // frames tried per split before giving up on it
  const size_t want = std::min(static_cast<size_t>(resolve_threads(params.threads)),
                               std::max<size_t>(1, nf / kMinFramesPerThread));
  std::vector<size_t> starts{0};
  if (want > 1) {
    SolveWorkspace probe(skel);
    skeleton::Pose pose = skeleton::rest_pose(skel);
    for (size_t t = 1; t < want; ++t) {
      const size_t nominal = t * nf / want, limit = std::min((t + 1) * nf / want, nominal + kMaxSearch);
      for (size_t f = std::max(nominal, starts.back() + 1); f < limit; ++f)
        if (starts_fresh(skel, plan, params, out.root_scale, clip, f, probe, pose)) {
          starts.push_back(f);
          break;
        }
    }
  }
  starts.push_back(nf);
  const size_t ranges = starts.size() - 1;

  std::vector<FrameReport> totals(ranges);
  std::atomic<size_t> done{0};
  const size_t step = std::max<size_t>(1, nf / 100);
  parallel_for(ranges, static_cast<int>(ranges), [&](size_t r_begin, size_t r_end) {
    SolveWorkspace ws(skel);
    skeleton::Pose pose = skeleton::rest_pose(skel);
    for (size_t r = r_begin; r < r_end; ++r) {
      for (size_t f = starts[r]; f < starts[r + 1]; ++f) {
        const size_t base = f * static_cast<size_t>(np);
        const FrameReport rep = solve_frame(
            skel, plan, params, out.root_scale,
            std::span<const Vec3>(clip.positions.data() + base, static_cast<size_t>(np)),
            std::span<const float>(clip.confidence.data() + base, static_cast<size_t>(np)), ws, pose);
        totals[r] += rep;
        for (size_t k = 0; k < nd; ++k)
          out.rotations[f * nd + k] = pose.local[static_cast<size_t>(out.rotation_joints[k])].rotation;
        if (out.root_joint >= 0)
          out.root_translations[f] = pose.local[static_cast<size_t>(out.root_joint)].translation;
        for (size_t k = 0; k < nt; ++k)
          out.translations[f * nt + k] = pose.local[static_cast<size_t>(out.translation_joints[k])].translation;
        const size_t d = done.fetch_add(1, std::memory_order_relaxed) + 1;
        // Only the caller's thread (range 0) reports; the last call comes after the join.
        if (progress && r == 0 && d % step == 0 && d < nf) progress(static_cast<int>(d), static_cast<int>(nf));
      }
    }
  });
  for (const FrameReport& t : totals) out.totals += t;
  keep_sign_continuity(out);
  if (progress && nf > 0) progress(static_cast<int>(nf), static_cast<int>(nf));
  return out;
}

void keep_sign_continuity(SolvedClip& solved) {
  // One serial pass: each frame's choice depends on the previous frame's final sign.
  const size_t nd = solved.rotation_joints.size();
  if (nd == 0) return;
  const size_t nf = solved.rotations.size() / nd;
  for (size_t f = 1; f < nf; ++f)
    for (size_t k = 0; k < nd; ++k) {
      Quat& q = solved.rotations[f * nd + k];
      if (q.dot(solved.rotations[(f - 1) * nd + k]) < 0.0) q.coeffs() *= -1.0;
    }
}

void pose_at(const skeleton::Skeleton& skel, const SolvedClip& solved, int frame, skeleton::Pose& out_pose) {
  out_pose = skeleton::rest_pose(skel);
  const size_t nd = solved.rotation_joints.size();
  const auto f = static_cast<size_t>(frame);
  for (size_t k = 0; k < nd; ++k)
    out_pose.local[static_cast<size_t>(solved.rotation_joints[k])].rotation = solved.rotations[f * nd + k];
  if (solved.root_joint >= 0)
    out_pose.local[static_cast<size_t>(solved.root_joint)].translation = solved.root_translations[f];
  const size_t nt = solved.translation_joints.size();
  for (size_t k = 0; k < nt; ++k)
    out_pose.local[static_cast<size_t>(solved.translation_joints[k])].translation = solved.translations[f * nt + k];
}

}  // namespace keyrig::solve
