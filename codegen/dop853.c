/*
 * DOP853 integrator template for the amplitude-equation kernels (hand-written; not generated).
 *
 * Explicit Runge-Kutta method of order 8 with embedded error estimators of orders 5 and 3 and a
 * dense output of order 7 (Dormand & Prince), with the step-size control of Hairer's DOP853:
 *   E. Hairer, S. P. Norsett, G. Wanner, "Solving Ordinary Differential Equations I: Nonstiff
 *   Problems", 2nd ed., Springer 1993, Sec. II.4-II.6; Hairer's Fortran code dop853.f
 *   (http://www.unige.ch/~hairer/software.html), subroutines DP86CO (control) and HINIT (first step).
 * The tableau (C, A, E3 via BHH, E5, D) is copied digit for digit from SciPy's transcription of
 * dop853.f, scipy/integrate/_ivp/dop853_coefficients.py (SciPy 1.17.1), whose stage numbering
 * (0-based, K[12] = f(y_new), K[13..15] the three extra stages of the dense output) is kept here.
 *
 * Build: codegen/build.py splices a generated kernel (generated/kernel_<scene>.c, which defines
 * SF_DIM, SF_NPAR, sf_rhs, sf_jacobian, sf_linearisation, sf_steady_residual) in place of the
 * KERNEL marker below and compiles the single translation unit (no -ffast-math: the error control
 * and the exact invariances rely on IEEE arithmetic; no contraction and no vectorisation: every
 * operation rounds as written here, so the inlined copies of dop853() in sf_integrate and in the
 * batch worker compute the same bits, see codegen/build.py).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <pthread.h>
#include <unistd.h>

/* @@KERNEL@@ -- the generated kernel is inserted here by codegen/build.py */

#ifndef SF_DIM
#error "a generated kernel (SF_DIM, sf_rhs, ...) must be spliced in before this point"
#endif
#define N SF_DIM

/* Status codes (mirrored in codegen/kernel.py). Events are >= 0, errors < 0. */
#define SF_DONE 0            /* reached t_end */
#define SF_LIMIT_CYCLE 1     /* phase invariants stationary: a quasi-steady state A = e^(i nu t) Abar */
#define SF_BLOWUP 2          /* |A| exceeded the blow-up threshold */
#define SF_DECAY 3           /* |A| fell below the decay threshold (steady deflection, A = 0) */
#define SF_NONFINITE (-1)    /* non-finite state or right-hand side */
#define SF_MAX_STEPS (-2)    /* step budget exhausted */
#define SF_STEP_TOO_SMALL (-3)
#define SF_BAD_INPUT (-4)
#define SF_NO_MEMORY (-5)   /* the step record could not grow */

/* Options vector (a plain double array keeps the foreign-function interface trivial). */
#define OPT_H0 0          /* first step; 0: Hairer's HINIT */
#define OPT_HMAX 1        /* largest step; 0: t_end - t0 */
#define OPT_MAX_STEPS 2   /* 0: 1e6 */
#define OPT_LC_TOL 3      /* limit-cycle test threshold; 0: off */
#define OPT_LC_PERIODS 4  /* the test must hold over this many phase periods 2 pi / |nu| */
#define OPT_BLOWUP 5      /* |A| threshold; 0: off */
#define OPT_DECAY 6       /* |A| threshold; 0: off */
#define SF_NOPT 8

/* Counters written per trajectory. */
#define CNT_NFEV 0
#define CNT_NSTEP 1
#define CNT_NACCEPT 2
#define CNT_NREJECT 3
#define SF_NCNT 4

/* Butcher tableau and error/dense-output weights (scipy dop853_coefficients.py). The nodes C are
 * kept for reference only: the amplitude equation is autonomous, so no stage needs its time. */
