/*
 * Amplitude equation kernel, scene "distributed_load_planar" (state dimension 2).
 * GENERATED FILE -- DO NOT EDIT. Regenerate with: python -m codegen emit
 *
 * Source:  amplitude_equation_distributed_load.json
 *   expression sha256: e7744f8a67f3eb18ecc03aad1ab7e7eb509f0fbfe0b41880deb127aa2029f8d8  (of the two srepr strings)
 *   declared sha256:   e7744f8a67f3eb18ecc03aad1ab7e7eb509f0fbfe0b41880deb127aa2029f8d8
 * Emitter sha256:      7eadd1fd907ac99bcdb009256205ae1f0f0c9255d5b8f881b24ce7a2b41a76fd
 *
 * Paper: Schnitzer, shear filament, section 4.2:
 *   eq. (amplitude shear)                 -> sf_rhs, sf_jacobian
 *   eq. (linearised about quasisteady)    -> sf_linearisation (derived: A = e^(i nu t)(Abar + a))
 *   eq. (amplitude steady)                -> sf_steady_residual
 * Scene: the invariant subspace A_y = 0 (2-dimensional)
 * State y = (Ax_r, Ax_i); p = (alpha_r, alpha_i, beta_r, beta_i, gamma_r, gamma_i, xi_par_r, xi_par_i, xi_perp_r, xi_perp_i, dF, G).
 *
 * Self-contained C99: every function is static inline and nothing is included, so a C program may
 * #include this file and call any subset of the functions (clean under -Wall -Wextra -Werror).
 */

#ifndef SF_KERNEL_DISTRIBUTED_LOAD_PLANAR_C
#define SF_KERNEL_DISTRIBUTED_LOAD_PLANAR_C

#define SF_SCENE "distributed_load_planar"
#define SF_DIM 2
#define SF_NPAR 12
#define SF_SOURCE_SHA256 "e7744f8a67f3eb18ecc03aad1ab7e7eb509f0fbfe0b41880deb127aa2029f8d8"
#define SF_EXPRESSION_SHA256 "e7744f8a67f3eb18ecc03aad1ab7e7eb509f0fbfe0b41880deb127aa2029f8d8"

/* eq. (amplitude shear): dy = f(y; p), components Re dA_x/dt, Im dA_x/dt */
static inline void sf_rhs(const double *restrict y, const double *restrict p, double *restrict dy)
{
    const double Ax_r = y[0];
    const double Ax_i = y[1];
    const double alpha_r = p[0];
    const double alpha_i = p[1];
    const double beta_r = p[2];
    const double beta_i = p[3];
    const double gamma_r = p[4];
    const double gamma_i = p[5];
    const double xi_par_r = p[6];
    const double xi_par_i = p[7];
    const double dF = p[10];
    const double G = p[11];
    const double t0 = (G*G);
    const double t1 = -dF*gamma_i + t0*xi_par_i;
    const double t2 = Ax_i*alpha_r - Ax_r*alpha_i;
    const double t3 = 2.0*Ax_i*Ax_r;
    const double t4 = Ax_i*beta_r - Ax_r*beta_i;
    const double t5 = -dF*gamma_r + t0*xi_par_r;
    const double t6 = Ax_i*alpha_i + Ax_r*alpha_r;
    const double t7 = (Ax_i*Ax_i) - (Ax_r*Ax_r);
    const double t8 = Ax_i*beta_i + Ax_r*beta_r;
    dy[0] = Ax_i*t1 - Ax_r*t5 + t2*t3 + t3*t4 - t6*t7 - t7*t8;
    dy[1] = -Ax_i*t5 - Ax_r*t1 + t2*t7 + t3*t6 + t3*t8 + t4*t7;
}

