// The HIWIN A/B/C orientation codec.
//
// HIWIN controllers report and accept a tool orientation as three angles A, B, C in degrees. The
// convention used by community code that has driven real arms (see shared/HIWIN.md) is fixed-axis
// X-Y-Z: R = Rz(C) * Ry(B) * Rx(A). This file is the only place that knows it; everything else
// works with rotation matrices. Pure functions, thread-safe.
#pragma once

#include "lib/geometry/pose.hpp"

namespace parapick::geometry {

/// A tool pose as the controller spells it: position in mm, orientation A/B/C in degrees.
struct XyzAbc {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double z_mm = 0.0;
  double a_deg = 0.0;
  double b_deg = 0.0;
  double c_deg = 0.0;
};

/// R = Rz(C) * Ry(B) * Rx(A), angles in degrees.
Matrix3d rotation_from_abc_deg(double a_deg, double b_deg, double c_deg);

/// The inverse of rotation_from_abc_deg, returned as (A, B, C) in degrees with B in [-90, 90] and
/// A, C in (-180, 180]. At the gimbal lock (|B| = 90 degrees) only A - C (B = +90) or A + C
/// (B = -90) is defined; A is then reported as 0 and C carries the whole turn, so that
/// rotation_from_abc_deg(abc_deg_from_rotation(R)) == R always holds.
Vector3d abc_deg_from_rotation(const Matrix3d& rotation);

Pose pose_from_xyzabc(const XyzAbc& xyzabc);
XyzAbc xyzabc_from_pose(const Pose& pose);

}  // namespace parapick::geometry
