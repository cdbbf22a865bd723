/* The collocated full model in C: residual, Jacobians and Radau IIA stage right-hand sides.
 *
 * The same discretisation as fullmodel/model.py (its docstring states it; this file is the
 * translation of model.residual / model.jacobian_u / model.jacobian_ut for real arrays, checked
 * against them to rounding by tests/fullmodel/test_fullmodel_compiled.py).  State layout:
 * u[k * n + j] is component k (r 0-2, t 3-5, Fint 6-8, M 9-11) at node s_j, n = N + 1; the
 * residual has the same layout, row block k the equation with d(component k)/ds.
 *
 *   r rows    r_s - t                                   (row s_0: r(0))
 *   t rows    t_s - M x t                               (row s_0: t(0) - e_z)
 *   Fint rows Fint_s - (I - c t t).(r_t - G z e_x)      (row s_N: Fint(1) + force t(1))
 *   M rows    M_s - Fint x t                            (row s_N: M(1))
 *
 * ``force`` is the tip follower force, ``load`` the density of a distributed follower load
 * (model.DISTRIBUTED: the Fint rows gain - load t; compiled.Problem passes one of them as 0, and
 * the load's terms are skipped when it is 0, so the tip force's arithmetic is what it was).
 *
 * A restricted problem (the planar one) is the full one on the state indices idx[0..m-1], the
 * others held at zero; its unknowns and rows are those indices.
 */
#include <complex.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define NF 12

/* (a x b)_i for a, b given as component arrays with stride n (a[0], a[n], a[2n]) at node j */
#define CROSS0(a, b, j, n) ((a)[(j) + (n)] * (b)[(j) + 2 * (n)] - (a)[(j) + 2 * (n)] * (b)[(j) + (n)])
#define CROSS1(a, b, j, n) ((a)[(j) + 2 * (n)] * (b)[(j)] - (a)[(j)] * (b)[(j) + 2 * (n)])
#define CROSS2(a, b, j, n) ((a)[(j)] * (b)[(j) + (n)] - (a)[(j) + (n)] * (b)[(j)])

/* R(f, ft; force, load, G, c) of the full state (length 12 n) into out (length 12 n). */
static void residual_full(int n, const double *D, const double *f, const double *ft,
                          double force, double load, double G, double c, double *out)
{
    const double *r = f, *t = f + 3 * n, *Fi = f + 6 * n, *M = f + 9 * n;
    int N = n - 1;
    /* D applied to all twelve components at once: twelve independent sums per node, where one
     * sum per component would be a chain of dependent additions (no reassociation allowed) */
    for (int i = 0; i < n; i++) {
        const double *Di = D + i * n;
        double acc[NF] = {0.0};
        for (int j = 0; j < n; j++) {
            double d = Di[j];
            for (int k = 0; k < NF; k++)
                acc[k] += d * f[k * n + j];
        }
        for (int k = 0; k < NF; k++)
            out[k * n + i] = acc[k];
    }
    for (int j = 0; j < n; j++) {
        double w0 = ft[j] - G * r[j + 2 * n], w1 = ft[j + n], w2 = ft[j + 2 * n];
        double t0 = t[j], t1 = t[j + n], t2 = t[j + 2 * n];
        double tw = t0 * w0 + t1 * w1 + t2 * w2;
        out[j] -= t0;
        out[j + n] -= t1;
        out[j + 2 * n] -= t2;
        out[j + 3 * n] -= CROSS0(M, t, j, n);
        out[j + 4 * n] -= CROSS1(M, t, j, n);
        out[j + 5 * n] -= CROSS2(M, t, j, n);
        out[j + 6 * n] -= w0 - c * t0 * tw;
        out[j + 7 * n] -= w1 - c * t1 * tw;
        out[j + 8 * n] -= w2 - c * t2 * tw;
        if (load != 0.0) {
            out[j + 6 * n] -= load * t0;
            out[j + 7 * n] -= load * t1;
            out[j + 8 * n] -= load * t2;
        }
        out[j + 9 * n] -= CROSS0(Fi, t, j, n);
        out[j + 10 * n] -= CROSS1(Fi, t, j, n);
        out[j + 11 * n] -= CROSS2(Fi, t, j, n);
    }
    for (int k = 0; k < 3; k++) {
        out[k * n] = r[k * n];
        out[(3 + k) * n] = t[k * n] - (k == 2 ? 1.0 : 0.0);
        out[(6 + k) * n + N] = Fi[k * n + N] + force * t[k * n + N];
        out[(9 + k) * n + N] = M[k * n + N];
    }
}

