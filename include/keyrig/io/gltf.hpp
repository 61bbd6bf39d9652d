// keyrig/io/gltf.hpp — reading skinned glTF 2.0 models (.gltf/.glb) and writing them back with
// one new animation.
//
// Frames and units: glTF's own (metres, +Y up, right-handed) equal keyrig's internal frame, so
// no axis conversion happens here. Node transforms above the skin's joints are folded into
// Skeleton::world_from_root_parent. Safe on untrusted input: every index, accessor range and
// byteStride is checked; errors name the file and a JSON pointer (`fox.glb: /accessors/7`).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/io/limits.hpp"
#include "keyrig/skeleton/animation.hpp"
#include "keyrig/skeleton/skeleton.hpp"
#include "keyrig/skin/lbs.hpp"

namespace keyrig::io {

struct GltfModel {
  std::string path;                 // as given (used in messages and for the animation name)
  bool binary = false;              // source was GLB
  int skin_index = 0;               // the glTF skin the skeleton was built from
  skeleton::Skeleton skeleton;      // joints in parents-first order; source_index() = node index
  std::vector<skin::SkinnedMesh> meshes;       // primitives skinned by that skin (bind space)
  std::vector<skeleton::Animation> animations; // channels that target skeleton joints
  std::vector<std::string> animation_names;    // all glTF animations, in file order
  std::vector<std::byte> source;    // the file's bytes, kept for export_gltf_with_animation
};

struct GltfLoadOptions {
  Limits limits{};
  int skin = 0;  // which skin to build the skeleton from
};

// Loads a model. Errors: Io, Parse (not JSON / truncated GLB), Format (bad index, accessor out of
// range, missing skin), Unsupported (non-uniform joint scale, a non-joint node between joints),
// Limit. Allocates.
Result<GltfModel> load_gltf(const std::string& path, const GltfLoadOptions& options = {});
Result<GltfModel> load_gltf_from_memory(std::span<const std::byte> bytes, const std::string& name,
                                        const GltfLoadOptions& options = {});

// One animation to append. Rotations are parent_from_joint rotations (x, y, z, w when written),
// translations parent_from_joint translations in metres; all frame-major.
struct NewAnimation {
  std::string name;
  std::vector<double> times_s;                 // strictly increasing
  std::vector<int> rotation_joints;            // Skeleton joint indices
  std::vector<math::Quat> rotations;           // [frame * rotation_joints.size() + k]
  std::vector<int> translation_joints;         // usually just the root
  std::vector<math::Vec3> translations;        // [frame * translation_joints.size() + k]
};

// Writes `model` unchanged plus `anim` appended as the last animation, as GLB when out_path ends
// in .glb and as glTF (JSON, buffers embedded as data: URIs) when it ends in .gltf. Atomic:
// out_path is complete or untouched. Errors: InvalidArgument (bad sizes, unknown extension),
// Io. The result passes the Khronos glTF-Validator with 0 errors.
Status export_gltf_with_animation(const GltfModel& model, const NewAnimation& anim,
                                  const std::string& out_path);

}  // namespace keyrig::io
