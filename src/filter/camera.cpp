#include "keyrig/filter/camera.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace keyrig::filter {

using math::Vec2;
using math::Vec3;

double focal_from_fov(double fov_rad, int width_px, int height_px) {
  return 0.5 * static_cast<double>(std::max(width_px, height_px)) / std::tan(0.5 * fov_rad);
}

Status CameraFitParams::validate() const {
  if (!(fov_deg > 0.0 && fov_deg < 180.0))
    return make_error(ErrorCode::InvalidArgument, "camera field of view must be in (0, 180) degrees", "--camera-fov");
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0))
    return make_error(ErrorCode::InvalidArgument, "min_confidence must be in [0, 1]", "CameraFitParams");
  return Ok{};
}

namespace {

using Mat23 = Eigen::Matrix<double, 2, 3>;

// Frame f of a clip and of its image points: 3D points, their confidence, pixels, theirs.
struct FrameViews {
  std::span<const Vec3> points;
  std::span<const float> confidence;
  std::span<const Vec2> pixels;
  std::span<const float> pixel_confidence;
};
FrameViews frame_views(const keypoints::KeypointClip& clip, const keypoints::ImagePoints& image, int f) {
  const size_t n = static_cast<size_t>(clip.point_count());
  const size_t base = static_cast<size_t>(f) * n;
  return {std::span<const Vec3>(clip.positions).subspan(base, n),
          std::span<const float>(clip.confidence).subspan(base, n),
          std::span<const Vec2>(image.pixels).subspan(base, n),
          std::span<const float>(image.confidence).subspan(base, n)};
}

// The 2×3 matrix with orthonormal rows nearest to `b` (orthogonal Procrustes: U Vᵀ of its SVD).
Mat23 nearest_orthonormal_rows(const Mat23& b) {
  const Eigen::JacobiSVD<Mat23> svd(b, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().leftCols<2>().transpose();
}

// Gauss–Newton on the perspective reprojection error over the rotation, R ← exp([ω]×) R, and every
// frame's translation, with the translations eliminated per frame (Schur complement: a 3×3 system
// for ω); the translations are then re-fitted (fit_frame_translation). The scaled-orthographic
// start is biased by the perspective of a subject close to the camera.
void refine_rotation(const keypoints::KeypointClip& clip, const keypoints::ImagePoints& image, double min_confidence,
                     PinholeCamera& cam) {
  using Mat3 = Eigen::Matrix3d;
  const size_t n = static_cast<size_t>(clip.point_count());
  for (int iter = 0; iter < 10; ++iter) {
    Mat3 s_ww = Mat3::Zero();
    Vec3 g_w = Vec3::Zero();
    for (int f = 0; f < clip.frame_count(); ++f) {
      const auto [points, conf, pixels, pconf] = frame_views(clip, image, f);
      Vec3 t;
      if (!fit_frame_translation(cam, points, conf, pixels, pconf, min_confidence, t)) continue;
      Mat3 a_ww = Mat3::Zero(), a_wt = Mat3::Zero(), a_tt = Mat3::Zero();
      Vec3 b_w = Vec3::Zero(), b_t = Vec3::Zero();
      for (size_t i = 0; i < n; ++i) {
        if (conf[i] < min_confidence || pconf[i] < min_confidence || !points[i].allFinite() || !pixels[i].allFinite())
          continue;
        const Vec3 q = cam.camera_from_keyrig * points[i];
        const Vec3 c = q + t;
        Eigen::Matrix<double, 2, 3> jt;  // d pixel / d t
        jt << 1.0, 0.0, -c.x() / c.z(), 0.0, 1.0, -c.y() / c.z();
        jt *= cam.focal_px / c.z();
        Mat3 minus_q_cross;  // d(q + ω × q)/dω = −[q]×
        minus_q_cross << 0.0, q.z(), -q.y(), -q.z(), 0.0, q.x(), q.y(), -q.x(), 0.0;
        const Eigen::Matrix<double, 2, 3> jw = jt * minus_q_cross;
        const Vec2 r = cam.project(c) - pixels[i];
        a_ww += jw.transpose() * jw;
        a_wt += jw.transpose() * jt;
        a_tt += jt.transpose() * jt;
        b_w += jw.transpose() * r;
        b_t += jt.transpose() * r;
      }
      const Eigen::LDLT<Mat3> tt(a_tt);
      if (tt.info() != Eigen::Success || !(tt.vectorD().minCoeff() > 0.0)) continue;
      s_ww += a_ww - a_wt * tt.solve(a_wt.transpose());
      g_w += b_w - a_wt * tt.solve(b_t);
    }
    const Eigen::LDLT<Mat3> ldlt(s_ww);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0.0)) return;
    const Vec3 omega = -ldlt.solve(g_w);
    if (!omega.allFinite()) return;
    const double angle = omega.norm();
    if (angle > 0.0)
      cam.camera_from_keyrig = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix() * cam.camera_from_keyrig;
    if (angle < 1e-12) return;
  }
}

}  // namespace

