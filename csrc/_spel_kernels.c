/*
 * _spel_kernels: compiled loops over samples for spel's hot paths (see spel/native.py).
 *
 * Each function is the same formulas, in the same order, as the numpy code it stands for, so that the two
 * agree within 1e-9 (tests/test_native.py): spel.kinematics (chain FK, spherical-wrist IK on a path and for
 * one target, pose -> X..W columns) and spel.motion (trapezoid sampling, PTP interpolation, CP poses, the
 * joint path check). Units as there: mm, degrees at the surface, radians inside, SI lengths in the chain.
 *
 * Calling convention: arrays are C-contiguous float64 buffers (int64 where it says so), outputs are
 * preallocated by the caller and written in place; every buffer's size is checked here, so a wrong call raises
 * ValueError instead of touching memory it does not own. Compiled without fast-math or FMA contraction: the
 * same input gives the same bits on every run.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#ifndef SPEL_KERNELS_HASH
#define SPEL_KERNELS_HASH "unknown"
#endif

static const double RAD2DEG = 180.0 / 3.141592653589793;
static const double DEG2RAD = 3.141592653589793 / 180.0;

/* ---- argument helpers ------------------------------------------------------------------------------- */

typedef struct {
    Py_buffer view;
    int held;
} Buf;

static void release(Buf *b, int n) {
    for (int i = 0; i < n; i++)
        if (b[i].held) PyBuffer_Release(&b[i].view);
}

/* A C-contiguous buffer of `count` items of `fmt` ('d' float64, 'q' int64), optionally writable. */
static int get_buf(PyObject *obj, Buf *b, Py_ssize_t count, char fmt, int writable, const char *name) {
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, &b->view, flags) < 0) return -1;
    b->held = 1;
    const char *f = b->view.format ? b->view.format : "B";
    if (*f == '<' || *f == '=' || *f == '@') f++;
    int ok_fmt = (fmt == 'd') ? (f[0] == 'd' && f[1] == 0) : ((f[0] == 'q' || f[0] == 'l') && f[1] == 0);
    if (!ok_fmt || b->view.itemsize != 8) {
        PyErr_Format(PyExc_ValueError, "%s: expected a %s array", name, fmt == 'd' ? "float64" : "int64");
        return -1;
    }
    if (count >= 0 && b->view.len != count * 8) {
        PyErr_Format(PyExc_ValueError, "%s: expected %zd items, got %zd", name, count, b->view.len / 8);
        return -1;
    }
    return 0;
}

/* A writable float64 buffer of whole rows of `width` values; their number in *rows. */
static int get_rows(PyObject *obj, Buf *b, Py_ssize_t width, const char *name, Py_ssize_t *rows) {
    if (get_buf(obj, b, -1, 'd', 1, name) < 0) return -1;
    *rows = b->view.len / 8 / width;
    if (b->view.len != *rows * width * 8) {
        PyErr_Format(PyExc_ValueError, "%s: expected rows of %zd values", name, width);
        return -1;
    }
    return 0;
}

/* Poses (n,4,4) and the output rows (n, width) they give, n read from the output. */
static int get_poses_rows(PyObject *T, Buf *bt, PyObject *out, Buf *bo, Py_ssize_t width, Py_ssize_t *n) {
    if (get_rows(out, bo, width, "out", n) < 0) return -1;
    return get_buf(T, bt, *n * 16, 'd', 0, "T");
}

static int nargs_ok(Py_ssize_t nargs, Py_ssize_t want, const char *fn) {
    if (nargs != want) {
        PyErr_Format(PyExc_TypeError, "%s() takes %zd arguments (%zd given)", fn, want, nargs);
        return 0;
    }
    return 1;
}

/* The start of a kernel: its argument count checked, `nbuf` buffers to release at its end, the result. */
#define KERNEL_ENTRY(fname, want, nbuf)                   \
    if (!nargs_ok(nargs, want, fname)) return NULL;       \
    Buf b[nbuf];                                          \
    memset(b, 0, sizeof b);                               \
    PyObject *ret = NULL
/* The end of a kernel that writes its outputs in place: None, or NULL after an error (goto done). */
#define KERNEL_EXIT_NONE(nbuf)                            \
    ret = Py_NewRef(Py_None);                             \
    done:                                                 \
    release(b, nbuf);                                     \
    return ret

#define D(b) ((double *)(b).view.buf)
#define Q(b) ((long long *)(b).view.buf)

/* Python's float modulo (the sign of the divisor), as numpy's np.mod. */
static double py_mod(double a, double b) {
    double m = fmod(a, b);
    if (m != 0.0) {
        if ((b < 0) != (m < 0)) m += b;
    } else {
        m = copysign(0.0, b);
    }
    return m;
}

static double clamp1(double x) { return x < -1.0 ? -1.0 : (x > 1.0 ? 1.0 : x); }

/* out = A @ B for 3x3 row-major matrices (out may not be A or B) */
static void mul3(const double *A, const double *B, double *out) {
    for (int r = 0; r < 3; r++)
        for (int cc = 0; cc < 3; cc++)
            out[3 * r + cc] = A[3 * r] * B[cc] + A[3 * r + 1] * B[3 + cc] + A[3 * r + 2] * B[6 + cc];
}

/* ---- spherical-wrist IK ------------------------------------------------------------------------------ */

/* Constant vector layout (spel.kinematics.kernels.SW_LAYOUT): v_flange (3), O2 (2), a (2), b (2), base angle,
 * K, a.a, b.b, s1, s2, s3, principal s1, s23 (2), sigma6, B (9), R0^T B (9), shoulder, wrist and reach eps. */
#define SW_NCONST 41

/* Joints (deg) of one flange pose F (16, row-major) on one branch, without turns: SphericalWristSolver._arm
 * and the principal-axis _wrist. Unreachable: NaN J1-J3, and J4-J6 solved with J1-J3 = 0. */
