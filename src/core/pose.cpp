#include "voxplore/core/pose.hpp"

#include <cmath>
#include <sstream>

#include <Eigen/SVD>

#include "voxplore/core/error.hpp"

namespace voxplore {

std::string rigidTransformError(const Transform& T, double tol) {
  const Eigen::Matrix4d& M = T.matrix();
  if (!M.allFinite()) return "contains NaN or infinite entries";
  if (std::abs(M(3, 0)) > tol || std::abs(M(3, 1)) > tol || std::abs(M(3, 2)) > tol || std::abs(M(3, 3) - 1.0) > tol)
    return "last row is not [0 0 0 1]";
  const Mat3 R = M.block<3, 3>(0, 0);
  const double orth_err = (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
  if (orth_err > tol) {
    std::ostringstream os;
    os << "rotation is not orthonormal (max |R^T R - I| = " << orth_err << ", allowed " << tol << ")";
    return os.str();
  }
  const double det = R.determinant();
  if (det < 0.0) return "rotation is a reflection (det R = " + std::to_string(det) + ")";
  return {};
}

void requireRigidTransform(const Transform& T, const char* what, double tol) {
  const std::string err = rigidTransformError(T, tol);
  if (!err.empty()) throw InvalidArgument(std::string(what) + " is not a rigid transform: " + err);
}

Transform orthonormalisedPose(const Transform& T, const char* what, double tol) {
  if (rigidTransformError(T).empty()) return T;  // exact to 1e-6: as given, bit for bit
  requireRigidTransform(T, what, tol);
  const Eigen::JacobiSVD<Mat3> svd(T.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Transform out = Transform::Identity();
  out.linear() = svd.matrixU() * svd.matrixV().transpose();  // det +1: T's determinant is positive
  out.translation() = T.translation();
  return out;
}

Mat3 R_BC_optical() {
  Mat3 R;
  // Columns: x_C (right) = -y_B, y_C (down) = -z_B, z_C (optical axis) = x_B.
  R << 0, 0, 1,
      -1, 0, 0,
       0, -1, 0;
  return R;
}

Transform bodyPose(const Vec3& p_W, double yaw_rad, double pitch_rad, double roll_rad) {
  Transform T = Transform::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch_rad, Vec3::UnitY()) *
                Eigen::AngleAxisd(roll_rad, Vec3::UnitX()))
                   .toRotationMatrix();
  T.translation() = p_W;
  return T;
}

Transform cameraPose(const Vec3& p_W, double yaw_rad, double elevation_rad) {
  Transform T = bodyPose(p_W, yaw_rad, -elevation_rad, 0.0);
  T.linear() = T.linear() * R_BC_optical();
  return T;
}

}  // namespace voxplore
