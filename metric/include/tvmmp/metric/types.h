// Eigen aliases used across the metric (one place, as coal's data_types.h).
#pragma once

#include <Eigen/Core>

namespace tvmmp {

using Vector2d = Eigen::Vector2d;
using Vector3d = Eigen::Vector3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using VectorXd = Eigen::VectorXd;
using Matrix3d = Eigen::Matrix3d;
using MatrixXd = Eigen::MatrixXd;
using Vector2i = Eigen::Vector2i;
using Vector3i = Eigen::Vector3i;
using Matrix3Xd = Eigen::Matrix3Xd;

}  // namespace tvmmp