static void sw_sample(const double *F, const double *c, int hand_r, int elbow_a, int wrist_nf, double q1_ref,
                      double q4_ref, double *q) {
    double v0 = c[0], v1 = c[1], v2 = c[2], o0 = c[3], o1 = c[4], a0 = c[5], a1 = c[6], b0 = c[7], b1 = c[8];
    double base = c[9], K = c[10], aa = c[11], bb = c[12], s1 = c[13], s2 = c[14], s3 = c[15];
    double ps1 = c[16], t2 = c[17], t3 = c[18], sigma6 = c[19];
    const double *B = c + 20, *C = c + 29;
    double shoulder_eps = c[38], wrist_eps = c[39], reach_eps = c[40];
    double r00 = F[0], r01 = F[1], r02 = F[2], px = F[3];
    double r10 = F[4], r11 = F[5], r12 = F[6], py = F[7];
    double r20 = F[8], r21 = F[9], r22 = F[10], pz = F[11];
    double wx = px - (r00 * v0 + r01 * v1 + r02 * v2);
    double wy = py - (r10 * v0 + r11 * v1 + r12 * v2);
    double wz = pz - (r20 * v0 + r21 * v1 + r22 * v2);
    /* arm */
    double rr = hypot(wx, wy), q1, rho;
    if (hand_r) {
        q1 = atan2(-wx, wy);
        rho = rr;
    } else {
        q1 = atan2(wx, -wy);
        rho = -rr;
    }
    if (rr < shoulder_eps) q1 = q1_ref;
    double d0 = rho - o0, d1 = wz - o1;
    double cosarg = (((d0 * d0 + d1 * d1) - aa) - bb) / 2.0 / K;
    int reach = fabs(cosarg) <= 1.0 + reach_eps;
    double ac = acos(clamp1(cosarg));
    double ang_d = atan2(d1, d0);
    double th3 = base + ac;
    double c3 = cos(th3), sn3 = sin(th3);
    double th2 = ang_d - atan2(a1 + b0 * sn3 + b1 * c3, a0 + b0 * c3 - b1 * sn3);
    double c2 = cos(th2), sn2 = sin(th2);
    double cross = d0 * (a0 * sn2 + a1 * c2) - d1 * (a0 * c2 - a1 * sn2);
    int above0 = (d0 >= 0 ? cross : -cross) >= 0;
    if (above0 != (elbow_a != 0)) { /* the other elbow solution */
        th3 = base - ac;
        c3 = cos(th3);
        sn3 = sin(th3);
        th2 = ang_d - atan2(a1 + b0 * sn3 + b1 * c3, a0 + b0 * c3 - b1 * sn3);
    }
    double g1, g2, g3;
    if (reach) {
        g1 = q1 * s1;
        g2 = th2 * s2;
        g3 = th3 * s3;
        q[0] = g1 * RAD2DEG;
        q[1] = g2 * RAD2DEG;
        q[2] = g3 * RAD2DEG;
        if (isnan(g1)) g1 = 0.0;
        if (isnan(g2)) g2 = 0.0;
        if (isnan(g3)) g3 = 0.0;
    } else {
        q[0] = q[1] = q[2] = NAN;
        g1 = g2 = g3 = 0.0;
    }
    /* wrist: M = Rw^T R on rows, Mp = B^T M (R0^T B) = Ry(q4) Rx(q5) Ry(sigma q6) */
    double e1 = ps1 * g1, e23 = t2 * g2 + t3 * g3;
    double cc = cos(e1), ss = sin(e1);
    double x00 = cc * r00 + ss * r10, x01 = cc * r01 + ss * r11, x02 = cc * r02 + ss * r12;
    double x10 = cc * r10 - ss * r00, x11 = cc * r11 - ss * r01, x12 = cc * r12 - ss * r02;
    cc = cos(e23);
    ss = sin(e23);
    double m10 = cc * x10 + ss * r20, m11 = cc * x11 + ss * r21, m12 = cc * x12 + ss * r22;
    double m20 = cc * r20 - ss * x10, m21 = cc * r21 - ss * x11, m22 = cc * r22 - ss * x12;
    double mc00 = x00 * C[0] + x01 * C[3] + x02 * C[6], mc01 = x00 * C[1] + x01 * C[4] + x02 * C[7];
    double mc02 = x00 * C[2] + x01 * C[5] + x02 * C[8];
    double mc10 = m10 * C[0] + m11 * C[3] + m12 * C[6], mc11 = m10 * C[1] + m11 * C[4] + m12 * C[7];
    double mc12 = m10 * C[2] + m11 * C[5] + m12 * C[8];
    double mc20 = m20 * C[0] + m21 * C[3] + m22 * C[6], mc21 = m20 * C[1] + m21 * C[4] + m22 * C[7];
    double mc22 = m20 * C[2] + m21 * C[5] + m22 * C[8];
    double p00 = B[0] * mc00 + B[3] * mc10 + B[6] * mc20;
    double p01 = B[0] * mc01 + B[3] * mc11 + B[6] * mc21;
    double p02 = B[0] * mc02 + B[3] * mc12 + B[6] * mc22;
    double p10 = B[1] * mc00 + B[4] * mc10 + B[7] * mc20;
    double p11 = B[1] * mc01 + B[4] * mc11 + B[7] * mc21;
    double p12 = B[1] * mc02 + B[4] * mc12 + B[7] * mc22;
    double p21 = B[2] * mc01 + B[5] * mc11 + B[8] * mc21;
    double cb = clamp1(p11);
    double sb = hypot(p01, p21); /* |sin J5| from the entries it scales */
    double a, b, c6;
    if (wrist_nf) {
        b = atan2(sb, cb);
        a = atan2(p01, p21);
        c6 = atan2(p10, -p12);
    } else {
        b = atan2(-sb, cb);
        a = atan2(-p01, -p21);
        c6 = atan2(-p10, p12);
    }
    if (sb < wrist_eps) { /* only J4 + J6 is known: J4 stays where it was */
        a = q4_ref;
        c6 = atan2(p02, p00) - q4_ref;
    }
    q[3] = a * RAD2DEG;
    q[4] = b * RAD2DEG;
    q[5] = (sigma6 * c6) * RAD2DEG;
}

/* Revolute columns made continuous along a path from q_ref (the unwrap of sw_path), for an (n, m) array. */
static void unwrap_columns(double *q, Py_ssize_t n, int m, const double *q_ref, long long mask) {
    for (int j = 0; j < m; j++) {
        if (!(mask & (1LL << j))) continue;
        double prev = q_ref[j], corr = 0.0;
        for (Py_ssize_t k = 0; k < n; k++) {
            double v = q[m * k + j], dd = v - prev;
            prev = v;
            if (!(fabs(dd) < 180.0)) {
                double ddmod = py_mod(dd + 180.0, 360.0) - 180.0;
                if (ddmod == -180.0 && dd > 0) ddmod = 180.0;
                corr += ddmod - dd;
            }
            if (corr != 0.0) q[m * k + j] = v + corr;
        }
    }
}

/* sw_path(F (n,4,4), q_ref (6,), c (40,), hand_r, elbow_a, wrist_nf, unwrap_mask, out (n,6)):
 * joints on one branch, made continuous along the path from q_ref on the columns in unwrap_mask (bit j), as
 * unwrap_path (np.unwrap with period 360 on the columns that wrap; NaN and all after it stay NaN). */
static PyObject *k_sw_path(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    KERNEL_ENTRY("sw_path", 8, 4);
    Py_ssize_t n;
    if (get_poses_rows(args[0], &b[0], args[7], &b[3], 6, &n) < 0 || get_buf(args[1], &b[1], 6, 'd', 0, "q_ref") < 0 ||
        get_buf(args[2], &b[2], SW_NCONST, 'd', 0, "c") < 0)
        goto done;
    int hand_r = PyObject_IsTrue(args[3]), elbow_a = PyObject_IsTrue(args[4]), wrist_nf = PyObject_IsTrue(args[5]);
    long long mask = PyLong_AsLongLong(args[6]);
    if (hand_r < 0 || elbow_a < 0 || wrist_nf < 0 || PyErr_Occurred()) goto done;
    const double *F = D(b[0]), *q_ref = D(b[1]), *c = D(b[2]);
    double *q = D(b[3]);
    double q1_ref = (q_ref[0] * DEG2RAD) * c[13], q4_ref = q_ref[3] * DEG2RAD;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t k = 0; k < n; k++) sw_sample(F + 16 * k, c, hand_r, elbow_a, wrist_nf, q1_ref, q4_ref, q + 6 * k);
    unwrap_columns(q, n, 6, q_ref, mask);
    Py_END_ALLOW_THREADS
    KERNEL_EXIT_NONE(4);
}