/* R at (u, ut) of the restricted problem: work holds 36 n doubles. */
void fm_residual(int n, int m, const int64_t *idx, const double *D, const double *u,
                 const double *ut, double force, double load, double G, double c, double *out,
                 double *work)
{
    double *f = work, *ft = work + NF * n, *R = work + 2 * NF * n;
    memset(f, 0, 2 * NF * n * sizeof(double));
    for (int p = 0; p < m; p++) {
        f[idx[p]] = u[p];
        ft[idx[p]] = ut[p];
    }
    residual_full(n, D, f, ft, force, load, G, c, R);
    for (int p = 0; p < m; p++)
        out[p] = R[idx[p]];
}

/* R at k states: rows U[i], Ut[i] (each m long) into out[i] (fm_residual for each). */
void fm_residuals(int k, int n, int m, const int64_t *idx, const double *D, const double *U,
                  const double *Ut, double force, double load, double G, double c, double *out,
                  double *work)
{
    for (int i = 0; i < k; i++)
        fm_residual(n, m, idx, D, U + (size_t)i * m, Ut + (size_t)i * m, force, load, G, c,
                    out + (size_t)i * m, work);
}

/* Dense dR/du (J) and dR/du_t (E) of the full state, row-major (12 n) x (12 n). */
void fm_jacobians(int n, const double *D, const double *f, const double *ft, double force,
                  double load, double G, double c, double *J, double *E)
{
    int S = NF * n, N = n - 1;
    const double *t = f + 3 * n, *Fi = f + 6 * n, *M = f + 9 * n;
    memset(J, 0, (size_t)S * S * sizeof(double));
    memset(E, 0, (size_t)S * S * sizeof(double));
#define JA(k, i, l, j) J[(size_t)((k) * n + (i)) * S + (l) * n + (j)]
#define EA(k, i, l, j) E[(size_t)((k) * n + (i)) * S + (l) * n + (j)]
    for (int k = 0; k < NF; k++)
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++)
                JA(k, i, k, j) = D[i * n + j];
    static const int eps[3][3][3] = {{{0, 0, 0}, {0, 0, 1}, {0, -1, 0}},
                                     {{0, 0, -1}, {0, 0, 0}, {1, 0, 0}},
                                     {{0, 1, 0}, {-1, 0, 0}, {0, 0, 0}}};
    for (int i = 0; i < n; i++) {
        double tv[3] = {t[i], t[i + n], t[i + 2 * n]};
        double Mv[3] = {M[i], M[i + n], M[i + 2 * n]};
        double Fv[3] = {Fi[i], Fi[i + n], Fi[i + 2 * n]};
        double w[3] = {ft[i] - G * f[i + 2 * n], ft[i + n], ft[i + 2 * n]};
        double tw = tv[0] * w[0] + tv[1] * w[1] + tv[2] * w[2];
        for (int a = 0; a < 3; a++) {
            JA(a, i, 3 + a, i) -= 1.0;
            for (int b = 0; b < 3; b++) {
                double sM = 0.0, sT = 0.0, sF = 0.0, sTF = 0.0;
                for (int q = 0; q < 3; q++) {
                    /* d(M x t)_a / dM_b = eps_abq t_q;  d(M x t)_a / dt_b = eps_aqb M_q */
                    sM += eps[a][b][q] * tv[q];
                    sT += eps[a][q][b] * Mv[q];
                    sTF += eps[a][q][b] * Fv[q];
                }
                sF = sM;
                JA(3 + a, i, 9 + b, i) -= sM;
                JA(3 + a, i, 3 + b, i) -= sT;
                JA(9 + a, i, 6 + b, i) -= sF;
                JA(9 + a, i, 3 + b, i) -= sTF;
                JA(6 + a, i, 3 + b, i) += c * ((a == b ? tw : 0.0) + tv[a] * w[b]);
                if (i < N)
                    EA(6 + a, i, b, i) = -((a == b ? 1.0 : 0.0) - c * tv[a] * tv[b]);
            }
            JA(6 + a, i, 2, i) += G * ((a == 0 ? 1.0 : 0.0) - c * tv[a] * tv[0]);
            if (load != 0.0)
                JA(6 + a, i, 3 + a, i) -= load;
        }
    }
    for (int k = 0; k < 6; k++) {
        memset(&JA(k, 0, 0, 0), 0, S * sizeof(double));
        JA(k, 0, k, 0) = 1.0;
    }
    for (int k = 6; k < NF; k++) {
        memset(&JA(k, N, 0, 0), 0, S * sizeof(double));
        JA(k, N, k, N) = 1.0;
    }
    for (int a = 0; a < 3; a++)
        JA(6 + a, N, 3 + a, N) = force;