Result<PinholeCamera> fit_camera(const keypoints::KeypointClip& clip, const keypoints::ImagePoints& image,
                                 const CameraFitParams& params) {
  KEYRIG_TRY_STATUS(params.validate());
  KEYRIG_TRY_STATUS(keypoints::check_image_points(image, clip));
  PinholeCamera cam;
  cam.focal_px = focal_from_fov(params.fov_deg * std::numbers::pi / 180.0, image.width_px, image.height_px);
  cam.principal_px = Vec2(0.5 * image.width_px, 0.5 * image.height_px);
  if (!params.fit_rotation) return cam;

  // Centred 3D (keyrig) and 2D (pixels) samples of the frames with at least 4 usable points.
  struct Sample {
    Vec3 y;
    Vec2 w;
  };
  std::vector<Sample> samples;
  std::vector<size_t> frame_begin;  // samples of frame k: [frame_begin[k], frame_begin[k + 1])
  const int n = clip.point_count();
  for (int f = 0; f < clip.frame_count(); ++f) {
    const size_t begin = samples.size();
    Vec3 mean3 = Vec3::Zero();
    Vec2 mean2 = Vec2::Zero();
    for (int p = 0; p < n; ++p) {
      const Vec3& x = clip.position(f, p);
      const Vec2& u = image.pixel(f, p);
      if (clip.conf(f, p) < params.min_confidence || image.conf(f, p) < params.min_confidence || !x.allFinite() ||
          !u.allFinite())
        continue;
      samples.push_back({x, u});
      mean3 += x;
      mean2 += u;
    }
    const size_t count = samples.size() - begin;
    if (count < 4) {
      samples.resize(begin);
      continue;
    }
    mean3 /= static_cast<double>(count);
    mean2 /= static_cast<double>(count);
    for (size_t i = begin; i < samples.size(); ++i) {
      samples[i].y -= mean3;
      samples[i].w -= mean2;
    }
    frame_begin.push_back(begin);
  }
  if (frame_begin.empty())
    return make_error(ErrorCode::NotFound,
                      "no frame has 4 points confident in both the keypoints and the image points: the camera "
                      "cannot be fitted",
                      image.source);
  frame_begin.push_back(samples.size());
  const size_t frames = frame_begin.size() - 1;

  // Start: the unconstrained affine fit over all frames (one scale for the clip), its nearest
  // rotation rows; then alternate per-frame scales and the Procrustes step.
  Eigen::Matrix3d yy = Eigen::Matrix3d::Zero();
  Mat23 wy = Mat23::Zero();
  for (const Sample& s : samples) {
    yy += s.y * s.y.transpose();
    wy += s.w * s.y.transpose();
  }
  Mat23 a = nearest_orthonormal_rows(wy * yy.completeOrthogonalDecomposition().pseudoInverse());
  for (int iter = 0; iter < 30; ++iter) {
    Mat23 b = Mat23::Zero();
    for (size_t k = 0; k < frames; ++k) {
      double num = 0.0, den = 0.0;
      for (size_t i = frame_begin[k]; i < frame_begin[k + 1]; ++i) {
        const Vec2 ay = a * samples[i].y;
        num += samples[i].w.dot(ay);
        den += ay.squaredNorm();
      }
      const double scale = den > 0.0 ? std::max(0.0, num / den) : 0.0;
      for (size_t i = frame_begin[k]; i < frame_begin[k + 1]; ++i) b += scale * samples[i].w * samples[i].y.transpose();
    }
    const Mat23 next = nearest_orthonormal_rows(b);
    const double change = (next - a).norm();
    a = next;
    if (change < 1e-12) break;
  }
  const Vec3 r0 = a.row(0).transpose(), r1 = a.row(1).transpose();
  cam.camera_from_keyrig = math::mat3_from_rows(r0, r1, r0.cross(r1));
  refine_rotation(clip, image, params.min_confidence, cam);
  return cam;
}

