/*
 * exp(A) of a 3x3 matrix by Higham's scaling and squaring (SIAM J. Matrix Anal. Appl. 26,
 * 2005, Algorithm 2.3): the diagonal Pade approximant r_m of degree m in {3, 5, 7, 9, 13},
 * the smallest whose backward-error bound theta_m covers ||A||_1; beyond theta_13 the matrix
 * is scaled by 2^-s and the result squared s times. The Pade system (V - U) X = V + U is
 * solved by LU with partial pivoting. (scipy's expm is the 2009 refinement of the same
 * algorithm; tests/fmu_src/test_c_guidance.py measures the agreement.)
 */
#include <math.h>
#include <string.h>

#include "expm3.h"

typedef double Mat[3][3];

static void mul(const Mat x, const Mat y, Mat out) {
    Mat r;
    int i, j, k;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double s = 0.0;
            for (k = 0; k < 3; k++) s += x[i][k] * y[k][j];
            r[i][j] = s;
        }
    memcpy(out, r, sizeof r);
}

static double norm1(const Mat x) {
    double best = 0.0;
    int i, j;
    for (j = 0; j < 3; j++) {
        double s = 0.0;
        for (i = 0; i < 3; i++) s += fabs(x[i][j]);
        if (s > best || s != s) best = s;
    }
    return best;
}

/* solve P X = Q for X (3x3), partial pivoting; P is overwritten */
static void solve(Mat p, Mat q, Mat x) {
    int perm[3] = {0, 1, 2}, i, j, k;
    for (k = 0; k < 3; k++) {
        int piv = k;
        for (i = k + 1; i < 3; i++) if (fabs(p[i][k]) > fabs(p[piv][k])) piv = i;
        if (piv != k) {
            double tmp[3];
            memcpy(tmp, p[k], sizeof tmp); memcpy(p[k], p[piv], sizeof tmp); memcpy(p[piv], tmp, sizeof tmp);
            memcpy(tmp, q[k], sizeof tmp); memcpy(q[k], q[piv], sizeof tmp); memcpy(q[piv], tmp, sizeof tmp);
            i = perm[k]; perm[k] = perm[piv]; perm[piv] = i;
        }
        for (i = k + 1; i < 3; i++) {
            double f = p[i][k] / p[k][k];
            for (j = k; j < 3; j++) p[i][j] -= f * p[k][j];
            for (j = 0; j < 3; j++) q[i][j] -= f * q[k][j];
        }
    }
    for (j = 0; j < 3; j++)
        for (i = 2; i >= 0; i--) {
            double s = q[i][j];
            for (k = i + 1; k < 3; k++) s -= p[i][k] * x[k][j];
            x[i][j] = s / p[i][i];
        }
}

static const double B3[] = {120.0, 60.0, 12.0, 1.0};
static const double B5[] = {30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0};
static const double B7[] = {17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0};
static const double B9[] = {17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0,
                            2162160.0, 110880.0, 3960.0, 90.0, 1.0};
static const double B13[] = {64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
                             1187353796428800.0, 129060195264000.0, 10559470521600.0,
                             670442572800.0, 33522128640.0, 1323241920.0, 40840800.0, 960960.0,
                             16380.0, 182.0, 1.0};
static const double THETA[] = {1.495585217958292e-2, 2.539398330063230e-1, 9.504178996162932e-1,
                               2.097847961257068e0, 5.371920351148152e0};

void expm3(const double a_in[3][3], double out[3][3]) {
    Mat a, pw[7], u, v, p, q, x;
    const double *b;
    int m, s = 0, i, j, k;
    double nrm;
    memcpy(a, a_in, sizeof a);
    nrm = norm1(a);
    if (!isfinite(nrm)) {
        for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) out[i][j] = NAN;
        return;
    }
    if (nrm <= THETA[0]) { m = 3; b = B3; }
    else if (nrm <= THETA[1]) { m = 5; b = B5; }
    else if (nrm <= THETA[2]) { m = 7; b = B7; }
    else if (nrm <= THETA[3]) { m = 9; b = B9; }
    else {
        m = 13; b = B13;
        s = (int)ceil(log2(nrm / THETA[4]));
        if (s < 0) s = 0;
        for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) a[i][j] = ldexp(a[i][j], -s);
    }
    /* pw[k] = A^(2k): pw[0] = I, pw[1] = A^2, pw[2] = A^4, pw[3] = A^6 */
    memset(pw, 0, sizeof pw);
    for (i = 0; i < 3; i++) pw[0][i][i] = 1.0;
    mul(a, a, pw[1]);
    for (k = 2; k <= (m == 13 ? 3 : (m - 1) / 2); k++) mul(pw[k - 1], pw[1], pw[k]);
    if (m < 13) {
        Mat uo;
        memset(uo, 0, sizeof uo);
        memset(v, 0, sizeof v);
        for (k = 0; 2 * k <= m; k++)
            for (i = 0; i < 3; i++)
                for (j = 0; j < 3; j++) {
                    v[i][j] += b[2 * k] * pw[k][i][j];
                    if (2 * k + 1 <= m) uo[i][j] += b[2 * k + 1] * pw[k][i][j];
                }
        mul(a, uo, u);
    } else {
        Mat t1, t2;
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                t1[i][j] = b[13] * pw[3][i][j] + b[11] * pw[2][i][j] + b[9] * pw[1][i][j];
                t2[i][j] = b[12] * pw[3][i][j] + b[10] * pw[2][i][j] + b[8] * pw[1][i][j];
            }
        mul(pw[3], t1, t1);
        mul(pw[3], t2, t2);
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                t1[i][j] += b[7] * pw[3][i][j] + b[5] * pw[2][i][j] + b[3] * pw[1][i][j]
                            + b[1] * pw[0][i][j];
                v[i][j] = t2[i][j] + b[6] * pw[3][i][j] + b[4] * pw[2][i][j]
                          + b[2] * pw[1][i][j] + b[0] * pw[0][i][j];
            }
        mul(a, t1, u);
    }
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) { p[i][j] = v[i][j] - u[i][j]; q[i][j] = v[i][j] + u[i][j]; }
    solve(p, q, x);
    for (k = 0; k < s; k++) mul(x, x, x);
    memcpy(out, x, sizeof x);
}