#undef JA
#undef EA
}

/* One simplified-Newton right-hand side of the Radau IIA stage equations (fullmodel/timestep.py):
 * K = (A^{-1} (x) I) Z / h, R_i = R(u + Z_i, K_i), Rt = (T^{-1} (x) I) R; returns
 * b0 = -Re Rt_0 (m reals) and b1 = -Rt_1 (m complex, interleaved re, im).  ainv: A^{-1} (3 x 3,
 * row-major); ti_re, ti_im: the first two rows of T^{-1} (2 x 3 each).  work: 36 n doubles.
 * Returns 1 if every residual is finite, 0 otherwise. */
int fm_radau_rhs(int n, int m, const int64_t *idx, const double *D, const double *u,
                 const double *Z, double h, double force, double load, double G, double c,
                 const double *ainv, const double *ti_re, const double *ti_im,
                 double *b0, double *b1, double *Rst, double *work)
{
    double *f = work, *ft = work + NF * n, *R = work + 2 * NF * n;
    int ok = 1;
    memset(f, 0, 2 * NF * n * sizeof(double));
    for (int s = 0; s < 3; s++) {
        for (int p = 0; p < m; p++) {
            f[idx[p]] = u[p] + Z[s * m + p];
            ft[idx[p]] = (ainv[3 * s] * Z[p] + ainv[3 * s + 1] * Z[m + p]
                          + ainv[3 * s + 2] * Z[2 * m + p]) / h;
        }
        residual_full(n, D, f, ft, force, load, G, c, R);
        for (int p = 0; p < m; p++)
            Rst[s * m + p] = R[idx[p]];
    }
    for (int p = 0; p < m; p++) {
        double R0 = Rst[p], R1 = Rst[m + p], R2 = Rst[2 * m + p];
        if (!(isfinite(R0) && isfinite(R1) && isfinite(R2)))
            ok = 0;
        b0[p] = -(ti_re[0] * R0 + ti_re[1] * R1 + ti_re[2] * R2);
        b1[2 * p] = -(ti_re[3] * R0 + ti_re[4] * R1 + ti_re[5] * R2);
        b1[2 * p + 1] = -(ti_im[3] * R0 + ti_im[4] * R1 + ti_im[5] * R2);
    }
    return ok;
}

/* Back-transform and update: dZ_s = T_s0 w0 + 2 Re(T_s1 w1), Z += dZ; out[0] = max |dZ| / wt,
 * out[1] = max |dZ|.  t0: T[:, 0] (3 reals); t1_re, t1_im: T[:, 1] (3 each). */
void fm_radau_update(int m, double *Z, const double *w0, const double *w1, const double *t0,
                     const double *t1_re, const double *t1_im, const double *wt, double *out)
{
    double nrm = 0.0, amax = 0.0;
    int bad = 0;
    for (int s = 0; s < 3; s++)
        for (int p = 0; p < m; p++) {
            double d = t0[s] * w0[p] + 2.0 * (t1_re[s] * w1[2 * p] - t1_im[s] * w1[2 * p + 1]);
            double a = fabs(d);
            Z[s * m + p] += d;
            bad |= !isfinite(a);
            if (a / wt[p] > nrm)
                nrm = a / wt[p];
            if (a > amax)
                amax = a;
        }
    out[0] = bad ? NAN : nrm;
    out[1] = bad ? NAN : amax;
}

/* ---------------------------------------------------------------- structured linear algebra
 * The Newton matrices A = J + sigma E of the Radau IIA step (sigma = g/h real, (a + ib)/h
 * complex) have the block structure of the DAE.  With the unknowns grouped by field (r, t, Fint,
 * M; every group contiguous in the state layout),
 *
 *         r      t      F      M
 *   r  [ Da     P_rt   0      0    ]      Da, Db: D with its wall / tip row replaced by the
 *   t  [ 0      Da+Ptt 0      P_tM ]      boundary row (e_0 / e_N), acting on each component;
 *   F  [ A_Fr   P_Ft   Db     0    ]      P_..: pointwise (one k x k' block per node);
 *   M  [ 0      P_Mt   P_MF   Db   ]      A_Fr = P_Fr + sigma E_Fr (the only sigma-dependence)
 *
 * so the (r, F, M) block A_11 is block lower triangular with constant diagonal blocks: it is
 * solved by substitution with Qa = Da^{-1}, Qb = Db^{-1}, and only the Schur complement on t,
 * S = (Da + P_tt) - P_tM Y_M, Y = A_11^{-1} A_12 (size 3(N+1): a sixty-fourth of the dense LU's
 * work), is LU-factorised (fm_schur forms it, LAPACK getrf factors it, fullmodel/compiled.py).
 * A solve is then two substitutions through A_11 around one solve with S:
 *   z = A_11^{-1} b_1,  S x_t = b_t - P_tM z_M,  x_1 = A_11^{-1} (b_1 - A_12 x_t).
 *
 * fm_pointwise: the pointwise coefficients P (12 x 12 x n, the Jacobian dR/du without the D
 * terms; boundary rows zero except d(Fint(1) + force t(1))/dt(1) = force) and Ep (3 x 3 x n,
 * dR/du_t: Fint rows x r columns, zero at the tip node). */
