#include "core/rotation.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

void prt_rot_identity(double r[9])
{
    for (int i = 0; i < 9; i++)
        r[i] = (i % 4 == 0) ? 1.0 : 0.0;
}

void prt_rot_axis_angle(const double axis[3], double deg, double r[9])
{
    double len = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    double half = deg * (M_PI / 360.0);
    double s = sin(half) / len;
    double q[4] = {cos(half), axis[0] * s, axis[1] * s, axis[2] * s};
    prt_rot_from_quat(q, r);
}

void prt_rot_from_quat(const double qin[4], double r[9])
{
    double n = sqrt(qin[0] * qin[0] + qin[1] * qin[1] + qin[2] * qin[2] + qin[3] * qin[3]);
    double w = qin[0] / n, x = qin[1] / n, y = qin[2] / n, z = qin[3] / n;
    r[0] = 1 - 2 * (y * y + z * z);
    r[1] = 2 * (x * y - w * z);
    r[2] = 2 * (x * z + w * y);
    r[3] = 2 * (x * y + w * z);
    r[4] = 1 - 2 * (x * x + z * z);
    r[5] = 2 * (y * z - w * x);
    r[6] = 2 * (x * z - w * y);
    r[7] = 2 * (y * z + w * x);
    r[8] = 1 - 2 * (x * x + y * y);
}

void prt_rot_mul(const double a[9], const double b[9], double out[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    for (int i = 0; i < 9; i++)
        out[i] = t[i];
}

void prt_rot_transpose(const double r[9], double out[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = r[3 * j + i];
    for (int i = 0; i < 9; i++)
        out[i] = t[i];
}

void prt_rot_apply(const double r[9], const double v[3], double out[3])
{
    double t[3];
    for (int i = 0; i < 3; i++)
        t[i] = r[3 * i] * v[0] + r[3 * i + 1] * v[1] + r[3 * i + 2] * v[2];
    out[0] = t[0];
    out[1] = t[1];
    out[2] = t[2];
}

bool prt_rot_parse(const char *text, const char *flag, double r[9], prt_error *err)
{
    double v[4];
    const char *p = text;
    for (int i = 0; i < 4; i++) {
        char *end;
        v[i] = strtod(p, &end);
        if (end == p || !isfinite(v[i]))
            return prt_fail(err, "%s: expected AX,AY,AZ,DEG, got '%s'", flag, text);
        p = end;
        if (i < 3) {
            if (*p != ',')
                return prt_fail(err, "%s: expected AX,AY,AZ,DEG, got '%s'", flag, text);
            p++;
        }
    }
    if (*p != '\0')
        return prt_fail(err, "%s: expected AX,AY,AZ,DEG, got '%s'", flag, text);
    if (v[0] == 0 && v[1] == 0 && v[2] == 0)
        return prt_fail(err, "%s: rotation axis is zero in '%s'", flag, text);
    prt_rot_axis_angle(v, v[3], r);
    return true;
}