static const double C1 = 0.526001519587677318785587544488e-01;
static const double C2 = 0.789002279381515978178381316732e-01;
static const double C3 = 0.118350341907227396726757197510;
static const double C4 = 0.281649658092772603273242802490;
static const double C5 = 0.333333333333333333333333333333;
static const double C6 = 0.25;
static const double C7 = 0.307692307692307692307692307692;
static const double C8 = 0.651282051282051282051282051282;
static const double C9 = 0.6;
static const double C10 = 0.857142857142857142857142857142;
static const double C11 = 1.0;
static const double C12 = 1.0;
static const double C13 = 0.1;
static const double C14 = 0.2;
static const double C15 = 0.777777777777777777777777777778;
static const double A1_0 = 5.26001519587677318785587544488e-2;
static const double A2_0 = 1.97250569845378994544595329183e-2;
static const double A2_1 = 5.91751709536136983633785987549e-2;
static const double A3_0 = 2.95875854768068491816892993775e-2;
static const double A3_2 = 8.87627564304205475450678981324e-2;
static const double A4_0 = 2.41365134159266685502369798665e-1;
static const double A4_2 = -8.84549479328286085344864962717e-1;
static const double A4_3 = 9.24834003261792003115737966543e-1;
static const double A5_0 = 3.7037037037037037037037037037e-2;
static const double A5_3 = 1.70828608729473871279604482173e-1;
static const double A5_4 = 1.25467687566822425016691814123e-1;
static const double A6_0 = 3.7109375e-2;
static const double A6_3 = 1.70252211019544039314978060272e-1;
static const double A6_4 = 6.02165389804559606850219397283e-2;
static const double A6_5 = -1.7578125e-2;
static const double A7_0 = 3.70920001185047927108779319836e-2;
static const double A7_3 = 1.70383925712239993810214054705e-1;
static const double A7_4 = 1.07262030446373284651809199168e-1;
static const double A7_5 = -1.53194377486244017527936158236e-2;
static const double A7_6 = 8.27378916381402288758473766002e-3;
static const double A8_0 = 6.24110958716075717114429577812e-1;
static const double A8_3 = -3.36089262944694129406857109825;
static const double A8_4 = -8.68219346841726006818189891453e-1;
static const double A8_5 = 2.75920996994467083049415600797e1;
static const double A8_6 = 2.01540675504778934086186788979e1;
static const double A8_7 = -4.34898841810699588477366255144e1;
static const double A9_0 = 4.77662536438264365890433908527e-1;
static const double A9_3 = -2.48811461997166764192642586468;
static const double A9_4 = -5.90290826836842996371446475743e-1;
static const double A9_5 = 2.12300514481811942347288949897e1;
static const double A9_6 = 1.52792336328824235832596922938e1;
static const double A9_7 = -3.32882109689848629194453265587e1;
static const double A9_8 = -2.03312017085086261358222928593e-2;
static const double A10_0 = -9.3714243008598732571704021658e-1;
static const double A10_3 = 5.18637242884406370830023853209;
static const double A10_4 = 1.09143734899672957818500254654;
static const double A10_5 = -8.14978701074692612513997267357;
static const double A10_6 = -1.85200656599969598641566180701e1;
static const double A10_7 = 2.27394870993505042818970056734e1;
static const double A10_8 = 2.49360555267965238987089396762;
static const double A10_9 = -3.0467644718982195003823669022;
static const double A11_0 = 2.27331014751653820792359768449;
static const double A11_3 = -1.05344954667372501984066689879e1;
static const double A11_4 = -2.00087205822486249909675718444;
static const double A11_5 = -1.79589318631187989172765950534e1;
static const double A11_6 = 2.79488845294199600508499808837e1;
static const double A11_7 = -2.85899827713502369474065508674;
static const double A11_8 = -8.87285693353062954433549289258;
static const double A11_9 = 1.23605671757943030647266201528e1;
static const double A11_10 = 6.43392746015763530355970484046e-1;
static const double A12_0 = 5.42937341165687622380535766363e-2;
static const double A12_5 = 4.45031289275240888144113950566;
static const double A12_6 = 1.89151789931450038304281599044;
static const double A12_7 = -5.8012039600105847814672114227;
static const double A12_8 = 3.1116436695781989440891606237e-1;
static const double A12_9 = -1.52160949662516078556178806805e-1;
static const double A12_10 = 2.01365400804030348374776537501e-1;
static const double A12_11 = 4.47106157277725905176885569043e-2;
static const double A13_0 = 5.61675022830479523392909219681e-2;
static const double A13_6 = 2.53500210216624811088794765333e-1;
static const double A13_7 = -2.46239037470802489917441475441e-1;
static const double A13_8 = -1.24191423263816360469010140626e-1;
static const double A13_9 = 1.5329179827876569731206322685e-1;
static const double A13_10 = 8.20105229563468988491666602057e-3;
static const double A13_11 = 7.56789766054569976138603589584e-3;
static const double A13_12 = -8.298e-3;
static const double A14_0 = 3.18346481635021405060768473261e-2;
static const double A14_5 = 2.83009096723667755288322961402e-2;
static const double A14_6 = 5.35419883074385676223797384372e-2;
static const double A14_7 = -5.49237485713909884646569340306e-2;
static const double A14_10 = -1.08347328697249322858509316994e-4;
static const double A14_11 = 3.82571090835658412954920192323e-4;
static const double A14_12 = -3.40465008687404560802977114492e-4;
static const double A14_13 = 1.41312443674632500278074618366e-1;
static const double A15_0 = -4.28896301583791923408573538692e-1;
static const double A15_5 = -4.69762141536116384314449447206;
static const double A15_6 = 7.68342119606259904184240953878;
static const double A15_7 = 4.06898981839711007970213554331;
static const double A15_8 = 3.56727187455281109270669543021e-1;
static const double A15_12 = -1.39902416515901462129418009734e-3;
static const double A15_13 = 2.9475147891527723389556272149;
static const double A15_14 = -9.15095847217987001081870187138;
static const double BHH0 = 0.244094488188976377952755905512;  /* E3[0] = B[0] - BHH0 */
static const double BHH8 = 0.733846688281611857341361741547;  /* E3[8] = B[8] - BHH8 */
static const double BHH11 = 0.220588235294117647058823529412e-1;  /* E3[11] = B[11] - BHH11 */
static const double E5_0 = 0.1312004499419488073250102996e-1;
static const double E5_5 = -0.1225156446376204440720569753e+1;
static const double E5_6 = -0.4957589496572501915214079952;
static const double E5_7 = 0.1664377182454986536961530415e+1;
static const double E5_8 = -0.3503288487499736816886487290;
static const double E5_9 = 0.3341791187130174790297318841;
static const double E5_10 = 0.8192320648511571246570742613e-1;
static const double E5_11 = -0.2235530786388629525884427845e-1;
static const double D0_0 = -0.84289382761090128651353491142e+1;
static const double D0_5 = 0.56671495351937776962531783590;
static const double D0_6 = -0.30689499459498916912797304727e+1;
static const double D0_7 = 0.23846676565120698287728149680e+1;
static const double D0_8 = 0.21170345824450282767155149946e+1;
static const double D0_9 = -0.87139158377797299206789907490;
static const double D0_10 = 0.22404374302607882758541771650e+1;
static const double D0_11 = 0.63157877876946881815570249290;
static const double D0_12 = -0.88990336451333310820698117400e-1;
static const double D0_13 = 0.18148505520854727256656404962e+2;
static const double D0_14 = -0.91946323924783554000451984436e+1;
static const double D0_15 = -0.44360363875948939664310572000e+1;
static const double D1_0 = 0.10427508642579134603413151009e+2;
static const double D1_5 = 0.24228349177525818288430175319e+3;
static const double D1_6 = 0.16520045171727028198505394887e+3;
static const double D1_7 = -0.37454675472269020279518312152e+3;
static const double D1_8 = -0.22113666853125306036270938578e+2;
static const double D1_9 = 0.77334326684722638389603898808e+1;
static const double D1_10 = -0.30674084731089398182061213626e+2;
static const double D1_11 = -0.93321305264302278729567221706e+1;
static const double D1_12 = 0.15697238121770843886131091075e+2;
static const double D1_13 = -0.31139403219565177677282850411e+2;
static const double D1_14 = -0.93529243588444783865713862664e+1;
static const double D1_15 = 0.35816841486394083752465898540e+2;
static const double D2_0 = 0.19985053242002433820987653617e+2;
static const double D2_5 = -0.38703730874935176555105901742e+3;
static const double D2_6 = -0.18917813819516756882830838328e+3;
static const double D2_7 = 0.52780815920542364900561016686e+3;
static const double D2_8 = -0.11573902539959630126141871134e+2;
static const double D2_9 = 0.68812326946963000169666922661e+1;
static const double D2_10 = -0.10006050966910838403183860980e+1;
static const double D2_11 = 0.77771377980534432092869265740;
static const double D2_12 = -0.27782057523535084065932004339e+1;
static const double D2_13 = -0.60196695231264120758267380846e+2;
static const double D2_14 = 0.84320405506677161018159903784e+2;
static const double D2_15 = 0.11992291136182789328035130030e+2;
static const double D3_0 = -0.25693933462703749003312586129e+2;
static const double D3_5 = -0.15418974869023643374053993627e+3;
static const double D3_6 = -0.23152937917604549567536039109e+3;
static const double D3_7 = 0.35763911791061412378285349910e+3;
static const double D3_8 = 0.93405324183624310003907691704e+2;
static const double D3_9 = -0.37458323136451633156875139351e+2;
static const double D3_10 = 0.10409964950896230045147246184e+3;
static const double D3_11 = 0.29840293426660503123344363579e+2;
static const double D3_12 = -0.43533456590011143754432175058e+2;
static const double D3_13 = 0.96324553959188282948394950600e+2;
static const double D3_14 = -0.39177261675615439165231486172e+2;
static const double D3_15 = -0.14972683625798562581422125276e+3;