void fm_pointwise(int n, const double *f, const double *ft, double force, double load,
                  double G, double c,
                  double *P, double *Ep)
{
    int N = n - 1;
    const double *t = f + 3 * n, *Fi = f + 6 * n, *M = f + 9 * n;
    static const int eps[3][3][3] = {{{0, 0, 0}, {0, 0, 1}, {0, -1, 0}},
                                     {{0, 0, -1}, {0, 0, 0}, {1, 0, 0}},
                                     {{0, 1, 0}, {-1, 0, 0}, {0, 0, 0}}};
    memset(P, 0, (size_t)NF * NF * n * sizeof(double));
    memset(Ep, 0, (size_t)9 * n * sizeof(double));
#define PA(k, l, i) P[((k) * NF + (l)) * n + (i)]
    for (int i = 0; i < n; i++) {
        double tv[3] = {t[i], t[i + n], t[i + 2 * n]};
        double Mv[3] = {M[i], M[i + n], M[i + 2 * n]};
        double Fv[3] = {Fi[i], Fi[i + n], Fi[i + 2 * n]};
        double w[3] = {ft[i] - G * f[i + 2 * n], ft[i + n], ft[i + 2 * n]};
        double tw = tv[0] * w[0] + tv[1] * w[1] + tv[2] * w[2];
        int wall = (i == 0), tip = (i == N);
        for (int a = 0; a < 3; a++) {
            if (!wall)
                PA(a, 3 + a, i) = -1.0;
            for (int b = 0; b < 3; b++) {
                double sM = 0.0, sT = 0.0, sTF = 0.0;
                for (int q = 0; q < 3; q++) {
                    sM += eps[a][b][q] * tv[q];
                    sT += eps[a][q][b] * Mv[q];
                    sTF += eps[a][q][b] * Fv[q];
                }
                if (!wall) {
                    PA(3 + a, 9 + b, i) = -sM;
                    PA(3 + a, 3 + b, i) = -sT;
                }
                if (!tip) {
                    PA(9 + a, 6 + b, i) = -sM;
                    PA(9 + a, 3 + b, i) = -sTF;
                    PA(6 + a, 3 + b, i) = c * ((a == b ? tw : 0.0) + tv[a] * w[b]);
                    Ep[(a * 3 + b) * n + i] = -((a == b ? 1.0 : 0.0) - c * tv[a] * tv[b]);
                }
            }
            if (!tip) {
                PA(6 + a, 2, i) = G * ((a == 0 ? 1.0 : 0.0) - c * tv[a] * tv[0]);
                if (load != 0.0)
                    PA(6 + a, 3 + a, i) -= load;
            } else
                PA(6 + a, 3 + a, i) = force;
        }
    }
#undef PA
}

/* P's (k x k') block of components ca x cb at node j */
#define PW(P, ca, cb, j, n) (P)[((ca) * NF + (cb)) * (n) + (j)]

/* The component groups of a (restricted) problem: global component numbers of r, t, Fint, M
 * present (kr, kt, kF, kM of them); every group's components are contiguous in the state. */
typedef struct {
    int n, kr, kt, kF, kM;
    const int *cr, *ct, *cF, *cM;
} fm_groups;

/* BLAS dgemm (Fortran calling convention), handed in like getrf (fullmodel/compiled.py) */
typedef void (*dgemm_fn)(char *ta, char *tb, int *m, int *n, int *k, double *alpha,
                         const double *a, int *lda, const double *b, int *ldb, double *beta,
                         double *c, int *ldc);

/* Y[a] = Q T[a] for the k component blocks (n x s each, row-major) of T: in column-major terms
 * Y[a]^T = T[a]^T Q^T, one dgemm per block (the bulk of fm_schur's work) */
static void apply_q(int n, int s, int k, const double *Q, const double *T, double *Y,
                    dgemm_fn dgemm)
{
    double one = 1.0, zero = 0.0;
    for (int a = 0; a < k; a++)
        dgemm("N", "N", &s, &n, &n, &one, T + (size_t)a * n * s, &s, Q, &n, &zero,
              Y + (size_t)a * n * s, &s);
}