/* ik.nearest_turn for one value: angle + k 360 nearest to ref inside [lo, hi] (else the turn nearest ref). */
static double nearest_turn_one(double angle, double ref, double lo, double hi) {
    if (isnan(angle)) return angle;
    double k = nearbyint((ref - angle) / 360.0);
    double best = angle + 360.0 * k;
    static const double shifts[5] = {0.0, 360.0, -360.0, 720.0, -720.0};
    for (int i = 0; i < 5; i++) {
        double cand = angle + 360.0 * (k + shifts[i] / 360.0);
        if ((best < lo - 1e-9 || best > hi + 1e-9) && lo - 1e-9 <= cand && cand <= hi + 1e-9) best = cand;
    }
    return best;
}

/* ik.turn_with_flag for one value: the first turn (k = 0, 1, -1 ... 4, -4) of the wrapped angle whose J4Flag
 * (which 4) or J6Flag (6) is `flag` inside [lo, hi], else the first with that flag, else NaN. */
static double turn_with_flag_one(double angle, long flag, int which, double lo, double hi) {
    if (isnan(angle)) return angle;
    double base = py_mod(angle + 180.0, 360.0) - 180.0;
    static const double turns[9] = {0.0, 1.0, -1.0, 2.0, -2.0, 3.0, -3.0, 4.0, -4.0};
    double first_has = NAN;
    for (int i = 0; i < 9; i++) {
        double cand = base + 360.0 * turns[i];
        long f;
        if (which == 4)
            f = fabs(cand) > 180.0 ? 1 : 0;
        else
            f = cand > 0 ? (long)(ceil(cand / 180.0) - 1) : (long)floor(-cand / 180.0);
        if (f != flag) continue;
        if (lo - 1e-9 <= cand && cand <= hi + 1e-9) return cand;
        if (isnan(first_has)) first_has = cand;
    }
    return first_has;
}

/* sw_target(T (n,4,4), q_ref (6,), c, hand_r, elbow_a, wrist_nf, j4f, has_j4f, j6f, has_j6f, lo (6,), hi (6,),
 * revolute_mask, out (n,6)): target poses, each on its own (not a path): every revolute joint on the turn nearest
 * q_ref inside its range, J4/J6 on the turn their flag asks when given (SphericalWristSolver._solve_one, and
 * _solve_block off a path). Returns the number of rows without a solution (with a NaN). */
static PyObject *k_sw_target(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    KERNEL_ENTRY("sw_target", 14, 6);
    Py_ssize_t n;
    if (get_poses_rows(args[0], &b[0], args[13], &b[5], 6, &n) < 0 || get_buf(args[1], &b[1], 6, 'd', 0, "q_ref") < 0 ||
        get_buf(args[2], &b[2], SW_NCONST, 'd', 0, "c") < 0 || get_buf(args[10], &b[3], 6, 'd', 0, "lo") < 0 ||
        get_buf(args[11], &b[4], 6, 'd', 0, "hi") < 0)
        goto done;
    int hand_r = PyObject_IsTrue(args[3]), elbow_a = PyObject_IsTrue(args[4]), wrist_nf = PyObject_IsTrue(args[5]);
    long j4f = PyLong_AsLong(args[6]);
    int has4 = PyObject_IsTrue(args[7]);
    long j6f = PyLong_AsLong(args[8]);
    int has6 = PyObject_IsTrue(args[9]);
    long long mask = PyLong_AsLongLong(args[12]);
    if (hand_r < 0 || elbow_a < 0 || wrist_nf < 0 || has4 < 0 || has6 < 0 || PyErr_Occurred()) goto done;
    const double *T = D(b[0]), *q_ref = D(b[1]), *c = D(b[2]), *lo = D(b[3]), *hi = D(b[4]);
    double *out = D(b[5]);
    double q1_ref = (q_ref[0] * DEG2RAD) * c[13], q4_ref = q_ref[3] * DEG2RAD;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t k = 0; k < n; k++) {
        double *q = out + 6 * k;
        sw_sample(T + 16 * k, c, hand_r, elbow_a, wrist_nf, q1_ref, q4_ref, q);
        for (int j = 0; j < 6; j++) {
            if (j == 3 && has4)
                q[j] = turn_with_flag_one(q[j], j4f, 4, lo[j], hi[j]);
            else if (j == 5 && has6)
                q[j] = turn_with_flag_one(q[j], j6f, 6, lo[j], hi[j]);
            else if (mask & (1LL << j))
                q[j] = nearest_turn_one(q[j], q_ref[j], lo[j], hi[j]);
        }
    }
    Py_END_ALLOW_THREADS
    Py_ssize_t bad = 0; /* rows with a NaN: no solution */
    for (Py_ssize_t k = 0; k < n; k++)
        for (int j = 0; j < 6; j++)
            if (isnan(out[6 * k + j])) {
                bad++;
                break;
            }
    ret = PyLong_FromSsize_t(bad);
done:
    release(b, 6);
    return ret;
}

/* ---- SCARA IK ----------------------------------------------------------------------------------------- */

/* scara(T (n,4,4), q_ref (4,), c (12,): J1's axis x, y, a1, a2, z0 (mm), u0 (deg), the 4 joint signs, the reach
 * tolerance, the tilt tolerance (sin); hand_l,
 * path, revolute_mask, lo (4,), hi (4,), out (n,4)): ScaraSolver.solve: J1, J2 from the XY of the
 * quill, J3 from Z, J4 from U; NaN where out of reach or tilted; on a path the revolute joints made continuous
 * from q_ref, else each on the turn nearest q_ref inside [lo, hi]. */
