#include "fixtures.hpp"

#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"

namespace keyrig::bench {

namespace {

template <class T>
T or_die(Result<T> r, const char* what) {
  if (!r) {
    std::fprintf(stderr, "bench fixture %s: %s\n", what, r.error().to_string().c_str());
    std::abort();
  }
  return std::move(*r);
}

SolveFixture finish(std::string label, skeleton::Skeleton skel, keypoints::KeypointClip clip,
                    const keypoints::JointMap& map, const math::Mat3* body_axes) {
  SolveFixture f{std::move(label), std::move(skel), std::move(clip), {}, {}, 1.0};
  f.plan = or_die(solve::compile_plan(f.skeleton, map, f.clip.names, body_axes), "compile_plan");
  f.root_scale = solve::estimate_root_scale(f.plan, f.clip, f.params);
  return f;
}

}  // namespace

const char* to_string(BenchFilter f) {
  switch (f) {
    case BenchFilter::None: return "none";
  }
  return "?";
}

void filter_frame(FilterState& state, std::span<math::Vec3> points, std::span<float> confidence) {
  switch (state.kind) {
    case BenchFilter::None:
      (void)points;
      (void)confidence;
      return;
  }
}

const SolveFixture& synthetic_solve_fixture(int joints) {
  static std::map<int, std::unique_ptr<SolveFixture>> cache;
  auto& slot = cache[joints];
  if (!slot) {
    demo::SyntheticRig rig = or_die(demo::make_synthetic_rig(joints, 1200, 60.0), "synthetic rig");
    slot = std::make_unique<SolveFixture>(finish("synthetic " + std::to_string(joints) + " joints",
                                                 std::move(rig.skeleton), std::move(rig.clip), rig.map, nullptr));
  }
  return *slot;
}

const SolveFixture& mediapipe_humanoid_fixture() {
  static std::unique_ptr<SolveFixture> f;
  if (!f) {
    skeleton::Skeleton skel = or_die(skeleton::build_skeleton(demo::build_humanoid_desc()), "demo humanoid");
    demo::SyntheticMotion motion;
    motion.duration_s = 60.0;
    keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip(motion);
    pipeline::MapChoice choice = or_die(pipeline::choose_map(skel, clip), "choose_map");
    const math::Mat3* axes = choice.body_axes ? &*choice.body_axes : nullptr;
    f = std::make_unique<SolveFixture>(finish("demo humanoid, MediaPipe-33", std::move(skel), std::move(clip),
                                              choice.map, axes));
  }
  return *f;
}

skin::SkinnedMesh make_skinned_mesh(const skeleton::Skeleton& skel, size_t vertex_count) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> joint(0, skel.joint_count() - 1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), w(0.05f, 1.0f);
  skin::SkinnedMesh m;
  m.name = "bench mesh";
  m.positions.resize(vertex_count);
  m.normals.resize(vertex_count);
  m.joints.resize(vertex_count);
  m.weights.resize(vertex_count);
  for (size_t v = 0; v < vertex_count; ++v) {
    const int j0 = joint(rng);
    const math::Vec3f origin = math::translation_of(skel.rest_world()[static_cast<size_t>(j0)]).cast<float>();
    m.positions[v] = origin + 0.05f * math::Vec3f(u(rng), u(rng), u(rng));
    m.normals[v] = math::Vec3f(u(rng), u(rng), u(rng) + 2.0f).normalized();
    float sum = 0.0f;
    for (size_t k = 0; k < 4; ++k) {
      m.joints[v][k] = static_cast<std::uint16_t>(k == 0 ? j0 : joint(rng));
      m.weights[v][k] = w(rng);
      sum += m.weights[v][k];
    }
    for (float& x : m.weights[v]) x /= sum;
  }
  return m;
}

}  // namespace keyrig::bench