/* Hairer's control constants (dop853.f defaults): safety factor, step-ratio bounds, PI exponent. */
static const double SAFE = 0.9, FAC1 = 0.333, FAC2 = 6.0, BETA = 0.0;
static const double UROUND = 2.3e-16;

static inline int finite_vec(const double *v)
{
    for (int i = 0; i < N; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* HINIT of dop853.f: first step from the size of f and an estimate of its derivative. */
static double hinit(const double *p, const double *y, const double *f0, double hmax,
                    double rtol, double atol, double *work, double *f1, long *nfev)
{
    double dnf = 0, dny = 0;
    for (int i = 0; i < N; i++) {
        double sk = atol + rtol * fabs(y[i]);
        dnf += (f0[i] / sk) * (f0[i] / sk);
        dny += (y[i] / sk) * (y[i] / sk);
    }
    double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : sqrt(dny / dnf) * 0.01;
    h = fmin(h, hmax);
    for (int i = 0; i < N; i++)
        work[i] = y[i] + h * f0[i];
    sf_rhs(work, p, f1);
    (*nfev)++;
    double der2 = 0;
    for (int i = 0; i < N; i++) {
        double sk = atol + rtol * fabs(y[i]);
        double d = (f1[i] - f0[i]) / sk;
        der2 += d * d;
    }
    der2 = sqrt(der2) / h;
    double der12 = fmax(fabs(der2), sqrt(dnf));
    double h1 = der12 <= 1e-15 ? fmax(1e-6, h * 1e-3) : pow(0.01 / der12, 1.0 / 8.0);
    h = fmin(100 * h, fmin(h1, hmax));
    return isfinite(h) && h > 0 ? h : 1e-6;
}

/*
 * Limit-cycle test. A periodic state of the filament is a quasi-steady solution A = e^(i nu t) Abar
 * (eq. quasi); along it every phase-invariant quantity is constant, while the state itself keeps
 * rotating at the rate |nu| = |f| / |y|. The invariants used are q = (|A_x|^2, |A_y|^2,
 * Re A_x A_y*, Im A_x A_y*) (planar: |A_x|^2); eta = (|dq/dt| / |q|) / (|f| / |y|) is their relative
 * rate of change per radian of phase, zero on a quasi-steady state and O(1) far from one. The test
 * is passed once eta < lc_tol has held at every accepted step for lc_periods phase periods.
 */
static inline double lc_eta(const double *y, const double *f, double *omega)
{
    double ny2 = 0, nf2 = 0;
    for (int i = 0; i < N; i++) {
        ny2 += y[i] * y[i];
        nf2 += f[i] * f[i];
    }
    if (!(ny2 > 0) || !(nf2 > 0)) {
        *omega = 0;
        return INFINITY;
    }
    *omega = sqrt(nf2 / ny2);
#if SF_DIM == 4
    double q0 = y[0] * y[0] + y[1] * y[1], q1 = y[2] * y[2] + y[3] * y[3];
    double q2 = y[0] * y[2] + y[1] * y[3], q3 = y[1] * y[2] - y[0] * y[3];
    double d0 = 2 * (y[0] * f[0] + y[1] * f[1]), d1 = 2 * (y[2] * f[2] + y[3] * f[3]);
    double d2 = f[0] * y[2] + y[0] * f[2] + f[1] * y[3] + y[1] * f[3];
    double d3 = f[1] * y[2] + y[1] * f[2] - f[0] * y[3] - y[0] * f[3];
    double nq = sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3);
    double nd = sqrt(d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3);
#else
    double nq = y[0] * y[0] + y[1] * y[1];
    double nd = fabs(2 * (y[0] * f[0] + y[1] * f[1]));
#endif
    return nd / (nq * *omega);
}

/* Record of accepted steps. The caller may lend buffers (external = 1, cap rows): a typical run
 * then fills them and no second call is needed to fetch it, which matters for short runs where
 * the Python round trip costs as much as the integration. On overflow the record moves to memory
 * malloc'd here (external = 0), released by sf_record_take. */
typedef struct {
    double *t, *y;
    long n, cap;
    int external;
} sf_record;

/* The append inlined in the step loop, the growth out of line: a call per accepted step made the
 * single-run copy of the loop measurably slower than the batch's (bench/kernel.py, overhead). */
static __attribute__((noinline)) int record_grow(sf_record *rec);
static inline int record_push(sf_record *rec, double t, const double *y)
{
    if (rec->n == rec->cap && !record_grow(rec))
        return 0;
    rec->t[rec->n] = t;
    memcpy(rec->y + rec->n * N, y, sizeof(double) * N);
    rec->n++;
    return 1;
}

static int record_grow(sf_record *rec)
{
    long cap = rec->cap ? 2 * rec->cap : 256;
    double *nt, *ny;
    if (rec->external) {
        nt = malloc(sizeof(double) * cap);
        ny = malloc(sizeof(double) * N * cap);
        if (!nt || !ny) {
            free(nt);
            free(ny);
            return 0;
        }
        memcpy(nt, rec->t, sizeof(double) * rec->n);
        memcpy(ny, rec->y, sizeof(double) * N * rec->n);
        rec->external = 0;
    } else {
        nt = realloc(rec->t, sizeof(double) * cap);
        if (!nt)
            return 0;
        rec->t = nt;
        ny = realloc(rec->y, sizeof(double) * N * cap);
        if (!ny)
            return 0;
    }
    rec->t = nt;
    rec->y = ny;
    rec->cap = cap;
    return 1;
}

void sf_free(void *ptr) { free(ptr); }

/* Copy a record into one caller-owned array (n rows of t, y_0 .. y_{N-1}) and release it. */
void sf_record_take(sf_record *rec, double *out)
{
    for (long k = 0; k < rec->n; k++) {
        out[k * (N + 1)] = rec->t[k];
        memcpy(out + k * (N + 1) + 1, rec->y + k * N, sizeof(double) * N);
    }
    if (!rec->external) {
        free(rec->t);
        free(rec->y);
    }
    rec->t = rec->y = NULL;
    rec->n = rec->cap = 0;
    rec->external = 0;
}

/*
 * Integrate y' = f(y; p) from t to t_end (forward). On return y holds the last accepted state and
 * *t_out its time. Optional outputs: y_eval (n_eval x N) at sorted times t_eval by the dense output;
 * rec, a record of every accepted step (initial point included).
 */
static int dop853(const double *restrict p, double t, double *restrict y, double t_end,
                  double rtol, double atol, const double *restrict opts,
                  const double *restrict t_eval, long n_eval, double *restrict y_eval,
                  long *n_eval_done, sf_record *rec, double *t_out, long *restrict counts)
{
    double K[16][N], y1[N], F[7][N];
    long nfev = 0, nstep = 0, naccept = 0, nreject = 0, ie = 0;
    int status = SF_DONE;

    const double hmax = opts[OPT_HMAX] > 0 ? opts[OPT_HMAX] : t_end - t;
    const long max_steps = opts[OPT_MAX_STEPS] > 0 ? (long)opts[OPT_MAX_STEPS] : 1000000L;
    const double lc_tol = opts[OPT_LC_TOL], lc_periods = opts[OPT_LC_PERIODS];
    const double blowup = opts[OPT_BLOWUP], decay = opts[OPT_DECAY];
    const double expo1 = 1.0 / 8.0 - BETA * 0.2, facc1 = 1.0 / FAC1, facc2 = 1.0 / FAC2;
    double facold = 1e-4, lc_start = 0;
    int lc_on = 0, reject = 0, last = 0, nonfinite_tries = 0;

    if (!(rtol > 0) || !(atol >= 0) || !isfinite(t) || !isfinite(t_end) || t_end < t) {
        status = SF_BAD_INPUT;
        goto done;
    }
    for (int j = 0; j < SF_NPAR; j++)
        if (!isfinite(p[j])) {
            status = SF_BAD_INPUT;
            goto done;
        }
    if (!finite_vec(y)) {
        status = SF_NONFINITE;
        goto done;
    }
    if (rec && !record_push(rec, t, y)) {
        status = SF_NO_MEMORY;
        goto done;
    }
    while (ie < n_eval && t_eval[ie] <= t) {
        memcpy(y_eval + ie * N, y, sizeof(double) * N);
        ie++;
    }
    if (t_end == t)
        goto done;

    sf_rhs(y, p, K[0]);
    nfev++;
    if (!finite_vec(K[0])) {
        status = SF_NONFINITE;
        goto done;
    }
    double h = opts[OPT_H0] > 0 ? fmin(opts[OPT_H0], hmax)
                                : hinit(p, y, K[0], hmax, rtol, atol, y1, K[1], &nfev);

    for (;;) {
        if (nstep >= max_steps) {
            status = SF_MAX_STEPS;
            break;
        }
        if (0.1 * fabs(h) <= fabs(t) * UROUND || !(h > 0)) {
            status = SF_STEP_TOO_SMALL;
            break;
        }
        if (t + 1.01 * h - t_end > 0) {
            h = t_end - t;
            last = 1;
        }
        nstep++;
        int i;
/* Stage s: y1 = y + h sum_j A[s][j] K[j]. The newest stage K[s-1] enters last, through one
 * multiply-add with the precomputed h A[s][s-1], so the sum of the older stages is formed while
 * f is still being evaluated for K[s-1] (shorter dependency chain; same sum up to rounding). */
#define STAGE(s, old, a_new)                                                   \
        {                                                                      \
            const double ha = h * (a_new);                                     \
            for (i = 0; i < N; i++)                                            \
                y1[i] = (y[i] + h * (old)) + ha * K[s - 1][i];                 \
            sf_rhs(y1, p, K[s]);                                               \
        }
        STAGE(1, 0.0, A1_0)
        STAGE(2, A2_0 * K[0][i], A2_1)
        STAGE(3, A3_0 * K[0][i], A3_2)
        STAGE(4, A4_0 * K[0][i] + A4_2 * K[2][i], A4_3)
        STAGE(5, A5_0 * K[0][i] + A5_3 * K[3][i], A5_4)
        STAGE(6, A6_0 * K[0][i] + A6_3 * K[3][i] + A6_4 * K[4][i], A6_5)
        STAGE(7, A7_0 * K[0][i] + A7_3 * K[3][i] + A7_4 * K[4][i] + A7_5 * K[5][i], A7_6)
        STAGE(8, A8_0 * K[0][i] + A8_3 * K[3][i] + A8_4 * K[4][i] + A8_5 * K[5][i]
                 + A8_6 * K[6][i], A8_7)
        STAGE(9, A9_0 * K[0][i] + A9_3 * K[3][i] + A9_4 * K[4][i] + A9_5 * K[5][i]
                 + A9_6 * K[6][i] + A9_7 * K[7][i], A9_8)
        STAGE(10, A10_0 * K[0][i] + A10_3 * K[3][i] + A10_4 * K[4][i] + A10_5 * K[5][i]
                 + A10_6 * K[6][i] + A10_7 * K[7][i] + A10_8 * K[8][i], A10_9)
        STAGE(11, A11_0 * K[0][i] + A11_3 * K[3][i] + A11_4 * K[4][i] + A11_5 * K[5][i]
                 + A11_6 * K[6][i] + A11_7 * K[7][i] + A11_8 * K[8][i] + A11_9 * K[9][i],
              A11_10)
        /* the new solution (order 8): row 12 of A is the weight vector B */
        double ynew[N], dsum[N];
        for (i = 0; i < N; i++) {
            dsum[i] = A12_0 * K[0][i] + A12_5 * K[5][i] + A12_6 * K[6][i] + A12_7 * K[7][i]
                      + A12_8 * K[8][i] + A12_9 * K[9][i] + A12_10 * K[10][i]
                      + A12_11 * K[11][i];
            ynew[i] = y[i] + h * dsum[i];
        }
        sf_rhs(ynew, p, K[12]);
        nfev += 12;

        /* error estimate: Hairer's combination of the 5th- and 3rd-order estimators */
        double err5 = 0, err3 = 0;
        for (i = 0; i < N; i++) {
            double rsk = 1.0 / (atol + rtol * fmax(fabs(y[i]), fabs(ynew[i])));
            double e3 = (dsum[i] - BHH0 * K[0][i] - BHH8 * K[8][i] - BHH11 * K[11][i]) * rsk;
            double e5 = (E5_0 * K[0][i] + E5_5 * K[5][i] + E5_6 * K[6][i] + E5_7 * K[7][i]
                         + E5_8 * K[8][i] + E5_9 * K[9][i] + E5_10 * K[10][i]
                         + E5_11 * K[11][i]) * rsk;
            err3 += e3 * e3;
            err5 += e5 * e5;
        }
        double deno = err5 + 0.01 * err3;
        if (deno <= 0)
            deno = 1;
        double err = fabs(h) * err5 * sqrt(1.0 / (N * deno));

        if (!isfinite(err) || !finite_vec(K[12])) {
            /* an overflowing trial step: shrink it; persistent non-finiteness is an error */
            if (++nonfinite_tries > 40) {
                status = SF_NONFINITE;
                break;
            }
            h *= 0.1;
            reject = 1;
            last = 0;
            continue;
        }
        nonfinite_tries = 0;
        /* err^expo1 with expo1 = 1/8 - 0.2 BETA; for the default BETA = 0 three square roots, not pow() */
        double fac11 = BETA == 0.0 ? sqrt(sqrt(sqrt(err))) : pow(err, expo1);
        double fac = BETA == 0.0 ? fac11 : fac11 / pow(facold, BETA);
        fac = fmax(facc2, fmin(facc1, fac / SAFE));
        double hnew = h / fac;

        if (err <= 1.0) {
            facold = fmax(err, 1e-4);
            naccept++;
            const double tnew = last ? t_end : t + h;
            if (ie < n_eval && t_eval[ie] <= tnew) {
                /* dense output of order 7: three extra stages (scipy rk.py, DOP853._dense_output_impl) */
                for (i = 0; i < N; i++)
                    y1[i] = y[i] + h * (A13_0 * K[0][i] + A13_6 * K[6][i] + A13_7 * K[7][i]
                                        + A13_8 * K[8][i] + A13_9 * K[9][i] + A13_10 * K[10][i]
                                        + A13_11 * K[11][i] + A13_12 * K[12][i]);
                sf_rhs(y1, p, K[13]);
                for (i = 0; i < N; i++)
                    y1[i] = y[i] + h * (A14_0 * K[0][i] + A14_5 * K[5][i] + A14_6 * K[6][i]
                                        + A14_7 * K[7][i] + A14_10 * K[10][i]
                                        + A14_11 * K[11][i] + A14_12 * K[12][i]
                                        + A14_13 * K[13][i]);
                sf_rhs(y1, p, K[14]);
                for (i = 0; i < N; i++)
                    y1[i] = y[i] + h * (A15_0 * K[0][i] + A15_5 * K[5][i] + A15_6 * K[6][i]
                                        + A15_7 * K[7][i] + A15_8 * K[8][i]
                                        + A15_12 * K[12][i] + A15_13 * K[13][i]
                                        + A15_14 * K[14][i]);
                sf_rhs(y1, p, K[15]);
                nfev += 3;
                for (i = 0; i < N; i++) {
                    double dy = ynew[i] - y[i];
                    F[0][i] = dy;
                    F[1][i] = h * K[0][i] - dy;
                    F[2][i] = 2 * dy - h * (K[12][i] + K[0][i]);
                }
#define DROW(r)                                                                          \
                for (i = 0; i < N; i++)                                                   \
                    F[3 + r][i] = h * (D##r##_0 * K[0][i] + D##r##_5 * K[5][i]            \
                        + D##r##_6 * K[6][i] + D##r##_7 * K[7][i] + D##r##_8 * K[8][i]    \
                        + D##r##_9 * K[9][i] + D##r##_10 * K[10][i] + D##r##_11 * K[11][i] \
                        + D##r##_12 * K[12][i] + D##r##_13 * K[13][i]                     \
                        + D##r##_14 * K[14][i] + D##r##_15 * K[15][i]);
                DROW(0) DROW(1) DROW(2) DROW(3)
#undef DROW
                while (ie < n_eval && t_eval[ie] <= tnew) {
                    double x = (t_eval[ie] - t) / h, x1 = 1 - x;
                    for (i = 0; i < N; i++)
                        y_eval[ie * N + i] =
                            y[i] + x * (F[0][i] + x1 * (F[1][i] + x * (F[2][i] + x1 * (F[3][i]
                                 + x * (F[4][i] + x1 * (F[5][i] + x * F[6][i]))))));
                    ie++;
                }
            }
            t = tnew;
            memcpy(y, ynew, sizeof(double) * N);
            memcpy(K[0], K[12], sizeof(double) * N);
            if (!finite_vec(y)) {
                status = SF_NONFINITE;
                break;
            }
            if (rec && !record_push(rec, t, y)) {
                status = SF_NO_MEMORY;
                break;
            }
            if (blowup > 0 || decay > 0) {
                double ny2 = 0;
                for (i = 0; i < N; i++)
                    ny2 += y[i] * y[i];
                if (blowup > 0 && ny2 > blowup * blowup) {
                    status = SF_BLOWUP;
                    break;
                }
                if (decay > 0 && ny2 < decay * decay) {
                    status = SF_DECAY;
                    break;
                }
            }
            if (lc_tol > 0) {
                double omega;
                double eta = lc_eta(y, K[0], &omega);
                if (eta < lc_tol) {
                    if (!lc_on) {
                        lc_on = 1;
                        lc_start = t;
                    }
                    if (t - lc_start >= lc_periods * 6.283185307179586 / omega) {
                        status = SF_LIMIT_CYCLE;
                        break;
                    }
                } else {
                    lc_on = 0;
                }
            }
            if (last)
                break;
            if (fabs(hnew) > hmax)
                hnew = hmax;
            if (reject)
                hnew = fmin(fabs(hnew), fabs(h));
            reject = 0;
        } else {
            hnew = h / fmin(facc1, fac11 / SAFE);
            reject = 1;
            if (naccept >= 1)
                nreject++;
            last = 0;
        }
        h = hnew;
    }
#undef STAGE
done:
    if (t_out)
        *t_out = t;
    if (n_eval_done)
        *n_eval_done = ie;
    if (counts) {
        counts[CNT_NFEV] = nfev;
        counts[CNT_NSTEP] = nstep;
        counts[CNT_NACCEPT] = naccept;
        counts[CNT_NREJECT] = nreject;
    }
    return status;
}

/* ---------------------------------------------------------------------------------------------
 * Exported entry points (ctypes, codegen/kernel.py)
 */
int sf_dim(void) { return SF_DIM; }
int sf_npar(void) { return SF_NPAR; }
int sf_nopt(void) { return SF_NOPT; }
const char *sf_scene(void) { return SF_SCENE; }
const char *sf_source_sha256(void) { return SF_SOURCE_SHA256; }

/* Right-hand side, Jacobian, linearisation, steady residual at n points; parameter rows advance by
 * pstride doubles (0: one parameter vector for all points). */
void sf_rhs_many(long n, const double *y, const double *p, long pstride, double *out)
{
    for (long k = 0; k < n; k++)
        sf_rhs(y + k * N, p + k * pstride, out + k * N);
}

void sf_jacobian_many(long n, const double *y, const double *p, long pstride, double *out)
{
    for (long k = 0; k < n; k++)
        sf_jacobian(y + k * N, p + k * pstride, out + k * N * N);
}

void sf_linearisation_many(long n, const double *abar, const double *nu, const double *p,
                           long pstride, double *out)
{
    for (long k = 0; k < n; k++)
        sf_linearisation(abar + k * N, nu[k], p + k * pstride, out + k * N * N);
}

void sf_steady_many(long n, const double *abar, const double *nu, const double *p, long pstride,
                    double *out)
{
    for (long k = 0; k < n; k++)
        sf_steady_residual(abar + k * N, nu[k], p + k * pstride, out + k * N);
}

/* One trajectory. out (length N + 1 + SF_NCNT + 1, doubles): y_final, t_final, the counters and
 * the number of t_eval points filled, packed so the caller allocates one buffer. */
int sf_integrate(const double *p, double t0, const double *y0, double t_end, double rtol,
                 double atol, const double *opts, const double *t_eval, long n_eval,
                 double *y_eval, sf_record *rec, double *out)
{
    long counts[SF_NCNT], ne = 0;
    memcpy(out, y0, sizeof(double) * N);
    /* without t_eval, a copy with the dense output compiled out, as the batch's is */
    int st = n_eval > 0 ? dop853(p, t0, out, t_end, rtol, atol, opts, t_eval, n_eval, y_eval, &ne,
                                 rec, out + N, counts)
                        : dop853(p, t0, out, t_end, rtol, atol, opts, NULL, 0, NULL, NULL, rec,
                                 out + N, counts);
    for (int k = 0; k < SF_NCNT; k++)
        out[N + 1 + k] = (double)counts[k];
    out[N + 1 + SF_NCNT] = (double)ne;
    return st;
}

typedef struct {
    long n, pstride, next;
    const double *Y0, *P, *opts;
    double t0, t_end, rtol, atol;
    double *Y, *T;
    int *status;
    long *counts;
} batch_job;

/* Rows are handed out in small chunks from a shared counter, so threads stay busy when
 * trajectories differ in cost (early events, rejected steps). */
static void *batch_worker(void *arg)
{
    batch_job *job = (batch_job *)arg;
    const long chunk = 8;
    for (;;) {
        long k0 = __atomic_fetch_add(&job->next, chunk, __ATOMIC_RELAXED);
        if (k0 >= job->n)
            break;
        long k1 = k0 + chunk < job->n ? k0 + chunk : job->n;
        for (long k = k0; k < k1; k++) {
            double *y = job->Y + k * N;
            memcpy(y, job->Y0 + k * N, sizeof(double) * N);
            job->status[k] = dop853(job->P + k * job->pstride, job->t0, y, job->t_end, job->rtol,
                                    job->atol, job->opts, NULL, 0, NULL, NULL, NULL, job->T + k,
                                    job->counts + k * SF_NCNT);
        }
    }
    return NULL;
}

/* Integrate n initial conditions (rows of Y0) with parameter rows P (stride pstride; 0 = shared)
 * on `threads` POSIX threads (0: all online cores). Returns the number of threads used. */
int sf_integrate_batch(long n, const double *Y0, const double *P, long pstride, double t0,
                       double t_end, double rtol, double atol, const double *opts, int threads,
                       double *Y, double *T, int *status, long *counts)
{
    batch_job job = {n, pstride, 0, Y0, P, opts, t0, t_end, rtol, atol, Y, T, status, counts};
    if (threads <= 0) {
        long c = sysconf(_SC_NPROCESSORS_ONLN);
        threads = c > 0 ? (int)c : 1;
    }
    if (threads > 256)
        threads = 256;
    if ((long)threads > (n + 7) / 8)
        threads = (int)((n + 7) / 8) > 0 ? (int)((n + 7) / 8) : 1;
    if (threads == 1) {
        batch_worker(&job);
        return 1;
    }
    pthread_t tid[256];
    int started = 0;
    for (int k = 1; k < threads; k++)
        if (pthread_create(&tid[started], NULL, batch_worker, &job) == 0)
            started++;
    batch_worker(&job); /* the calling thread works too */
    for (int k = 0; k < started; k++)
        pthread_join(tid[k], NULL);
    return started + 1;
}

/* Nanoseconds per right-hand-side call, measured over n calls in a dependent chain (each call's
 * input depends on the previous output, as between Runge-Kutta stages), so nothing is hoisted.
 * The dependency is y0 + 0 * dy, which keeps y equal to y0 (0 * dy cannot be folded under IEEE
 * rules): a state nudged by a tiny multiple of dy instead drifts from an exact zero component to
 * ~1e-305, whose products underflow into subnormals, and times the CPU's subnormal assists.
 * Returns wall-clock ns per call; *cpu_ns receives this thread's CPU time per call (the fairer
 * number on a machine shared with other jobs). */
static double ns_between(struct timespec a, struct timespec b)
{
    return (b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec);
}

double sf_bench_rhs(const double *y0, const double *p, long n, double *cpu_ns)
{
    double y[N], dy[N];
    memcpy(y, y0, sizeof(double) * N);
    struct timespec a, b, ca, cb;
    clock_gettime(CLOCK_MONOTONIC, &a);
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ca);
    for (long k = 0; k < n; k++) {
        sf_rhs(y, p, dy);
        for (int i = 0; i < N; i++)
            y[i] = y0[i] + 0.0 * dy[i];
    }
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cb);
    clock_gettime(CLOCK_MONOTONIC, &b);
    volatile double sink = y[0];
    (void)sink;
    if (cpu_ns)
        *cpu_ns = ns_between(ca, cb) / (double)n;
    return ns_between(a, b) / (double)n;
}