static PyObject *k_scara(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    KERNEL_ENTRY("scara", 9, 6);
    Py_ssize_t n;
    if (get_poses_rows(args[0], &b[0], args[8], &b[5], 4, &n) < 0 || get_buf(args[1], &b[1], 4, 'd', 0, "q_ref") < 0 ||
        get_buf(args[2], &b[2], 12, 'd', 0, "c") < 0 || get_buf(args[6], &b[3], 4, 'd', 0, "lo") < 0 ||
        get_buf(args[7], &b[4], 4, 'd', 0, "hi") < 0)
        goto done;
    int hand_l = PyObject_IsTrue(args[3]), path = PyObject_IsTrue(args[4]);
    long long mask = PyLong_AsLongLong(args[5]);
    if (hand_l < 0 || path < 0 || PyErr_Occurred()) goto done;
    const double *T = D(b[0]), *q_ref = D(b[1]), *c = D(b[2]), *lo = D(b[3]), *hi = D(b[4]);
    double *q = D(b[5]);
    double c1x = c[0], c1y = c[1], a1 = c[2], a2 = c[3], z0 = c[4], u0 = c[5];
    double s0 = c[6], s1 = c[7], s2 = c[8], s3 = c[9], tilt = c[11];
    for (Py_ssize_t k = 0; k < n; k++) {
        const double *t = T + 16 * k;
        double *o = q + 4 * k;
        double x = t[3] - c1x, y = t[7] - c1y;
        double c2 = (x * x + y * y - a1 * a1 - a2 * a2) / (2 * a1 * a2);
        int reach = fabs(c2) <= 1.0 + c[10];
        double th2 = acos(clamp1(c2)) * (hand_l ? 1.0 : -1.0);
        double th1 = atan2(y, x) - atan2(a2 * sin(th2), a1 + a2 * cos(th2));
        double u = atan2(t[4], t[0]) * RAD2DEG;
        double q1d = th1 * RAD2DEG, q2d = th2 * RAD2DEG;
        double q4 = u - u0 - q1d - q2d;
        o[0] = q1d * s0;
        o[1] = q2d * s1;
        o[2] = (t[11] - z0) * s2;
        o[3] = q4 * s3;
        if (!reach || fabs(t[10] - 1.0) > 1e-9 || hypot(t[2], t[6]) > tilt) /* a SCARA tool has no tilt */
            o[0] = o[1] = o[2] = o[3] = NAN;
    }
    if (path) {
        unwrap_columns(q, n, 4, q_ref, mask);
    } else {
        for (Py_ssize_t k = 0; k < n; k++)
            for (int j = 0; j < 4; j++)
                if (mask & (1LL << j)) q[4 * k + j] = nearest_turn_one(q[4 * k + j], q_ref[j], lo[j], hi[j]);
    }
    KERNEL_EXIT_NONE(6);
}

/* ---- forward kinematics and pose columns ------------------------------------------------------------- */

/* A serial chain in SI units (RobotModel._fk_kernel_args): per joint the placement rotation Mr (3x3) and
 * translation Mt (m) in its parent, identity-placement bits, the unit axis, prismatic bits, the principal axis
 * index k of an axis exactly +-e_k (or -1), the SPEL -> SI scale; then the tip frame; mm per m. */
typedef struct {
    long n;
    long long ident, prism;
    const double *scale, *Mr, *Mt, *axes, *tipR, *tipt;
    const long long *principal;
    double mm;
} Chain;

/* The chain from 11 arguments (n, scale, Mr, ident_mask, Mt, axes, prismatic_mask, principal, tipR, tipt,
 * mm_per_m), holding 7 buffers in b. */
static int parse_chain(PyObject *const *a, Buf *b, Chain *ch) {
    long n = PyLong_AsLong(a[0]);
    if (PyErr_Occurred()) return -1;
    if (n <= 0 || n > 62) {
        PyErr_SetString(PyExc_ValueError, "a chain of 1 to 62 joints");
        return -1;
    }
    if (get_buf(a[1], &b[0], n, 'd', 0, "scale") < 0 || get_buf(a[2], &b[1], n * 9, 'd', 0, "Mr") < 0 ||
        get_buf(a[4], &b[2], n * 3, 'd', 0, "Mt") < 0 || get_buf(a[5], &b[3], n * 3, 'd', 0, "axes") < 0 ||
        get_buf(a[7], &b[4], n, 'q', 0, "principal") < 0 || get_buf(a[8], &b[5], 9, 'd', 0, "tipR") < 0 ||
        get_buf(a[9], &b[6], 3, 'd', 0, "tipt") < 0)
        return -1;
    ch->n = n;
    ch->ident = PyLong_AsLongLong(a[3]);
    ch->prism = PyLong_AsLongLong(a[6]);
    ch->mm = PyFloat_AsDouble(a[10]);
    if (PyErr_Occurred()) return -1;
    ch->scale = D(b[0]);
    ch->Mr = D(b[1]);
    ch->Mt = D(b[2]);
    ch->axes = D(b[3]);
    ch->principal = Q(b[4]);
    ch->tipR = D(b[5]);
    ch->tipt = D(b[6]);
    return 0;
}

/* Tip pose (R row-major 3x3, p in m) of the chain at joints q (SI units), as RobotModel.fk_batch: per joint
 * p += R Mt, R = R Mr (skipped for an identity placement), then a prismatic joint moves p along R axis, a
 * revolute one turns R (two columns for an axis exactly +-e_k, else Rodrigues); then the tip. With J, also the
 * Jacobian (6 x n, row-major, rows v then w) in the tip's LOCAL frame, as Pinocchio's getFrameJacobian(LOCAL):
 * a revolute joint's column is [z x (p_tip - o); z], a prismatic one's [z; 0], both turned into the tip frame. */
static void chain_pose(const Chain *ch, const double *q, double *Rt, double *pt, double *J) {
    double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, W[9], o[3 * 64], z[3 * 64];
    double p0 = 0.0, p1 = 0.0, p2 = 0.0;
    for (long i = 0; i < ch->n; i++) {
        const double *t = ch->Mt + 3 * i, *M = ch->Mr + 9 * i, *ax = ch->axes + 3 * i;
        p0 += R[0] * t[0] + R[1] * t[1] + R[2] * t[2];
        p1 += R[3] * t[0] + R[4] * t[1] + R[5] * t[2];
        p2 += R[6] * t[0] + R[7] * t[1] + R[8] * t[2];
        if (!(ch->ident & (1LL << i))) {
            mul3(R, M, W);
            memcpy(R, W, sizeof R);
        }
        double a0 = ax[0], a1 = ax[1], a2 = ax[2], qi = q[i];
        int prismatic = (ch->prism & (1LL << i)) != 0;
        double *zi = z + 3 * i; /* the joint's axis in the base frame and its origin (the Jacobian's) */
        if (J || prismatic) {
            zi[0] = R[0] * a0 + R[1] * a1 + R[2] * a2;
            zi[1] = R[3] * a0 + R[4] * a1 + R[5] * a2;
            zi[2] = R[6] * a0 + R[7] * a1 + R[8] * a2;
            o[3 * i] = p0;
            o[3 * i + 1] = p1;
            o[3 * i + 2] = p2;
        }
        if (prismatic) {
            p0 += zi[0] * qi;
            p1 += zi[1] * qi;
            p2 += zi[2] * qi;
            continue;
        }
        double c = cos(qi), sn = sin(qi);
        long long pk = ch->principal[i];
        if (pk >= 0 && pk < 3) {
            sn = sn * (a0 + a1 + a2);
            int ia = (int)((pk + 1) % 3), ib = (int)((pk + 2) % 3);
            for (int r = 0; r < 3; r++) {
                double ca = R[3 * r + ia], cb = R[3 * r + ib];
                R[3 * r + ia] = c * ca + sn * cb;
                R[3 * r + ib] = c * cb - sn * ca;
            }
        } else {
            double v = 1.0 - c;
            double G[9] = {c + v * a0 * a0, v * a0 * a1 - sn * a2, v * a0 * a2 + sn * a1,
                           v * a1 * a0 + sn * a2, c + v * a1 * a1, v * a1 * a2 - sn * a0,
                           v * a2 * a0 - sn * a1, v * a2 * a1 + sn * a0, c + v * a2 * a2};
            mul3(R, G, W);
            memcpy(R, W, sizeof R);
        }
    }
    const double *tt = ch->tipt, *tR = ch->tipR;
    pt[0] = p0 + (R[0] * tt[0] + R[1] * tt[1] + R[2] * tt[2]);
    pt[1] = p1 + (R[3] * tt[0] + R[4] * tt[1] + R[5] * tt[2]);
    pt[2] = p2 + (R[6] * tt[0] + R[7] * tt[1] + R[8] * tt[2]);
    mul3(R, tR, Rt);
    if (!J) return;
    long n = ch->n;
    for (long i = 0; i < n; i++) {
        double zx = z[3 * i], zy = z[3 * i + 1], zz = z[3 * i + 2], v[3], w[3];
        if (ch->prism & (1LL << i)) {
            v[0] = zx;
            v[1] = zy;
            v[2] = zz;
            w[0] = w[1] = w[2] = 0.0;
        } else {
            double dx = pt[0] - o[3 * i], dy = pt[1] - o[3 * i + 1], dz = pt[2] - o[3 * i + 2];
            v[0] = zy * dz - zz * dy;
            v[1] = zz * dx - zx * dz;
            v[2] = zx * dy - zy * dx;
            w[0] = zx;
            w[1] = zy;
            w[2] = zz;
        }
        for (int r = 0; r < 3; r++) { /* R_tip^T v, R_tip^T w */
            J[r * n + i] = Rt[r] * v[0] + Rt[3 + r] * v[1] + Rt[6 + r] * v[2];
            J[(3 + r) * n + i] = Rt[r] * w[0] + Rt[3 + r] * w[1] + Rt[6 + r] * w[2];
        }
    }
}

