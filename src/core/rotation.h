/* 3x3 rotations: the axis-angle form of the command line ("AX,AY,AZ,DEG",
 * right-handed, degrees, axis of any non-zero length), quaternions, products.
 * Matrices are row-major double[9]; R applied to a column vector v is R v. */
#ifndef PRT_CORE_ROTATION_H
#define PRT_CORE_ROTATION_H

#include <stdbool.h>

#include "core/error.h"

void prt_rot_identity(double r[9]);
/* Rotation by deg degrees about axis (normalised inside; must be non-zero). */
void prt_rot_axis_angle(const double axis[3], double deg, double r[9]);
/* Unit quaternion (w, x, y, z) to matrix; q is normalised inside. */
void prt_rot_from_quat(const double q[4], double r[9]);
void prt_rot_mul(const double a[9], const double b[9], double out[9]); /* out = a b */
void prt_rot_transpose(const double r[9], double out[9]);              /* = inverse */
void prt_rot_apply(const double r[9], const double v[3], double out[3]);
/* Parses "AX,AY,AZ,DEG" into a matrix; names `flag` in the error. */
bool prt_rot_parse(const char *text, const char *flag, double r[9], prt_error *err);

#endif