bool fit_frame_translation(const PinholeCamera& camera, std::span<const Vec3> points, std::span<const float> confidence,
                           std::span<const Vec2> pixels, std::span<const float> pixel_confidence,
                           double min_confidence, Vec3& t) {
  const math::Mat3& r = camera.camera_from_keyrig;
  Vec3 estimate = Vec3::Zero();
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Vec3 rhs = Vec3::Zero();
    int used = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      if (confidence[i] < min_confidence || pixel_confidence[i] < min_confidence || !points[i].allFinite() ||
          !pixels[i].allFinite())
        continue;
      const Vec3 q = r * points[i];
      const Vec2 m = (pixels[i] - camera.principal_px) / camera.focal_px;
      // x'·(q_z + t_z) − (q_x + t_x) = 0 and the same for y': the image error times the depth,
      // divided by the first pass's depth on the second pass.
      double w = 1.0;
      if (pass == 1) {
        const double z = q.z() + estimate.z();
        w = 1.0 / (z * z);
      }
      const Vec3 ax(-1.0, 0.0, m.x()), ay(0.0, -1.0, m.y());
      const double bx = q.x() - m.x() * q.z(), by = q.y() - m.y() * q.z();
      normal += w * (ax * ax.transpose() + ay * ay.transpose());
      rhs += w * (bx * ax + by * ay);
      ++used;
    }
    if (used < 2) return false;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(normal);
    const Vec3 d = ldlt.vectorD();
    if (ldlt.info() != Eigen::Success || !(d.minCoeff() > 1e-12 * d.maxCoeff())) return false;
    const Vec3 next = ldlt.solve(rhs);
    if (!next.allFinite()) return false;
    estimate = next;
    for (size_t i = 0; i < points.size(); ++i)
      if (confidence[i] >= min_confidence && pixel_confidence[i] >= min_confidence && points[i].allFinite() &&
          pixels[i].allFinite() && !((r * points[i]).z() + estimate.z() > 0.0))
        return false;  // a used point behind the camera
  }
  t = estimate;
  return true;
}

ReprojectionError reprojection_error(const keypoints::KeypointClip& clip, const keypoints::ImagePoints& image,
                                     const PinholeCamera& camera, double min_confidence) {
  ReprojectionError out;
  if (!keypoints::check_image_points(image, clip)) return out;
  std::vector<double> errors;
  const size_t n = static_cast<size_t>(clip.point_count());
  double sum2 = 0.0;
  for (int f = 0; f < clip.frame_count(); ++f) {
    const auto [points, conf, pixels, pconf] = frame_views(clip, image, f);
    Vec3 t;
    if (!fit_frame_translation(camera, points, conf, pixels, pconf, min_confidence, t)) continue;
    ++out.frames;
    for (size_t i = 0; i < n; ++i) {
      if (conf[i] < min_confidence || pconf[i] < min_confidence) continue;
      const double e = (camera.project(camera.camera_from_keyrig * points[i] + t) - pixels[i]).norm();
      errors.push_back(e);
      sum2 += e * e;
    }
  }
  out.points = static_cast<long>(errors.size());
  if (errors.empty()) return out;
  out.rms_px = std::sqrt(sum2 / static_cast<double>(errors.size()));
  std::nth_element(errors.begin(), errors.begin() + static_cast<long>(errors.size() / 2), errors.end());
  out.median_px = errors[errors.size() / 2];
  return out;
}

}  // namespace keyrig::filter