/* chain_fk(q (ns, n), n, scale, Mr, ident_mask, Mt, axes, prismatic_mask, principal, tipR, tipt, mm_per_m,
 * out (ns,4,4)): Tool 0 poses in mm for joints in SPEL units (chain_pose). */
static PyObject *k_chain_fk(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    KERNEL_ENTRY("chain_fk", 13, 9);
    Chain ch;
    Py_ssize_t ns;
    if (parse_chain(args + 1, b, &ch) < 0 ||
        get_rows(args[12], &b[8], 16, "out", &ns) < 0)
        goto done;
    long n = ch.n;
    if (get_buf(args[0], &b[7], ns * n, 'd', 0, "q") < 0) goto done;
    const double *qa = D(b[7]);
    double *T = D(b[8]);
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t k = 0; k < ns; k++) {
        double qsi[64], R[9], p[3], *o = T + 16 * k;
        for (long i = 0; i < n; i++) qsi[i] = qa[k * n + i] * ch.scale[i];
        chain_pose(&ch, qsi, R, p, NULL);
        for (int r = 0; r < 3; r++) {
            for (int cc = 0; cc < 3; cc++) o[4 * r + cc] = R[3 * r + cc];
            o[4 * r + 3] = p[r] * ch.mm;
        }
        o[12] = o[13] = o[14] = 0.0;
        o[15] = 1.0;
    }
    Py_END_ALLOW_THREADS
    KERNEL_EXIT_NONE(9);
}

/* ---- numeric IK (any serial chain) ------------------------------------------------------------------- */

/* log of a rotation (row-major 3x3) as a rotation vector, angle in [0, pi] (Pinocchio's log3 branches). */
static void log3(const double *R, double *w, double *theta) {
    double tr = R[0] + R[4] + R[8];
    double c = clamp1((tr - 1.0) / 2.0), th = acos(c);
    double vx = R[7] - R[5], vy = R[2] - R[6], vz = R[3] - R[1];
    *theta = th;
    if (th < 1e-4) { /* theta / (2 sin theta) = (1 + theta^2 / 6) / 2 + O(theta^4) */
        double f = 0.5 * (1.0 + th * th / 6.0);
        w[0] = f * vx;
        w[1] = f * vy;
        w[2] = f * vz;
    } else if (3.141592653589793 - th < 1e-6) { /* near pi: the axis from the symmetric part */
        int i = 0;
        if ((R[4] + 1.0) > (R[0] + 1.0)) i = 1;
        if ((R[8] + 1.0) > (R[3 * i + i] + 1.0)) i = 2;
        double m[3] = {(R[i] + (i == 0)) / 2.0, (R[3 + i] + (i == 1)) / 2.0, (R[6 + i] + (i == 2)) / 2.0};
        double d = sqrt(m[i] > 1e-300 ? m[i] : 1e-300);
        double ax = m[0] / d, ay = m[1] / d, az = m[2] / d, nrm = sqrt(ax * ax + ay * ay + az * az);
        if (vx * ax + vy * ay + vz * az < 0) nrm = -nrm; /* the sign from the skew part */
        w[0] = ax / nrm * th;
        w[1] = ay / nrm * th;
        w[2] = az / nrm * th;
    } else {
        double f = th / (2.0 * sin(th));
        w[0] = f * vx;
        w[1] = f * vy;
        w[2] = f * vz;
    }
}

/* log6 of the pose (R, p): [v; w] with w = log3(R), v = alpha p - w x p / 2 + beta (w . p) w (Pinocchio). */
static void log6(const double *R, const double *p, double *e) {
    double w[3], th;
    log3(R, w, &th);
    double alpha, beta, t2 = th * th;
    if (th < 1e-4) {
        alpha = 1.0 - t2 / 12.0 - t2 * t2 / 720.0;
        beta = 1.0 / 12.0 + t2 / 720.0;
    } else {
        double st = sin(th), ct = cos(th);
        alpha = th * st / (2.0 * (1.0 - ct));
        beta = 1.0 / t2 - st / (2.0 * th * (1.0 - ct));
    }
    double wp = w[0] * p[0] + w[1] * p[1] + w[2] * p[2];
    double cx = w[1] * p[2] - w[2] * p[1], cy = w[2] * p[0] - w[0] * p[2], cz = w[0] * p[1] - w[1] * p[0];
    e[0] = alpha * p[0] - 0.5 * cx + beta * wp * w[0];
    e[1] = alpha * p[1] - 0.5 * cy + beta * wp * w[1];
    e[2] = alpha * p[2] - 0.5 * cz + beta * wp * w[2];
    e[3] = w[0];
    e[4] = w[1];
    e[5] = w[2];
}

/* x = A^-1 b for a symmetric positive definite 6x6 A (row-major), by Cholesky; 0 when it is not SPD. */
static int spd_solve6(const double *A, const double *b, double *x) {
    double L[36] = {0};
    for (int i = 0; i < 6; i++)
        for (int j = 0; j <= i; j++) {
            double s = A[6 * i + j];
            for (int k = 0; k < j; k++) s -= L[6 * i + k] * L[6 * j + k];
            if (i == j) {
                if (!(s > 0.0)) return 0;
                L[6 * i + i] = sqrt(s);
            } else {
                L[6 * i + j] = s / L[6 * j + j];
            }
        }
    double y[6];
    for (int i = 0; i < 6; i++) {
        double s = b[i];
        for (int k = 0; k < i; k++) s -= L[6 * i + k] * y[k];
        y[i] = s / L[6 * i + i];
    }
    for (int i = 5; i >= 0; i--) {
        double s = y[i];
        for (int k = i + 1; k < 6; k++) s -= L[6 * k + i] * x[k];
        x[i] = s / L[6 * i + i];
    }
    return 1;
}

