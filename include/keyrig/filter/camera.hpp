// keyrig/filter/camera.hpp — a pinhole camera that saw a monocular keypoint clip, fitted from the
// clip's 3D keypoints and their 2D image points (keypoints/image_points.hpp).
//
// Frames and units:
// * keyrig frame: metres, right-handed, +Y up (the clip's frame, math/conventions.hpp).
// * camera frame: metres, origin at the optical centre, x to the image's right, y to the image's
//   bottom, z forward along the optical axis (the OpenCV convention; right-handed).
//   p_camera = camera_from_keyrig · p_keyrig + t_f, where the rotation is one per clip and the
//   translation t_f one per frame (the tracker's 3D is root-relative or drifts: where the subject
//   is relative to the camera is re-fitted on every frame).
// * image: pixels, origin top-left, (u, v) = principal_px + focal_px · (x / z, y / z).
// The default orientation is the one keyrig's readers give a monocular source: the camera looks
// along keyrig −Z with the image's x on +X and its y on −Y (MediaPipe's (x, −y, −z)), i.e.
// camera_from_keyrig = diag(1, −1, −1).
//
// What is fitted: the rotation (per clip, optional) by alternating per-frame scales and an
// orthogonal Procrustes step on the scaled-orthographic model (centred 2D ≈ s_f · R₁₂ · centred
// 3D), which a depth compression along the optical axis does not bias; the translation per frame
// by linear least squares (the image-space residual, re-weighted once by each point's depth). The
// focal length is not observable from near-orthographic views of a subject at an unknown distance
// (it trades off against the distance), so it comes from a stated field of view, by default 60°
// across the longer image side (a phone's main camera or a webcam); the principal point is the
// image centre.
#pragma once

#include <span>

#include "keyrig/core/result.hpp"
#include "keyrig/keypoints/image_points.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::filter {

struct PinholeCamera {
  double focal_px = 1.0;                                        // > 0
  math::Vec2 principal_px = math::Vec2::Zero();                 // pixels
  math::Mat3 camera_from_keyrig = math::Vec3(1, -1, -1).asDiagonal();  // rotation (see above)

  // Pixel of a point given in the camera frame (z > 0).
  math::Vec2 project(const math::Vec3& p_camera) const {
    return principal_px + focal_px * math::Vec2(p_camera.x() / p_camera.z(), p_camera.y() / p_camera.z());
  }
  // Unit direction, in the keyrig frame, of the ray from the optical centre through `pixel`.
  math::Vec3 ray_keyrig(const math::Vec2& pixel) const {
    const math::Vec2 n = (pixel - principal_px) / focal_px;
    return (camera_from_keyrig.transpose() * math::Vec3(n.x(), n.y(), 1.0)).normalized();
  }
  // The optical axis (viewing direction) in the keyrig frame.
  math::Vec3 axis_keyrig() const { return camera_from_keyrig.row(2).transpose(); }
  // The optical centre in the keyrig frame for a frame's translation t.
  math::Vec3 centre_keyrig(const math::Vec3& t) const { return -(camera_from_keyrig.transpose() * t); }
};

// focal = (longer side / 2) / tan(fov / 2), the field of view across the longer image side.
double focal_from_fov(double fov_rad, int width_px, int height_px);

struct CameraFitParams {
  double fov_deg = 60.0;      // across the longer image side; in (0, 180)
  bool fit_rotation = true;   // false: the default orientation, diag(1, −1, −1)
  double min_confidence = 0.5;  // 3D and 2D points below it are not used
  // Errors (InvalidArgument): fov outside (0, 180), min_confidence outside [0, 1].
  [[nodiscard]] Status validate() const;
};

// The camera of a clip. Frames with fewer than 4 points confident in 3D and 2D are not used for
// the rotation. Errors: those of params.validate() and keypoints::check_image_points; NotFound
// when no frame has 4 such points (the rotation cannot be fitted; with fit_rotation false, never).
Result<PinholeCamera> fit_camera(const keypoints::KeypointClip& clip, const keypoints::ImagePoints& image,
                                 const CameraFitParams& params = {});

// One frame's translation t (camera frame, metres) for the camera's rotation: the points
// (keyrig frame) with 3D confidence and 2D confidence ≥ min_confidence. False (t untouched) when
// fewer than 2 points qualify or the fit puts the subject behind the camera. Does not allocate.
bool fit_frame_translation(const PinholeCamera& camera, std::span<const math::Vec3> points,
                           std::span<const float> confidence, std::span<const math::Vec2> pixels,
                           std::span<const float> pixel_confidence, double min_confidence, math::Vec3& t);

// Reprojection error of a clip against its image points (pixels), with each frame's translation
// fitted by fit_frame_translation: root mean square and median over the points confident in 3D
// and 2D of the frames that have a translation.
struct ReprojectionError {
  double rms_px = 0.0, median_px = 0.0;
  long points = 0;
  int frames = 0;  // frames with a fitted translation
};
ReprojectionError reprojection_error(const keypoints::KeypointClip& clip, const keypoints::ImagePoints& image,
                                     const PinholeCamera& camera, double min_confidence = 0.5);

}  // namespace keyrig::filter
