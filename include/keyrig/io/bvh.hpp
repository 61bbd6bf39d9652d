// keyrig/io/bvh.hpp — reading and writing BVH (Biovision Hierarchy) motion files, and BVH as a
// keypoint source.
//
// Frames and units: BVH is Y-up and right-handed like keyrig, so no axis conversion happens.
// Lengths (OFFSET, position channels) are multiplied by `metres_per_unit` (default 0.01: the
// file is in centimetres; CMU files from cgspeed use "CMU units", about 0.0564 m). Angles are
// degrees in the file and radians / unit quaternions in keyrig. Euler angles exist only here.
//
// Rotation convention: the rotation channels of a joint, in the order of its CHANNELS line, form
// an intrinsic sequence: "Zrotation Xrotation Yrotation" with values z, x, y means
// parent_from_joint rotation R = Rz(z) · Rx(x) · Ry(y) (each an active, right-handed rotation,
// math/conventions.hpp). Position channels replace the matching component of the joint's OFFSET
// in that frame (what Blender and the Bandai Namco data assume); absent components keep OFFSET.
//
// Skeleton built by the reader: one joint per ROOT/JOINT, in file order (parents first;
// Skeleton::source_index(i) = i). rest_local: translation = OFFSET in metres, rotation identity,
// scale 1. End Site blocks are not joints: their OFFSET becomes the leaf's tail_local
// (an OFFSET of 0 0 0, as in CMU's head and Bandai's hands, gives no direction: build_skeleton's
// estimate is used).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/io/limits.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/skeleton/animation.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::io {

enum class BvhChannel { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

// "Xposition" ... "Zrotation" (the spelling used in files).
const char* to_string(BvhChannel channel);

struct BvhClip {
  skeleton::Skeleton skeleton;
  // One Rotation channel per joint and one Translation channel per joint that has position
  // channels; every channel has one LINEAR key per frame at times frame * frame_time_s.
  // Values are parent_from_joint components (metres, quaternions x, y, z, w).
  skeleton::Animation animation;
  double frame_time_s = 0.0;  // "Frame Time:" (> 0)
  int frame_count = 0;        // "Frames:" (≥ 1), equal to the number of data rows
  // Channel layout as read: channels[joint] lists that joint's CHANNELS in file order; the data
  // row holds them joint by joint in skeleton order.
  std::vector<std::vector<BvhChannel>> channels;
  std::string path;  // as given (used in messages), or the name passed for memory input

  double fps() const { return 1.0 / frame_time_s; }
};

struct BvhReadOptions {
  // Metres per file length unit. Default 0.01 (centimetres). Must be finite and > 0.
  double metres_per_unit = 0.01;
  // The file's up axis: "+y" (default, the BVH norm) or "+z" (e.g. video2bvh's output). A z-up
  // file keeps its joint data as read; the root gets world_from_root_parent = the rotation
  // (x, y, z) → (x, z, −y), so FK world positions are in keyrig's +Y-up frame.
  std::string up = "+y";
  Limits limits{};  // max_file_bytes, max_joints (ROOT/JOINT entries), max_frames

  // InvalidArgument when metres_per_unit is not finite and positive or up is not "+y"/"+z".
  [[nodiscard]] Status validate() const;
};

// Reads a BVH file. Accepts LF or CRLF, tabs or spaces, any order and subset of the six channel
// names per joint (each name at most once), End Site blocks. Errors, with `where` =
// "file:line:column" or "file:line":
//  * Io: missing or unreadable file (read_bvh only).
//  * Parse: missing HIERARCHY or MOTION, unexpected token, unbalanced braces, truncated file,
//    a value that is not a number.
//  * Format: unknown or repeated channel name, wrong number of values on a data row ("expected
//    N, got M"), NaN or Inf, Frames count different from the number of rows, Frames < 1,
//    Frame Time ≤ 0, duplicate joint names.
//  * Unsupported: more than one ROOT ("multiple roots are not supported").
//  * Limit: file larger than limits.max_file_bytes, more joints than max_joints, more frames
//    than max_frames.
//  * InvalidArgument: options fail validate().
// Allocates; safe on untrusted input (no recursion, every count checked).
Result<BvhClip> read_bvh(const std::string& path, const BvhReadOptions& options = {});
Result<BvhClip> read_bvh_from_memory(std::span<const std::byte> bytes, const std::string& name,
                                     const BvhReadOptions& options = {});

// The local pose (parent_from_joint, metres) of every frame, straight from the keys (no
// interpolation). Size clip.frame_count; each Pose has skeleton.joint_count() transforms.
std::vector<skeleton::Pose> bvh_frame_poses(const BvhClip& clip);

// BVH as a keypoint source: one point per joint, named after it, at the joint's world origin by
// FK in every frame (metres, +Y up). Confidence 1, fps = 1 / frame_time_s, times_s = frame *
// frame_time_s, layout "custom", source = clip.path. Allocates.
keypoints::KeypointClip bvh_to_keypoints(const BvhClip& clip);

struct BvhWriteOptions {
  // Metres per written length unit. Default 0.01 (centimetres). Finite and > 0.
  double metres_per_unit = 0.01;
  // Digits after the decimal point for every number (fixed notation). Default 6; range 6..12.
  int decimals = 6;
  // A non-root joint gets position channels (6 channels) only when its BVH offset must change
  // over the clip by more than this many metres; otherwise it gets 3 rotation channels.
  double position_tolerance_m = 1e-6;

  [[nodiscard]] Status validate() const;  // InvalidArgument naming the bad field
};

// Writes `frames` (local poses of `skel`, one per frame, frame_time_s apart) as BVH, atomically
// (io::write_file_atomic). Layout: the root has OFFSET 0 0 0 and 6 channels "Xposition Yposition
// Zposition Zrotation Xrotation Yrotation" holding its world position (Blender treats root
// positions as absolute); every other joint has 3 channels "Zrotation Xrotation Yrotation" (plus
// "Xposition Yposition Zposition" first when its offset animates, see position_tolerance_m).
//
// BVH rest rotations are identity, while skeletons from glTF have arbitrary rest rotations. The
// writer therefore uses, for each joint, a BVH frame with the joint's origin and the rotation
// world_from_joint · (rest world rotation)⁻¹, which is the identity at rest. OFFSET = the joint's
// rest world position minus its parent's, End Site OFFSET = the leaf's tail_local in world
// axes at rest. Reading the result back and running FK gives the same joint world positions
// (within the printed precision) for every frame, whatever the rest rotations and the root's
// world_from_root_parent; joint orientations about the bone are kept too.
// Euler angles are extracted in ZXY order, robust at gimbal lock (x = ±90°).
// Errors: InvalidArgument (frame_time_s not > 0, no frames, a pose of the wrong size, non-finite
// numbers, bad options), Unsupported (more than one root), Io (writing failed). Allocates.
Status write_bvh(const std::string& path, const skeleton::Skeleton& skel, double frame_time_s,
                 std::span<const skeleton::Pose> frames, const BvhWriteOptions& options = {});
// The same text, returned instead of written.
Result<std::string> format_bvh(const skeleton::Skeleton& skel, double frame_time_s,
                               std::span<const skeleton::Pose> frames,
                               const BvhWriteOptions& options = {});

}  // namespace keyrig::io