/* numeric_ik(T (N,4,4) mm, q_ref (n,) SPEL units, n, scale, Mr, ident_mask, Mt, axes, prismatic_mask, principal,
 * tipR, tipt, mm_per_m, lo (n,), hi (n,) SPEL units, tol, damping, iterations, out (N,n)):
 * NumericSolver.solve: damped least squares on the LOCAL frame Jacobian, each sample started from the one
 * before it (the first from q_ref), solved when |log6(oMf^-1 target)| < tol (m, rad); a sample that does not
 * converge in `iterations` steps and every sample after it stay NaN. Joints clipped to [lo, hi] each step. */
static PyObject *k_numeric_ik(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    KERNEL_ENTRY("numeric_ik", 19, 12);
    Chain ch;
    Py_ssize_t ns;
    if (parse_chain(args + 2, b + 2, &ch) < 0 ||
        get_rows(args[18], &b[11], ch.n, "out", &ns) < 0)
        goto done;
    long n = ch.n;
    if (get_buf(args[0], &b[0], ns * 16, 'd', 0, "T") < 0 || get_buf(args[1], &b[1], n, 'd', 0, "q_ref") < 0 ||
        get_buf(args[13], &b[9], n, 'd', 0, "lo") < 0 || get_buf(args[14], &b[10], n, 'd', 0, "hi") < 0)
        goto done;
    double tol = PyFloat_AsDouble(args[15]), damping = PyFloat_AsDouble(args[16]), mm = ch.mm;
    long iterations = PyLong_AsLong(args[17]);
    if (PyErr_Occurred()) goto done;
    const double *T = D(b[0]), *q_ref = D(b[1]), *lo_u = D(b[9]), *hi_u = D(b[10]);
    double *out = D(b[11]);
    double q[64], lo[64], hi[64], J[6 * 64];
    for (long i = 0; i < n; i++) {
        q[i] = q_ref[i] * ch.scale[i];
        lo[i] = lo_u[i] * ch.scale[i];
        hi[i] = hi_u[i] * ch.scale[i];
    }
    for (Py_ssize_t k = 0; k < ns * n; k++) out[k] = NAN;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t k = 0; k < ns; k++) {
        const double *Tk = T + 16 * k;
        double TR[9] = {Tk[0], Tk[1], Tk[2], Tk[4], Tk[5], Tk[6], Tk[8], Tk[9], Tk[10]};
        double Tp[3] = {Tk[3] / mm, Tk[7] / mm, Tk[11] / mm};
        int converged = 0;
        for (long it = 0; it < iterations; it++) {
            double R[9], p[3], M[9], d[3], e[6];
            chain_pose(&ch, q, R, p, J);
            /* oMf^-1 target = [R^T TR, R^T (Tp - p)] */
            for (int r = 0; r < 3; r++)
                for (int cc = 0; cc < 3; cc++)
                    M[3 * r + cc] = R[r] * TR[cc] + R[3 + r] * TR[3 + cc] + R[6 + r] * TR[6 + cc];
            double dx = Tp[0] - p[0], dy = Tp[1] - p[1], dz = Tp[2] - p[2];
            for (int r = 0; r < 3; r++) d[r] = R[r] * dx + R[3 + r] * dy + R[6 + r] * dz;
            log6(M, d, e);
            double en = 0.0;
            for (int r = 0; r < 6; r++) en += e[r] * e[r];
            if (sqrt(en) < tol) {
                converged = 1;
                break;
            }
            double A[36], x[6];
            for (int r = 0; r < 6; r++)
                for (int cc = 0; cc < 6; cc++) {
                    double sacc = 0.0;
                    for (long i = 0; i < n; i++) sacc += J[r * n + i] * J[cc * n + i];
                    A[6 * r + cc] = sacc + (r == cc ? damping : 0.0);
                }
            if (!spd_solve6(A, e, x)) break;
            for (long i = 0; i < n; i++) {
                double dq = 0.0;
                for (int r = 0; r < 6; r++) dq += J[r * n + i] * x[r];
                double v = q[i] + dq;
                q[i] = v < lo[i] ? lo[i] : (v > hi[i] ? hi[i] : v);
            }
        }
        if (!converged) break; /* this sample and the rest stay NaN */
        for (long i = 0; i < n; i++) out[k * n + i] = q[i] / ch.scale[i];
    }
    Py_END_ALLOW_THREADS
    KERNEL_EXIT_NONE(12);
}

/* xyzuvw(T (n,4,4), gimbal_eps, out (n,6)): X, Y, Z (mm), U, V, W (deg) as frames.xyzuvw_from_pose: V in
 * [-90, 90]; at gimbal lock (|cos V| < gimbal_eps) U = 0 and W carries the rotation; -0.0 becomes 0.0. */
static PyObject *k_xyzuvw(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    KERNEL_ENTRY("xyzuvw", 3, 2);
    Py_ssize_t n;
    if (get_poses_rows(args[0], &b[0], args[2], &b[1], 6, &n) < 0) goto done;
    double eps = PyFloat_AsDouble(args[1]);
    if (PyErr_Occurred()) goto done;
    const double *T = D(b[0]);
    double *out = D(b[1]);
    for (Py_ssize_t k = 0; k < n; k++) {
        const double *t = T + 16 * k;
        double *o = out + 6 * k;
        o[0] = t[3];
        o[1] = t[7];
        o[2] = t[11];
        double cv = hypot(t[0], t[4]), v = atan2(-t[8], cv), u, w;
        if (cv < eps) {
            u = 0.0;
            w = atan2(-t[6], t[5]);
        } else {
            u = atan2(t[4], t[0]);
            w = atan2(t[9], t[10]);
        }
        o[3] = u * RAD2DEG + 0.0;
        o[4] = v * RAD2DEG + 0.0;
        o[5] = w * RAD2DEG + 0.0;
    }
    KERNEL_EXIT_NONE(2);
}

/* ---- motion ------------------------------------------------------------------------------------------ */

/* Trapezoid.pos on the sample instants k dt (k = 1..n, the last clamped to duration): the distances in x and,
 * when t is not NULL, the instants in t. */
static void trapezoid_fill(const double *v, double *t, double *x, Py_ssize_t n) {
    double dt = v[0], duration = v[1], distance = v[2], vp = v[3], ta = v[4], tc = v[5], a = v[6], d = v[7];
    double t2 = ta + tc;
    for (Py_ssize_t k = 0; k < n; k++) {
        double tk = (double)(k + 1) * dt;
        if (tk > duration) tk = duration;
        if (t) t[k] = tk;
        double tt = tk < 0.0 ? 0.0 : tk;
        if (tt > duration) tt = duration;
        double s;
        if (tt < ta) {
            s = 0.5 * a * tt * tt;
        } else if (tt < t2) {
            s = 0.5 * vp * ta + vp * (tt - ta);
        } else {
            double td = tt - t2;
            s = 0.5 * vp * ta + vp * tc + vp * td - 0.5 * d * td * td;
        }
        x[k] = s < distance ? s : distance;
    }
}