/* exact Jacobian of eq. (amplitude shear): J[i*SF_DIM + j] = d f_i / d y_j */
static inline void sf_jacobian(const double *restrict y, const double *restrict p, double *restrict J)
{
    const double Ax_r = y[0];
    const double Ax_i = y[1];
    const double alpha_r = p[0];
    const double alpha_i = p[1];
    const double beta_r = p[2];
    const double beta_i = p[3];
    const double gamma_r = p[4];
    const double gamma_i = p[5];
    const double xi_par_r = p[6];
    const double xi_par_i = p[7];
    const double dF = p[10];
    const double G = p[11];
    const double t0 = (G*G);
    const double t1 = t0*xi_par_r;
    const double t2 = Ax_i*alpha_r;
    const double t3 = Ax_r*alpha_i;
    const double t4 = t2 - t3;
    const double t5 = Ax_i*beta_r;
    const double t6 = Ax_r*beta_i;
    const double t7 = t5 - t6;
    const double t8 = Ax_i*alpha_i + Ax_r*alpha_r;
    const double t9 = Ax_i*beta_i + Ax_r*beta_r;
    const double t10 = (Ax_i*Ax_i) - (Ax_r*Ax_r);
    const double t11 = 2.0*Ax_i;
    const double t12 = alpha_r*t10 + beta_r*t10 + t11*t3 + t11*t6;
    const double t13 = t0*xi_par_i;
    const double t14 = dF*gamma_i;
    const double t15 = t11*t8;
    const double t16 = t11*t9;
    const double t17 = 2.0*Ax_r;
    const double t18 = t17*t4;
    const double t19 = t17*t7;
    const double t20 = -alpha_i*t10 - beta_i*t10 + t17*t2 + t17*t5;
    J[0] = 2.0*Ax_i*t4 + 2.0*Ax_i*t7 + 2.0*Ax_r*t8 + 2.0*Ax_r*t9 + dF*gamma_r - t1 - t12;
    J[1] = t13 - t14 - t15 - t16 + t18 + t19 + t20;
    J[2] = -t13 + t14 + t15 + t16 - t18 - t19 + t20;
    J[3] = dF*gamma_r - t1 + t11*t4 + t11*t7 + t12 + t17*t8 + t17*t9;
}

/* eq. (linearised about quasisteady): da/dt = L a about A = e^(i nu t) Abar, L[i*SF_DIM + j] */
static inline void sf_linearisation(const double *restrict abar, double nu, const double *restrict p, double *restrict L)
{
    const double abar0 = abar[0];
    const double abar1 = abar[1];
    const double alpha_r = p[0];
    const double alpha_i = p[1];
    const double beta_r = p[2];
    const double beta_i = p[3];
    const double gamma_r = p[4];
    const double gamma_i = p[5];
    const double xi_par_r = p[6];
    const double xi_par_i = p[7];
    const double dF = p[10];
    const double G = p[11];
    const double t0 = (abar1*abar1);
    const double t1 = alpha_r*t0;
    const double t2 = beta_r*t0;
    const double t3 = (abar0*abar0);
    const double t4 = alpha_r*t3;
    const double t5 = beta_r*t3;
    const double t6 = 2.0*abar0*abar1;
    const double t7 = alpha_i*t6;
    const double t8 = beta_i*t6;
    const double t9 = (G*G);
    const double t10 = dF*gamma_r - t9*xi_par_r;
    const double t11 = alpha_i*t3;
    const double t12 = beta_i*t3;
    const double t13 = alpha_i*t0;
    const double t14 = beta_i*t0;
    const double t15 = dF*gamma_i - nu - t9*xi_par_i;
    L[0] = t1 + t10 + t2 + 3.0*t4 + 3.0*t5 - t7 - t8;
    L[1] = 2.0*abar0*abar1*alpha_r + 2.0*abar0*abar1*beta_r - t11 - t12 - 3.0*t13 - 3.0*t14 - t15;
    L[2] = alpha_r*t6 + beta_r*t6 + 3.0*t11 + 3.0*t12 + t13 + t14 + t15;
    L[3] = 3.0*t1 + t10 + 3.0*t2 + t4 + t5 + t7 + t8;
}

/* eq. (amplitude steady): residual of A = e^(i nu t) Abar (zero on a quasi-steady state) */
static inline void sf_steady_residual(const double *restrict abar, double nu, const double *restrict p, double *restrict r)
{
    const double abar0 = abar[0];
    const double abar1 = abar[1];
    const double alpha_r = p[0];
    const double alpha_i = p[1];
    const double beta_r = p[2];
    const double beta_i = p[3];
    const double gamma_r = p[4];
    const double gamma_i = p[5];
    const double xi_par_r = p[6];
    const double xi_par_i = p[7];
    const double dF = p[10];
    const double G = p[11];
    const double t0 = abar1*dF;
    const double t1 = (G*G);
    const double t2 = abar0*alpha_i - abar1*alpha_r;
    const double t3 = 2.0*abar0*abar1;
    const double t4 = abar0*beta_i - abar1*beta_r;
    const double t5 = abar0*alpha_r + abar1*alpha_i;
    const double t6 = (abar0*abar0) - (abar1*abar1);
    const double t7 = abar0*beta_r + abar1*beta_i;
    r[0] = abar0*dF*gamma_r + abar1*nu - gamma_i*t0 - t1*(abar0*xi_par_r - abar1*xi_par_i) - t2*t3 - t3*t4 + t5*t6 + t6*t7;
    r[1] = abar0*dF*gamma_i - abar0*nu + gamma_r*t0 - t1*(abar0*xi_par_i + abar1*xi_par_r) + t2*t6 + t3*t5 + t3*t7 + t4*t6;
}

#endif /* SF_KERNEL_DISTRIBUTED_LOAD_PLANAR_C */