/* S0, S1 (s x s row-major, s = kt n) with S = S0 + sigma S1 the Schur complement on t of
 * J + sigma E (sigma enters only through A_Fr = P_Fr + sigma E_Fr, so S is affine in sigma).
 * Returns 0 if out of memory. */
int fm_schur(const fm_groups *g, const double *P, const double *Ep, const double *Qa,
             const double *Qb, const double *Da, double *S0, double *S1, dgemm_fn dgemm)
{
    int n = g->n, kr = g->kr, kt = g->kt, kF = g->kF, kM = g->kM, s = kt * n;
    double *Yr = malloc(sizeof(double) * (size_t)kr * n * s);
    double *T = malloc(sizeof(double) * (size_t)(kF > kM ? kF : kM) * n * s);
    double *YF = malloc(sizeof(double) * (size_t)kF * n * s);
    double *YM = malloc(sizeof(double) * (size_t)kM * n * s);
    if (!Yr || !T || !YF || !YM) {
        free(Yr); free(T); free(YF); free(YM);
        return 0;
    }
    /* Y_r = Qa P_rt: [a, i, (c, j)] = Qa[i, j] P_rt[a, c, j] */
    for (int a = 0; a < kr; a++)
        for (int i = 0; i < n; i++)
            for (int c = 0; c < kt; c++)
                for (int j = 0; j < n; j++)
                    Yr[((size_t)(a * n + i)) * s + c * n + j] = Qa[i * n + j] * PW(P, g->cr[a], g->ct[c], j, n);
    for (int q = 0; q < 2; q++) {
        double *S = q ? S1 : S0;
        /* T = [P_Ft] - A_Fr Y_r (q = 0: P_Fr; q = 1: E_Fr, without P_Ft) */
        for (int a = 0; a < kF; a++)
            for (int i = 0; i < n; i++) {
                double *Ti = T + ((size_t)(a * n + i)) * s;
                for (int col = 0; col < s; col++)
                    Ti[col] = 0.0;
                if (q == 0)
                    for (int c = 0; c < kt; c++)
                        Ti[c * n + i] = PW(P, g->cF[a], g->ct[c], i, n);
                for (int b = 0; b < kr; b++) {
                    double coef = q == 0 ? PW(P, g->cF[a], g->cr[b], i, n)
                                         : Ep[((g->cF[a] - 6) * 3 + g->cr[b]) * n + i];
                    const double *Yb = Yr + ((size_t)(b * n + i)) * s;
                    if (coef != 0.0)
                        for (int col = 0; col < s; col++)
                            Ti[col] -= coef * Yb[col];
                }
            }
        apply_q(n, s, kF, Qb, T, YF, dgemm);          /* Y_F = Qb T */
        /* T = [P_Mt] - P_MF Y_F;  Y_M = Qb T */
        for (int a = 0; a < kM; a++)
            for (int i = 0; i < n; i++) {
                double *Ti = T + ((size_t)(a * n + i)) * s;
                for (int col = 0; col < s; col++)
                    Ti[col] = 0.0;
                if (q == 0)
                    for (int c = 0; c < kt; c++)
                        Ti[c * n + i] = PW(P, g->cM[a], g->ct[c], i, n);
                for (int b = 0; b < kF; b++) {
                    double coef = PW(P, g->cM[a], g->cF[b], i, n);
                    const double *Yb = YF + ((size_t)(b * n + i)) * s;
                    if (coef != 0.0)
                        for (int col = 0; col < s; col++)
                            Ti[col] -= coef * Yb[col];
                }
            }
        apply_q(n, s, kM, Qb, T, YM, dgemm);          /* Y_M = Qb T */
        /* S = [Da + P_tt] - P_tM Y_M */
        for (int a = 0; a < kt; a++)
            for (int i = 0; i < n; i++) {
                double *Si = S + ((size_t)(a * n + i)) * s;
                for (int col = 0; col < s; col++)
                    Si[col] = 0.0;
                if (q == 0) {
                    for (int j = 0; j < n; j++)
                        Si[a * n + j] = Da[i * n + j];
                    for (int c = 0; c < kt; c++)
                        Si[c * n + i] += PW(P, g->ct[a], g->ct[c], i, n);
                }
                for (int b = 0; b < kM; b++) {
                    double coef = PW(P, g->ct[a], g->cM[b], i, n);
                    const double *Yb = YM + ((size_t)(b * n + i)) * s;
                    if (coef != 0.0)
                        for (int col = 0; col < s; col++)
                            Si[col] -= coef * Yb[col];
                }
            }
    }
    free(Yr); free(T); free(YF); free(YM);
    return 1;
}

