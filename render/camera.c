/* Camera and matrices: the design notes' --view AZ,EL,D convention, built
 * like gluLookAt and glFrustum (OpenGL 1.x specification, section 2.11). */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void wss_rd_mat_mul(float out[16], const float a[16], const float b[16])
{
    float t[16];
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++) {
            float s = 0.0f;
            for (int k = 0; k < 4; k++)
                s += a[k * 4 + r] * b[c * 4 + k];
            t[c * 4 + r] = s;
        }
    memcpy(out, t, sizeof t);
}

/* Inverse transpose of the upper 3x3, so normals stay perpendicular under
 * non-uniform scales. n is row-major: n_eye[i] = sum_j n[i * 3 + j] n_obj[j]. */
void wss_rd_normal_matrix(const float mv[16], float n[9])
{
    double a[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            a[r][c] = mv[c * 4 + r];
    double co[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
            co[r][c] = a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1];
        }
    double det = a[0][0] * co[0][0] + a[0][1] * co[0][1] + a[0][2] * co[0][2];
    if (fabs(det) < 1e-300)
        det = 1.0;
    /* inverse = co^T / det; its transpose = co / det */
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            n[r * 3 + c] = (float)(co[r][c] / det);
}

void wss_frustum(double l, double r, double b, double t, double n, double f, float m[16])
{
    memset(m, 0, 16 * sizeof *m);
    m[0] = (float)(2 * n / (r - l));
    m[5] = (float)(2 * n / (t - b));
    m[8] = (float)((r + l) / (r - l));
    m[9] = (float)((t + b) / (t - b));
    m[10] = (float)(-(f + n) / (f - n));
    m[11] = -1.0f;
    m[14] = (float)(-2 * f * n / (f - n));
}

static void normalise(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0)
        for (int i = 0; i < 3; i++)
            v[i] /= l;
}

void wss_camera_view(const double lo[3], const double hi[3], double az, double el,
                     double dist, int width, int height, WssCamera *cam)
{
    const double deg = 3.14159265358979323846 / 180.0;
    double c[3], d[3], diag = 0;
    for (int i = 0; i < 3; i++) {
        c[i] = 0.5 * (lo[i] + hi[i]);
        d[i] = hi[i] - lo[i];
        diag += d[i] * d[i];
    }
    diag = sqrt(diag);
    if (!(diag > 0))
        diag = 1;
    double e[3] = {
        c[0] + dist * diag * cos(el * deg) * sin(az * deg),
        c[1] + dist * diag * sin(el * deg),
        c[2] + dist * diag * cos(el * deg) * cos(az * deg),
    };
    /* gluLookAt: forward f, side s = f x up, u = s x f */
    double f[3] = { c[0] - e[0], c[1] - e[1], c[2] - e[2] };
    normalise(f);
    double up[3] = { 0, 1, 0 };
    double s[3] = { f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2],
                    f[0] * up[1] - f[1] * up[0] };
    if (s[0] * s[0] + s[1] * s[1] + s[2] * s[2] < 1e-20) {
        /* looking straight up or down: any side vector will do */
        s[0] = 1, s[1] = 0, s[2] = 0;
    }
    normalise(s);
    double u[3] = { s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2],
                    s[0] * f[1] - s[1] * f[0] };
    float *v = cam->view;
    memset(v, 0, 16 * sizeof *v);
    for (int i = 0; i < 3; i++) {
        v[i * 4 + 0] = (float)s[i];
        v[i * 4 + 1] = (float)u[i];
        v[i * 4 + 2] = (float)-f[i];
    }
    v[12] = (float)-(s[0] * e[0] + s[1] * e[1] + s[2] * e[2]);
    v[13] = (float)-(u[0] * e[0] + u[1] * e[1] + u[2] * e[2]);
    v[14] = (float)(f[0] * e[0] + f[1] * e[1] + f[2] * e[2]);
    v[15] = 1.0f;

    double n = 0.01 * diag, fa = (dist + 1) * diag;
    double aspect = height > 0 ? (double)width / height : 1.0;
    double top = n * tan(22.5 * deg), right = top * aspect;
    wss_frustum(-right, right, -top, top, n, fa, cam->proj);
    cam->znear = (float)n;
    cam->zfar = (float)fa;
}

int wss_camera_parse_view(const char *s, double *az, double *el, double *dist)
{
    char *end;
    double v[3];
    const char *p = s;
    for (int i = 0; i < 3; i++) {
        v[i] = strtod(p, &end);
        if (end == p || !isfinite(v[i]))
            return WSS_ERR_INVAL;
        if (i < 2) {
            if (*end != ',')
                return WSS_ERR_INVAL;
            p = end + 1;
        } else if (*end != '\0') {
            return WSS_ERR_INVAL;
        }
    }
    if (!(v[2] > 0))
        return WSS_ERR_INVAL;
    *az = v[0], *el = v[1], *dist = v[2];
    return 0;
}
