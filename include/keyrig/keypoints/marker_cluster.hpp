// keyrig/keypoints/marker_cluster.hpp — marker clusters: bones oriented by the markers stuck on them.
//
// A joint's `cluster` (keypoints/joint_map.hpp) names ≥ 3 markers rigidly attached to its bone.
// At the map's `calibration_frame` the subject is assumed to stand in the rig's rest pose, so the
// markers' positions there are their rest positions: later, the bone's world rotation is the
// rest world rotation turned by the best-fit rotation that takes the calibration markers to the
// current ones. The rig's rest heading is the subject's heading at calibration, whatever the lab
// axes (clusters measure motion relative to calibration, not absolute directions).
//
// Compilation: every pair (i, j) of a cluster becomes a Direction reference — rest direction
// m_j − m_i at calibration (keypoint frame = world), target m_j − m_i now — weighted by
// |m_j − m_i|² at calibration (relative to the cluster's mean). For a rigid cluster, the
// solver's weighted Wahba of these unit pairs equals the Kabsch fit of the markers about their
// centroid (Σ_{i<j} |x_j − x_i|² = n Σ_i |x_i − x̄|²), and a missing marker only drops its own pairs.
// Degenerate clusters: when the valid markers of a frame are collinear, the rotation about their
// line is not defined; the solver then swings the bone onto the line and keeps the previous
// frame's twist (its documented fallback), and holds the previous rotation when fewer than two
// markers are seen.
// Frames and units: positions in the clip's frame (keyrig's: metres, +Y up).
#pragma once

#include "keyrig/core/result.hpp"
#include "keyrig/keypoints/joint_map.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::keypoints {

// The map with every cluster replaced by its Direction references (appended to the joint's refs;
// `cluster` emptied). Maps without clusters are returned unchanged. Errors (where = map.source):
// Format when a cluster has fewer than 3 markers or names one twice, when calibration_frame is
// outside the clip, or when a cluster marker is not seen (confidence below `min_confidence`) at
// the calibration frame, or all its markers coincide there; NotFound when a marker is not a
// point of the clip.
Result<JointMap> expand_marker_clusters(const JointMap& map, const KeypointClip& clip,
                                        double min_confidence = 0.5);

bool has_marker_clusters(const JointMap& map);

}  // namespace keyrig::keypoints
