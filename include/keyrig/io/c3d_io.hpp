// keyrig/io/c3d_io.hpp — C3D motion-capture files (optical markers) as keypoint clips.
//
// Reads the 512-byte header, the parameter section (groups and parameters) and the 3D point
// data; analog samples stored between the point frames are skipped. Accepted: Intel
// (little-endian, processor type 84) files with integer (POINT:SCALE > 0) or float
// (POINT:SCALE < 0) point data. DEC (85) and SGI/MIPS (86) files are rejected as Unsupported.
//
// Parameters win over the header where both exist: POINT:USED (point count), POINT:FRAMES
// (frame count; TRIAL:ACTUAL_START_FIELD/ACTUAL_END_FIELD when it overflows 16 bits),
// POINT:SCALE, POINT:RATE, POINT:DATA_START. Names from POINT:LABELS (+ LABELS2, LABELS3 …),
// trimmed; an empty or absent label becomes "point<N>" (1-based) and a repeated one gets "_2",
// "_3" … so names stay unique.
//
// Confidence from each point's 4th word (residual and camera mask): negative = the point was
// not seen in that frame → confidence 0 and position (0, 0, 0); otherwise 1 (the residual's size
// is not mapped to a confidence: systems scale it differently).
//
// Units and axes: POINT:UNITS "mm" (the C3D default when absent), "cm" or "m" → metres. The lab
// frame is taken as +Z up unless `up` says "+y"; "+z" is converted to keyrig's +Y up by the
// right-handed rotation (x, y, z) → (x, z, −y), a proper rotation (no mirroring). The lab's
// horizontal axes are kept as they are, so a subject need not face +Z. Times are frame / rate,
// starting at 0 whatever the file's first frame number.
//
// Errors name the file and the place (`walk.c3d: header byte 2`, `walk.c3d: parameter
// POINT:SCALE`, `walk.c3d: frame 12, point 3 (LASI)`): Parse for a file that is not C3D or is
// cut short (data ending before the last frame, unless allow_truncated), Format for
// inconsistent values (counts, rates, NaN/Inf in a seen point), Unsupported for DEC/MIPS files
// and unknown units, Limit for io::Limits. Safe on untrusted input.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/io/limits.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::io {

struct C3dReadOptions {
  std::string up = "+z";         // the lab's up axis: "+z" (default) or "+y"
  bool allow_truncated = false;  // keep the complete frames of a file cut short (else Parse)
  Limits limits{};
};

// A C3D file read into a clip, with the header facts that explain it.
struct C3dClip {
  keypoints::KeypointClip clip;  // metres, +Y up, layout "custom", names = labels
  std::string units;             // POINT:UNITS as written ("mm" when absent)
  double metres_per_unit = 0.001;
  bool float_data = true;        // POINT:SCALE < 0
  double scale = -1.0;           // POINT:SCALE
  int first_frame = 1;           // header word 4 (1-based frame number of the first frame)
  int frames_declared = 0;       // POINT:FRAMES (or the header), before any truncation
  int analog_words_per_frame = 0;  // header word 3: analog samples skipped per point frame
};

Result<C3dClip> read_c3d(const std::string& path, const C3dReadOptions& options = {});
// `bytes` are not retained; `name` is used in Error::where and clip.source.
Result<C3dClip> read_c3d_from_memory(std::span<const std::byte> bytes, const std::string& name,
                                     const C3dReadOptions& options = {});

}  // namespace keyrig::io
