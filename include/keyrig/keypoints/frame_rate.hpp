// keyrig/keypoints/frame_rate.hpp — the two frame rates of a keypoint clip, in Hz (frames per
// second); times in seconds.
//
// - The sample rate, 1 / median(times_s[f+1] − times_s[f]): what the frames really are. Offline
//   filters tie their cut-offs to it; readers set a clip's `fps` from it when the file states none.
//   A median, not a mean over the clip's span, so dropped frames do not lower it.
// - The nominal rate: the clip's stated `fps` when it has one (> 0) and its frames do not
//   contradict it (their median step within 0.5–1.5 of its frame time, what a stream takes as the
//   next frame: a clip built in memory with KeypointClip's default 30 left on 120 Hz times is
//   not designed for 30), else its sample rate. A
//   stream designs its smoothing once for it, before it has seen the frames: keypoints::nominal_fps
//   is the one rule every stream caller takes it by (open_stream from a header, cleanup_clip and
//   `keyrig bench` from a whole clip), so a file posed as a stream and the same file's header
//   opened as a live stream design the same filter.
#pragma once

#include <span>

#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::keypoints {

// 1 / median time step. Returns `fallback` for fewer than 2 frames or a median step that is not
// finite and > 0.
double sample_fps(std::span<const double> times_s, double fallback = 30.0);

// clip.fps when finite, > 0 and not contradicted by the frames (above), else
// sample_fps(clip.times_s, 0); 0 when neither is known.
double nominal_fps(const KeypointClip& clip);
// 1 / nominal_fps(clip) in seconds, the frame time a stream is set up with; 0 when no rate is known.
double nominal_frame_time_s(const KeypointClip& clip);

}  // namespace keyrig::keypoints