/* LAPACK's getrf (Fortran calling convention), handed in by fullmodel/compiled.py from
 * scipy.linalg.cython_lapack, so that the library links against no BLAS of its own */
typedef void (*getrf_fn)(int *m, int *n, void *a, int *lda, int *ipiv, int *info);

/* The factors of J + sigma0 E (real) and J + sigma1 E (complex) for the Radau IIA step: the
 * Schur complements S = S0 + sigma S1 (fm_schur) LU-factorised by LAPACK's dgetrf / zgetrf
 * (dgemm for fm_schur's products) into LU0 (s x s doubles), LU1 (s x s complex), both
 * column-major, with 0-based pivots piv0,
 * piv1.  Returns 0 on success, -1 if out of memory, 1 or 2 if the real or the complex S is
 * singular (or getrf refused its arguments). */
int fm_factors(const fm_groups *g, const double *P, const double *Ep, const double *Qa,
               const double *Qb, const double *Da, double sigma0, double sigma1_re,
               double sigma1_im, double *LU0, int *piv0, double complex *LU1, int *piv1,
               getrf_fn dgetrf, getrf_fn zgetrf, dgemm_fn dgemm)
{
    int s = g->kt * g->n;
    double *S0 = malloc(sizeof(double) * (size_t)s * s);
    double *S1 = malloc(sizeof(double) * (size_t)s * s);
    if (!S0 || !S1 || !fm_schur(g, P, Ep, Qa, Qb, Da, S0, S1, dgemm)) {
        free(S0); free(S1);
        return -1;
    }
    double complex sigma1 = sigma1_re + I * sigma1_im;
    for (int i = 0; i < s; i++)
        for (int j = 0; j < s; j++) {
            size_t rm = (size_t)i * s + j, cm = i + (size_t)j * s;
            LU0[cm] = S0[rm] + sigma0 * S1[rm];
            LU1[cm] = S0[rm] + sigma1 * S1[rm];
        }
    free(S0); free(S1);
    int info0 = 0, info1 = 0;
    dgetrf(&s, &s, LU0, &s, piv0, &info0);
    zgetrf(&s, &s, LU1, &s, piv1, &info1);
    for (int i = 0; i < s; i++) {       /* LAPACK's pivots are 1-based */
        piv0[i] -= 1;
        piv1[i] -= 1;
    }
    return info0 != 0 ? 1 : (info1 != 0 ? 2 : 0);
}

/* One factorised Newton matrix J + sigma E: the groups, P and Ep (fm_pointwise), Qa, Qb, sigma
 * (re, im; im = 0 for the real factor) and the LAPACK getrf factors of S (Fortran order,
 * 0-based pivots; real or complex as the solve). */
typedef struct {
    const fm_groups *g;
    const double *P, *Ep, *Qa, *Qb;
    double sigma_re, sigma_im;
    const void *LU;
    const int *piv;
} fm_factor;

#define DEFINE_SCHUR_SOLVE(NAME, T, SIGMA)                                                    \
/* x[a] = Q y[a] for the k (<= 3) components of a group: k independent sums per node */       \
static void NAME##_apply(int n, int k, const double *Q, const T *y, T *x)                     \
{                                                                                             \
    for (int i = 0; i < n; i++) {                                                             \
        const double *Qi = Q + i * n;                                                         \
        T acc0 = 0, acc1 = 0, acc2 = 0;                                                       \
        for (int j = 0; j < n; j++) {                                                         \
            double q = Qi[j];                                                                 \
            acc0 += q * y[j];                                                                 \
            if (k > 1) acc1 += q * y[n + j];                                                  \
            if (k > 2) acc2 += q * y[2 * n + j];                                              \
        }                                                                                     \
        x[i] = acc0;                                                                          \
        if (k > 1) x[n + i] = acc1;                                                           \
        if (k > 2) x[2 * n + i] = acc2;                                                       \
    }                                                                                         \
}                                                                                             \
                                                                                              \
