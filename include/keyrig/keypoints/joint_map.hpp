// keyrig/keypoints/joint_map.hpp — a declarative map from keypoints to rig joints.
//
// A JointMap says, per rig joint: which point its origin follows (`point`, used for the root's
// translation and for automatic references), and which *references* orient it. A reference
// pairs a direction on the rig at rest (RigVector) with a direction between keypoints now
// (PointVector); the solver finds each joint's rotation that best aligns all its references
// (weighted Wahba), or the swing for a single one.
//  * Automatic references: a joint with a `point` gets one reference to each nearest
//    descendant joint with a `point` (one per branch; the search stops at joints that have
//    references of their own), so chains and branching bones (hips, chest) need no extra text.
//    The `root` joint's automatic references start at `root_point_on_rig` when it is given (the
//    rig's place for the root's point, e.g. the hip centre), not at the root joint's origin.
//  * Explicit references add what automatic ones cannot see: the hip line, the shoulder line, a
//    bend plane, a head's facing direction.
//  * Marker clusters (`cluster`, ≥ 3 markers on one bone) orient a bone by the best-fit rotation
//    of its markers from a calibration frame (keypoints/marker_cluster.hpp); they are compiled
//    into Direction references before solving.
//  * Joints the map does not drive keep their rest-relative local rotation (they follow their
//    parent).
// Names refer to the rig's joints and to the keypoint clip's point names or to `named_points`.
// Frames: RigVectors are measured on the rig's rest pose (world frame); PointVectors in the
// keypoint clip's frame (keyrig's internal frame, metres).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "keyrig/math/types.hpp"

namespace keyrig::keypoints {

// A point: one keypoint or named point, or the mean of several.
struct PointExpr {
  std::vector<std::string> mean_of;
};

// Directions of the rig's rest body frame, derived from its rest pose: left = left upper leg −
// right upper leg (or the shoulders), up = hips → neck, forward = left × up.
enum class BodyAxis { Left, Right, Up, Down, Forward, Backward };

struct RigVector {
  enum class Kind {
    Joints,    // from joint origin (or bone tail) to joint origin (or bone tail)
    BodyAxis,  // a rest body axis
    Bend,      // rest bend axis of a hinge: cross(direction from → to, axis)
    Direction, // a fixed direction `direction` in the rig's rest world frame (marker clusters)
  };
  Kind kind = Kind::Joints;
  std::string from, to;
  bool from_tail = false, to_tail = false;
  BodyAxis axis = BodyAxis::Left;
  math::Vec3 direction = math::Vec3::Zero();  // Direction: any length but non-zero
  // Bend: which way the subject's bend plane is read (docs/feet-and-depth.md, "Bend references").
  //  * 180 (default; a knee, whose thigh the hip turns by about ±45° only): every bend is
  //    sign-checked against the hinge the upper bone has when only swung from rest onto the
  //    subject's bone; a plane more than 90° round from it is the limb bent the other way (a
  //    backward knee), not a bone twisted that far. Stateless.
  //  * Less (the built-in maps give an elbow 20): the upper bone's twist is free. A bend (angle
  //    between the two segments, degrees) of at least this always bends the hinge towards `axis`,
  //    whatever twist that takes: the shoulder turns the upper arm by up to ±90°, and far from the
  //    rest pose (an arm overhead) the swing from rest is no guide to it. A smaller bend, whose
  //    plane is partly tracker noise, takes the sign nearer the hinge of the previous frame's
  //    twist (the rest pose's on a first frame), so a straightening arm keeps the twist its last
  //    clear bend gave it.
  double free_twist_from_deg = 180.0;
};

struct PointVector {
  enum class Kind {
    Points,  // to − from
    Bend,    // cross(b − a, c − b): the normal of the plane a-b-c (weighted by its sine)
  };
  Kind kind = Kind::Points;
  PointExpr from, to;  // Points
  PointExpr a, b, c;   // Bend
};

struct Reference {
  RigVector rig;
  PointVector points;
  double weight = 1.0;
};

struct JointMapping {
  std::string joint;
  std::optional<PointExpr> point;
  double weight = 1.0;  // scales this joint's automatic references
  std::vector<Reference> refs;
  // Markers rigidly attached to this joint's bone (≥ 3 names of points): the bone turns by the
  // best-fit rotation of these markers from the calibration frame, where the subject is assumed
  // to stand in the rig's rest pose. Compiled by keypoints::expand_marker_clusters.
  std::vector<std::string> cluster;
};

struct JointMap {
  std::string root;  // joint receiving the root translation; empty: chosen automatically
  // Joints whose rest positions' mean is the place on the rig that the root's point stands for
  // (e.g. the upper legs for a hip-centre point); empty: the root joint's own origin.
  std::vector<std::string> root_point_on_rig;
  // Optional measures of size for root_scale: each pairs a length on the rig (metres, rest pose)
  // with a chain of points whose summed segment lengths (median over the clip) is the same
  // length on the subject; root_scale = Σ rig / Σ subject. Humanoid maps use each leg: the rig's
  // hip height above its floor against hip → knee → ankle. Empty: the driven bones below the root.
  struct ScaleChain {
    double rig_length = 0.0;
    std::vector<PointExpr> points;
  };
  std::vector<ScaleChain> scale_chains;
  std::map<std::string, PointExpr> named_points;
  std::vector<JointMapping> joints;
  // Frame of the clip whose marker positions are the clusters' rest positions (default 0).
  int calibration_frame = 0;
  std::string source;  // where the map came from ("built-in humanoid", a file name, "identity")
  // Informational: canonical bones the matcher could not find (written as "unmatched").
  std::vector<std::string> unmatched;
};

}  // namespace keyrig::keypoints
