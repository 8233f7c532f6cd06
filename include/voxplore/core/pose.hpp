// Rigid transforms with frames in their names.
//
// Convention (Drake-like): T_AB maps coordinates of a point expressed in frame B into frame A,
// p_A = T_AB * p_B. World W: x forward, y left, z up at the start pose. Body B: FLU. Camera C:
// optical frame (z along the optical axis, x right, y down).
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace voxplore {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Mat3 = Eigen::Matrix3d;
using Transform = Eigen::Isometry3d;

/// Empty if T is a finite rigid transform (orthonormal rotation with det +1 within `tol`,
/// last row [0 0 0 1]); otherwise a sentence saying what is wrong.
std::string rigidTransformError(const Transform& T, double tol = 1e-6);

/// Throws InvalidArgument naming `what` unless T is a finite rigid transform.
void requireRigidTransform(const Transform& T, const char* what, double tol = 1e-6);

/// Largest deviation from orthonormality (max |RᵀR − I|) of a measured pose that is still
/// taken as a rotation: a pose read from a file with 7 significant digits or built from a
/// float quaternion is off by about 1e-4. Beyond it the matrix is scaled or sheared, not a
/// rotation.
constexpr double kMeasuredPoseTolerance = 1e-3;

/// A measured pose made exactly rigid: a rotation within 1e-6 of orthonormal is kept as it is;
/// one within `tol` is replaced by the nearest rotation (polar decomposition by SVD, which for
/// RᵀR − I = ε differs from the exact rotation by O(ε²)); anything else throws InvalidArgument
/// naming `what` and the figure (rigidTransformError).
Transform orthonormalisedPose(const Transform& T, const char* what, double tol = kMeasuredPoseTolerance);

/// Rotation of the camera optical frame in the FLU body frame (camera looking along x_B).
Mat3 R_BC_optical();

/// Heading of a body: the yaw of R_WB's x axis projected on the horizontal plane, from x_W
/// towards y_W (bodyPose's yaw).
inline double yawOf(const Mat3& R_WB) { return std::atan2(R_WB(1, 0), R_WB(0, 0)); }

/// Pose of a body at p_W with Z-Y-X Euler angles: R_WB = Rz(yaw) * Ry(pitch) * Rx(roll).
/// In FLU a positive pitch lowers the nose.
Transform bodyPose(const Vec3& p_W, double yaw_rad, double pitch_rad = 0.0, double roll_rad = 0.0);

/// T_WC of an optical camera at p_W looking along azimuth `yaw_rad` (from x_W towards y_W)
/// and elevation `elevation_rad` (positive looks up), image rows parallel to the horizon.
Transform cameraPose(const Vec3& p_W, double yaw_rad, double elevation_rad = 0.0);

}  // namespace voxplore