/* x_1 = A_11^{-1} y_1 by substitution (y, x laid out r, t, F, M; x's t part untouched) */     \
static void NAME##_sub(const fm_factor *F, const T *yr, const T *yF, const T *yM, T *xr,      \
                       T *xF, T *xM, T *v)                                                    \
{                                                                                             \
    const fm_groups *g = F->g;                                                                \
    int n = g->n;                                                                             \
    T sigma = SIGMA;                                                                          \
    NAME##_apply(n, g->kr, F->Qa, yr, xr);                                                    \
    for (int a = 0; a < g->kF; a++)                                                           \
        for (int j = 0; j < n; j++) {                                                         \
            T acc = yF[a * n + j];                                                            \
            for (int b = 0; b < g->kr; b++) {                                                 \
                T coef = PW(F->P, g->cF[a], g->cr[b], j, n)                                   \
                         + sigma * F->Ep[((g->cF[a] - 6) * 3 + g->cr[b]) * n + j];            \
                acc -= coef * xr[b * n + j];                                                  \
            }                                                                                 \
            v[a * n + j] = acc;                                                               \
        }                                                                                     \
    NAME##_apply(n, g->kF, F->Qb, v, xF);                                                     \
    for (int a = 0; a < g->kM; a++)                                                           \
        for (int j = 0; j < n; j++) {                                                         \
            T acc = yM[a * n + j];                                                            \
            for (int b = 0; b < g->kF; b++)                                                   \
                acc -= PW(F->P, g->cM[a], g->cF[b], j, n) * xF[b * n + j];                    \
            v[a * n + j] = acc;                                                               \
        }                                                                                     \
    NAME##_apply(n, g->kM, F->Qb, v, xM);                                                     \
}                                                                                             \
                                                                                              \
/* x = (J + sigma E)^{-1} b; work: 2 m entries of T */                                         \
static void NAME(const fm_factor *F, const T *b, T *x, T *work)                               \
{                                                                                             \
    const fm_groups *g = F->g;                                                                \
    int n = g->n, kr = g->kr, kt = g->kt, kF = g->kF, kM = g->kM, s = kt * n;                  \
    const T *LU = (const T *)F->LU;                                                           \
    const T *br = b, *bt = b + kr * n, *bF = bt + kt * n, *bM = bF + kF * n;                   \
    T *xr = x, *xt = x + kr * n, *xF = xt + kt * n, *xM = xF + kF * n;                         \
    T *v = work, *y = work + (kr + kt + kF + kM) * n;                                         \
    T *yr = y, *yF = y + kr * n, *yM = yF + kF * n;                                           \
    NAME##_sub(F, br, bF, bM, xr, xF, xM, v);                                                 \
    for (int a = 0; a < kt; a++)                                                              \
        for (int i = 0; i < n; i++) {                                                         \
            T acc = bt[a * n + i];                                                            \
            for (int q = 0; q < kM; q++)                                                      \
                acc -= PW(F->P, g->ct[a], g->cM[q], i, n) * xM[q * n + i];                    \
            xt[a * n + i] = acc;                                                              \
        }                                                                                     \
    for (int i = 0; i < s; i++) {                                                             \
        int p = F->piv[i];                                                                    \
        if (p != i) { T tmp = xt[i]; xt[i] = xt[p]; xt[p] = tmp; }                            \
    }                                                                                         \
    /* L then U, column by column: LU is column-major, so each update is a contiguous,     \
     * independent (vectorisable) loop rather than a chain of dependent additions */          \
    for (int j = 0; j < s; j++) {                                                             \
        const T *Lj = LU + (size_t)j * s;                                                     \
        T xj = xt[j];                                                                         \
        for (int i = j + 1; i < s; i++) xt[i] -= Lj[i] * xj;                                  \
    }                                                                                         \
    for (int j = s - 1; j >= 0; j--) {                                                        \
        const T *Uj = LU + (size_t)j * s;                                                     \
        T xj = xt[j] / Uj[j];                                                                 \
        xt[j] = xj;                                                                           \
        for (int i = 0; i < j; i++) xt[i] -= Uj[i] * xj;                                      \
    }                                                                                         \
    /* y_1 = b_1 - A_12 x_t (A_12 = P_rt, P_Ft, P_Mt: pointwise), one loop per field group */ \
    {                                                                                         \
        const T *bs[3] = {br, bF, bM};                                                        \
        T *ys[3] = {yr, yF, yM};                                                              \
        const int *cs[3] = {g->cr, g->cF, g->cM};                                             \
        const int ks[3] = {kr, kF, kM};                                                       \
        for (int grp = 0; grp < 3; grp++)                                                     \
            for (int a = 0; a < ks[grp]; a++)                                                 \
                for (int i = 0; i < n; i++) {                                                 \
                    T acc = bs[grp][a * n + i];                                               \
                    for (int c = 0; c < kt; c++)                                              \
                        acc -= PW(F->P, cs[grp][a], g->ct[c], i, n) * xt[c * n + i];          \
                    ys[grp][a * n + i] = acc;                                                 \
                }                                                                             \
    }                                                                                         \
    NAME##_sub(F, yr, yF, yM, xr, xF, xM, v);                                                 \
}