/* The 8 leading float arguments of trapezoid/ptp_path: dt, duration, distance, peak, t_acc, t_cruise, a, d. */
static int trapezoid_args(PyObject *const *args, double *v) {
    for (int i = 0; i < 8; i++) {
        v[i] = PyFloat_AsDouble(args[i]);
        if (v[i] == -1.0 && PyErr_Occurred()) return -1;
    }
    return 0;
}

/* trapezoid(dt, duration, distance, peak, t_acc, t_cruise, a, d, t_out (n,), x_out (n,)): sample instants
 * k dt (k = 1..n, the last clamped to duration) and the distance covered at each (Trapezoid.pos). */
static PyObject *k_trapezoid(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    KERNEL_ENTRY("trapezoid", 10, 2);
    double v[8];
    if (trapezoid_args(args, v) < 0 || get_buf(args[8], &b[0], -1, 'd', 1, "t_out") < 0) goto done;
    Py_ssize_t n = b[0].view.len / 8;
    if (get_buf(args[9], &b[1], n, 'd', 1, "x_out") < 0) goto done;
    trapezoid_fill(v, D(b[0]), D(b[1]), n);
    KERNEL_EXIT_NONE(2);
}

/* Every value of the rows q (n, m) inside [lo, hi] (NaN is not); on a CP path (cp) also no joint moving more
 * than limit from the row before it (the first from q_start). */
static int rows_clear(const double *q, Py_ssize_t n, Py_ssize_t m, const double *q_start, const double *lo,
                      const double *hi, const double *limit, int cp) {
    for (Py_ssize_t k = 0; k < n; k++)
        for (Py_ssize_t j = 0; j < m; j++) {
            double v = q[k * m + j];
            if (!(v >= lo[j] && v <= hi[j])) return 0;
            if (cp) {
                double prev = k == 0 ? q_start[j] : q[(k - 1) * m + j];
                if (!(fabs(v - prev) <= limit[j])) return 0;
            }
        }
    return 1;
}

/* ptp_profile(q0 (m,), q1 (m,), vmax (m,), amax (m,), dmax (m,)) -> (duration, distance, peak, t_acc, t_cruise,
 * a, d, decel_start): normalised_ptp and the numbers of its Trapezoid, formula by formula (profiles.py): the lead
 * axis sets each limit of s in [0, 1]; no joint moving more than 1e-12 gives the empty profile (0, 1, 1, 1). */
static PyObject *k_ptp_profile(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    KERNEL_ENTRY("ptp_profile", 5, 5);
    if (get_buf(args[0], &b[0], -1, 'd', 0, "q0") < 0) goto done;
    Py_ssize_t m = b[0].view.len / 8;
    static const char *names[] = {"q0", "q1", "vmax", "amax", "dmax"};
    for (int i = 1; i < 5; i++)
        if (get_buf(args[i], &b[i], m, 'd', 0, names[i]) < 0) goto done;
    const double *q0 = D(b[0]), *q1 = D(b[1]), *vmax = D(b[2]), *amax = D(b[3]), *dmax = D(b[4]);
    double vs = INFINITY, as = INFINITY, ds = INFINITY;
    for (Py_ssize_t j = 0; j < m; j++) {
        double dl = fabs(q1[j] - q0[j]);
        if (dl > 1e-12) {
            double x = vmax[j] / dl;
            if (x < vs) vs = x;
            x = amax[j] / dl;
            if (x < as) as = x;
            x = dmax[j] / dl;
            if (x < ds) ds = x;
        }
    }
    double L = 1.0, v = vs, a = as, d = ds;
    if (vs == INFINITY) L = 0.0, v = a = d = 1.0;
    if (!(v > 0 && a > 0 && d > 0)) {
        PyErr_SetString(PyExc_ValueError, "ptp_profile: expected positive limits");
        goto done;
    }
    double tri = sqrt(2.0 * L * a * d / (a + d));
    double vp = tri < v ? tri : v; /* min(v, tri) */
    double t_acc = vp / a, t_dec = vp / d;
    double rest = L - vp * vp / (2.0 * a) - vp * vp / (2.0 * d);
    if (0.0 > rest) rest = 0.0; /* max(rest, 0.0) */
    double t_cruise = vp > 0 ? rest / vp : 0.0;
    double duration = L == 0.0 ? 0.0 : t_acc + t_cruise + t_dec;
    ret = Py_BuildValue("(dddddddd)", duration, L, vp, t_acc, t_cruise, a, d, t_acc + t_cruise);
done:
    release(b, 5);
    return ret;
}

/* ptp_path(dt, duration, distance, peak, t_acc, t_cruise, a, d, q0 (m,), q1 (m,), lo (m,), hi (m,), s_out (n,),
 * q_out (n, m)) -> bool: a whole PTP path in one call. s_out: the normalised trapezoid's distance at each
 * sample (as trapezoid), the last set to 1; q_out: q0 + s (q1 - q0), the last exactly q1; returns whether every
 * sample is inside [lo, hi] (path_clear with cp false). */
static PyObject *k_ptp_path(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    KERNEL_ENTRY("ptp_path", 14, 6);
    double v[8];
    if (trapezoid_args(args, v) < 0 || get_buf(args[8], &b[0], -1, 'd', 0, "q0") < 0) goto done;
    Py_ssize_t m = b[0].view.len / 8;
    if (get_buf(args[9], &b[1], m, 'd', 0, "q1") < 0 || get_buf(args[10], &b[2], m, 'd', 0, "lo") < 0 ||
        get_buf(args[11], &b[3], m, 'd', 0, "hi") < 0 || get_buf(args[12], &b[4], -1, 'd', 1, "s_out") < 0)
        goto done;
    Py_ssize_t n = b[4].view.len / 8;
    if (get_buf(args[13], &b[5], n * m, 'd', 1, "q_out") < 0) goto done;
    double *s = D(b[4]), *q = D(b[5]);
    const double *q0 = D(b[0]), *q1 = D(b[1]);
    trapezoid_fill(v, NULL, s, n);
    if (n) s[n - 1] = 1.0;
    for (Py_ssize_t k = 0; k < n; k++)
        for (Py_ssize_t j = 0; j < m; j++) q[k * m + j] = q0[j] + s[k] * (q1[j] - q0[j]);
    if (n)
        for (Py_ssize_t j = 0; j < m; j++) q[(n - 1) * m + j] = q1[j];
    ret = PyBool_FromLong(rows_clear(q, n, m, q0, D(b[2]), D(b[3]), NULL, 0));
done:
    release(b, 6);
    return ret;
}

/* out = A @ B for 4x4 row-major matrices */
static void mul4(const double *A, const double *B, double *out) {
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            out[4 * i + j] = A[4 * i] * B[j] + A[4 * i + 1] * B[4 + j] + A[4 * i + 2] * B[8 + j] + A[4 * i + 3] * B[12 + j];
}