DEFINE_SCHUR_SOLVE(schur_solve_real, double, F->sigma_re)
DEFINE_SCHUR_SOLVE(schur_solve_complex, double complex, F->sigma_re + I * F->sigma_im)

/* x = (J + sigma E)^{-1} b for one factor (kind 0 real, 1 complex); work: 2 m entries. */
void fm_schur_solve(const fm_factor *F, int kind, const void *b, void *x, void *work)
{
    if (kind == 0)
        schur_solve_real(F, (const double *)b, (double *)x, (double *)work);
    else
        schur_solve_complex(F, (const double complex *)b, (double complex *)x,
                            (double complex *)work);
}

/* One simplified-Newton iteration of the Radau IIA stage equations (fullmodel/timestep.py,
 * CompiledRadau5): right-hand sides (fm_radau_rhs), the real and the complex structured solve,
 * the update (fm_radau_update).  out[0] = max |dZ| / wt, out[1] = max |dZ|; returns 0 if a
 * residual is not finite (Z untouched), 1 otherwise.  work: 36 n + 10 m doubles. */
int fm_radau_iteration(int n, int m, const int64_t *idx, const double *D, const double *u,
                       double *Z, double h, double force, double load, double G, double c,
                       const double *ainv, const double *ti_re, const double *ti_im,
                       const double *t0, const double *t1_re, const double *t1_im,
                       const fm_factor *F0, const fm_factor *F1, const double *wt,
                       double *out, double *Rst, double *work)
{
    double *b0 = work + 36 * n, *w0 = b0 + m;
    double *b1 = w0 + m, *w1 = b1 + 2 * m;           /* complex, interleaved */
    if (!fm_radau_rhs(n, m, idx, D, u, Z, h, force, load, G, c, ainv, ti_re, ti_im, b0, b1, Rst,
                      work))
        return 0;
    double *sw = w1 + 2 * m;                         /* the solvers' work: 2 m complex */
    schur_solve_real(F0, b0, w0, sw);
    schur_solve_complex(F1, (const double complex *)b1, (double complex *)w1,
                        (double complex *)sw);
    fm_radau_update(m, Z, w0, w1, t0, t1_re, t1_im, wt, out);
    return 1;
}

/* The simplified Newton iteration of one Radau IIA step (fullmodel/timestep.py,
 * CompiledRadau5._newton; the rules of Radau5._newton): iterate fm_radau_iteration from Z until
 * the scaled increment is below 1e-3 tol, or the smoothed contraction rate
 * theta = sqrt(theta_k theta_{k-1}) (theta_k = |dZ_k| / |dZ_{k-1}|) gives an estimated
 * remaining error theta / (1 - theta) |dZ_k| below tol; fail when theta reaches 1 (unless the
 * increment is at the round-off floor), a residual or an increment is not finite, or max_iter
 * iterations are used.  out = (residual sweeps, iterations, rate).  Returns 1 if converged. */
int fm_radau_newton(int n, int m, const int64_t *idx, const double *D, const double *u,
                    double *Z, double h, double force, double load, double G, double c,
                    const double *const *coef, const fm_factor *F0, const fm_factor *F1,
                    const double *wt, double tol, int max_iter, double floor, double *out,
                    double *Rst, double *work)
{
    double prev = -1.0, theta_prev = -1.0, rate = 0.0, nm[2];
    int sweeps = 0, iters = 0, ok = 0;
    for (int it = 0; it < max_iter; it++) {
        sweeps++;
        if (!fm_radau_iteration(n, m, idx, D, u, Z, h, force, load, G, c, coef[0], coef[1], coef[2],
                                coef[3], coef[4], coef[5], F0, F1, wt, nm, Rst, work)) {
            rate = INFINITY;
            break;
        }
        iters++;
        double nrm = nm[0], amax = nm[1];
        if (!isfinite(nrm)) {
            rate = INFINITY;
            break;
        }
        if (nrm <= 1e-3 * tol) {
            ok = 1;
            break;
        }
        if (prev >= 0.0) {
            double theta = prev > 0.0 ? nrm / prev : 0.0;
            rate = theta_prev >= 0.0 ? sqrt(theta * theta_prev) : theta;
            theta_prev = theta;
            if (rate >= 1.0) {
                /* stalled at round-off (a tolerance below what doubles resolve): done */
                ok = amax <= floor;
                break;
            }
            if (rate / (1.0 - rate) * nrm <= tol) {
                ok = 1;
                break;
            }
        }
        prev = nrm;
    }
    out[0] = sweeps;
    out[1] = iters;
    out[2] = rate;
    return ok;
}