/* cp_poses(P (n,3), s (n,), angle, R0, R0K, R0K2 (3,3), ecp (4,4), has_ecp, end (4,4), has_end, inv_tool (4,4),
 * base (4,4), has_base, tcp_out (n,4,4), flange_out (n,4,4)): the controlled frame [R(s) P] with the slerp
 * R0 + sin(th) R0K + (1 - cos th) R0K2, th = s angle; with an ECP the TCP is ECP [R^T, -R^T p] (K_H_T^-1, the
 * closed-form inverse); the last TCP is `end` when has_end; flange = Base (TCP Tool^-1). */
static PyObject *k_cp_poses(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    KERNEL_ENTRY("cp_poses", 15, 11);
    if (get_buf(args[1], &b[1], -1, 'd', 0, "s") < 0) goto done;
    Py_ssize_t n = b[1].view.len / 8;
    if (get_buf(args[0], &b[0], n * 3, 'd', 0, "P") < 0 || get_buf(args[3], &b[2], 9, 'd', 0, "R0") < 0 ||
        get_buf(args[4], &b[3], 9, 'd', 0, "R0K") < 0 || get_buf(args[5], &b[4], 9, 'd', 0, "R0K2") < 0 ||
        get_buf(args[6], &b[5], 16, 'd', 0, "ecp") < 0 || get_buf(args[8], &b[6], 16, 'd', 0, "end") < 0 ||
        get_buf(args[10], &b[7], 16, 'd', 0, "inv_tool") < 0 || get_buf(args[11], &b[8], 16, 'd', 0, "base") < 0 ||
        get_buf(args[13], &b[9], n * 16, 'd', 1, "tcp_out") < 0 ||
        get_buf(args[14], &b[10], n * 16, 'd', 1, "flange_out") < 0)
        goto done;
    double angle = PyFloat_AsDouble(args[2]);
    int has_ecp = PyObject_IsTrue(args[7]), has_end = PyObject_IsTrue(args[9]), has_base = PyObject_IsTrue(args[12]);
    if (has_ecp < 0 || has_end < 0 || has_base < 0 || PyErr_Occurred()) goto done;
    const double *P = D(b[0]), *s = D(b[1]), *R0 = D(b[2]), *R0K = D(b[3]), *R0K2 = D(b[4]), *ecp = D(b[5]);
    const double *end = D(b[6]), *inv_tool = D(b[7]), *base = D(b[8]);
    double *tcp = D(b[9]), *fl = D(b[10]);
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t k = 0; k < n; k++) {
        double F[16], G[16], *tk = tcp + 16 * k;
        double th = s[k] * angle, sn = sin(th), cs = 1.0 - cos(th);
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) F[4 * i + j] = R0[3 * i + j] + sn * R0K[3 * i + j] + cs * R0K2[3 * i + j];
            F[4 * i + 3] = P[3 * k + i];
        }
        F[12] = F[13] = F[14] = 0.0;
        F[15] = 1.0;
        if (has_end && k == n - 1) {
            memcpy(tk, end, 16 * sizeof(double));
        } else if (has_ecp) { /* ECP @ [R^T, -R^T p] */
            for (int i = 0; i < 3; i++) {
                for (int j = 0; j < 3; j++) G[4 * i + j] = F[4 * j + i];
                G[4 * i + 3] = -(F[i] * F[3] + F[4 + i] * F[7] + F[8 + i] * F[11]);
            }
            G[12] = G[13] = G[14] = 0.0;
            G[15] = 1.0;
            mul4(ecp, G, tk);
        } else {
            memcpy(tk, F, 16 * sizeof(double));
        }
        if (has_base) {
            mul4(tk, inv_tool, G);
            mul4(base, G, fl + 16 * k);
        } else {
            mul4(tk, inv_tool, fl + 16 * k);
        }
    }
    Py_END_ALLOW_THREADS
    KERNEL_EXIT_NONE(11);
}

/* path_clear(q (n,m), q_start (m,), lo (m,), hi (m,), limit (m,), cp) -> bool: every sample inside [lo, hi]
 * (NaN is not) and, on a CP path, no joint moving more than limit from the sample before it. */
static PyObject *k_path_clear(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    KERNEL_ENTRY("path_clear", 6, 5);
    if (get_buf(args[1], &b[1], -1, 'd', 0, "q_start") < 0) goto done;
    Py_ssize_t m = b[1].view.len / 8;
    if (get_buf(args[0], &b[0], -1, 'd', 0, "q") < 0 || get_buf(args[2], &b[2], m, 'd', 0, "lo") < 0 ||
        get_buf(args[3], &b[3], m, 'd', 0, "hi") < 0 || get_buf(args[4], &b[4], m, 'd', 0, "limit") < 0)
        goto done;
    if (m == 0 || b[0].view.len % (m * 8)) {
        PyErr_SetString(PyExc_ValueError, "q: expected (n, m)");
        goto done;
    }
    int cp = PyObject_IsTrue(args[5]);
    if (cp < 0) goto done;
    Py_ssize_t n = b[0].view.len / 8 / m;
    int clear = rows_clear(D(b[0]), n, m, D(b[1]), D(b[2]), D(b[3]), D(b[4]), cp);
    ret = PyBool_FromLong(clear);
done:
    release(b, 5);
    return ret;
}

static PyMethodDef methods[] = {
    {"sw_path", (PyCFunction)(void (*)(void))k_sw_path, METH_FASTCALL, "spherical-wrist IK along a path"},
    {"sw_target", (PyCFunction)(void (*)(void))k_sw_target, METH_FASTCALL, "spherical-wrist IK of one target"},
    {"scara", (PyCFunction)(void (*)(void))k_scara, METH_FASTCALL, "SCARA IK, path or targets"},
    {"chain_fk", (PyCFunction)(void (*)(void))k_chain_fk, METH_FASTCALL, "serial-chain forward kinematics"},
    {"numeric_ik", (PyCFunction)(void (*)(void))k_numeric_ik, METH_FASTCALL, "damped least squares IK, any chain"},
    {"xyzuvw", (PyCFunction)(void (*)(void))k_xyzuvw, METH_FASTCALL, "X, Y, Z, U, V, W of poses"},
    {"trapezoid", (PyCFunction)(void (*)(void))k_trapezoid, METH_FASTCALL, "trapezoid time law samples"},
    {"ptp_profile", (PyCFunction)(void (*)(void))k_ptp_profile, METH_FASTCALL, "the normalised PTP time law"},
    {"ptp_path", (PyCFunction)(void (*)(void))k_ptp_path, METH_FASTCALL, "a whole PTP path, checked"},
    {"cp_poses", (PyCFunction)(void (*)(void))k_cp_poses, METH_FASTCALL, "CP path TCP and flange poses"},
    {"path_clear", (PyCFunction)(void (*)(void))k_path_clear, METH_FASTCALL, "joint path check, common case"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_spel_kernels",
                                    "Compiled loops over samples for spel (see spel/native.py).", -1, methods};

PyMODINIT_FUNC PyInit__spel_kernels(void) {
    PyObject *m = PyModule_Create(&module);
    if (m && PyModule_AddStringConstant(m, "SOURCE_HASH", SPEL_KERNELS_HASH) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
