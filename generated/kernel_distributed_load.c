/*
 * Amplitude equation kernel, scene "distributed_load" (state dimension 4).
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
 * Scene: the full 4-dimensional system
 * State y = (Ax_r, Ax_i, Ay_r, Ay_i); p = (alpha_r, alpha_i, beta_r, beta_i, gamma_r, gamma_i, xi_par_r, xi_par_i, xi_perp_r, xi_perp_i, dF, G).
 *
 * Self-contained C99: every function is static inline and nothing is included, so a C program may
 * #include this file and call any subset of the functions (clean under -Wall -Wextra -Werror).
 */

#ifndef SF_KERNEL_DISTRIBUTED_LOAD_C
#define SF_KERNEL_DISTRIBUTED_LOAD_C

#define SF_SCENE "distributed_load"
#define SF_DIM 4
#define SF_NPAR 12
#define SF_SOURCE_SHA256 "e7744f8a67f3eb18ecc03aad1ab7e7eb509f0fbfe0b41880deb127aa2029f8d8"
#define SF_EXPRESSION_SHA256 "e7744f8a67f3eb18ecc03aad1ab7e7eb509f0fbfe0b41880deb127aa2029f8d8"

/* eq. (amplitude shear): dy = f(y; p), components Re dA_x/dt, Im dA_x/dt, Re dA_y/dt, Im dA_y/dt */
static inline void sf_rhs(const double *restrict y, const double *restrict p, double *restrict dy)
{
    const double Ax_r = y[0];
    const double Ax_i = y[1];
    const double Ay_r = y[2];
    const double Ay_i = y[3];
    const double alpha_r = p[0];
    const double alpha_i = p[1];
    const double beta_r = p[2];
    const double beta_i = p[3];
    const double gamma_r = p[4];
    const double gamma_i = p[5];
    const double xi_par_r = p[6];
    const double xi_par_i = p[7];
    const double xi_perp_r = p[8];
    const double xi_perp_i = p[9];
    const double dF = p[10];
    const double G = p[11];
    const double t0 = -dF*gamma_r;
    const double t1 = (G*G);
    const double t2 = t0 + t1*xi_par_r;
    const double t3 = -dF*gamma_i;
    const double t4 = t1*xi_par_i + t3;
    const double t5 = Ax_i*Ax_r + Ay_i*Ay_r;
    const double t6 = Ax_i*alpha_r - Ax_r*alpha_i;
    const double t7 = (Ax_r*Ax_r);
    const double t8 = (Ay_r*Ay_r);
    const double t9 = (Ax_i*Ax_i) + (Ay_i*Ay_i);
    const double t10 = t7 + t8 + t9;
    const double t11 = Ax_i*alpha_i + Ax_r*alpha_r;
    const double t12 = -t7 - t8 + t9;
    const double t13 = 2.0*t5;
    const double t14 = t0 + t1*xi_perp_r;
    const double t15 = t1*xi_perp_i + t3;
    const double t16 = Ay_i*alpha_r - Ay_r*alpha_i;
    const double t17 = Ay_i*alpha_i + Ay_r*alpha_r;
    dy[0] = Ax_i*t4 - Ax_r*t2 - t10*(Ax_i*beta_i - Ax_r*beta_r) - t11*t12 + 2.0*t5*t6;
    dy[1] = -Ax_i*t2 - Ax_r*t4 + t10*(Ax_i*beta_r + Ax_r*beta_i) + t11*t13 + t12*t6;
    dy[2] = Ay_i*t15 - Ay_r*t14 - t10*(Ay_i*beta_i - Ay_r*beta_r) - t12*t17 + 2.0*t16*t5;
    dy[3] = -Ay_i*t14 - Ay_r*t15 + t10*(Ay_i*beta_r + Ay_r*beta_i) + t12*t16 + t13*t17;
}

/* exact Jacobian of eq. (amplitude shear): J[i*SF_DIM + j] = d f_i / d y_j */
static inline void sf_jacobian(const double *restrict y, const double *restrict p, double *restrict J)
{
    const double Ax_r = y[0];
    const double Ax_i = y[1];
    const double Ay_r = y[2];
    const double Ay_i = y[3];
    const double alpha_r = p[0];
    const double alpha_i = p[1];
    const double beta_r = p[2];
    const double beta_i = p[3];
    const double gamma_r = p[4];
    const double gamma_i = p[5];
    const double xi_par_r = p[6];
    const double xi_par_i = p[7];
    const double xi_perp_r = p[8];
    const double xi_perp_i = p[9];
    const double dF = p[10];
    const double G = p[11];
    const double t0 = Ax_i*beta_i - Ax_r*beta_r;
    const double t1 = 2.0*Ax_r;
    const double t2 = (Ax_r*Ax_r);
    const double t3 = (Ay_r*Ay_r);
    const double t4 = (Ax_i*Ax_i) + (Ay_i*Ay_i);
    const double t5 = -t2 - t3 + t4;
    const double t6 = alpha_r*t5;
    const double t7 = Ax_i*Ax_r + Ay_i*Ay_r;
    const double t8 = 2.0*t7;
    const double t9 = alpha_i*t8;
    const double t10 = t2 + t3 + t4;
    const double t11 = beta_r*t10 + dF*gamma_r;
    const double t12 = t11 - t6 - t9;
    const double t13 = (G*G);
    const double t14 = Ax_i*alpha_r - Ax_r*alpha_i;
    const double t15 = 2.0*Ax_i;
    const double t16 = Ax_i*alpha_i + Ax_r*alpha_r;
    const double t17 = t1*t16 - t13*xi_par_r + t14*t15;
    const double t18 = alpha_i*t5;
    const double t19 = beta_i*t10 + dF*gamma_i;
    const double t20 = -2.0*alpha_r*t7 + t18 + t19;
    const double t21 = -t1*t14 - t13*xi_par_i + t15*t16;
    const double t22 = Ay_i*t14 + Ay_r*t16;
    const double t23 = Ay_i*t16 - Ay_r*t14;
    const double t24 = Ax_i*beta_r + Ax_r*beta_i;
    const double t25 = alpha_r*t8 - t18 + t19;
    const double t26 = t11 + t6 + t9;
    const double t27 = Ay_i*beta_i - Ay_r*beta_r;
    const double t28 = Ay_i*alpha_r - Ay_r*alpha_i;
    const double t29 = Ay_i*alpha_i + Ay_r*alpha_r;
    const double t30 = Ax_i*t28 + Ax_r*t29;
    const double t31 = Ax_i*t29 - Ax_r*t28;
    const double t32 = 2.0*Ay_r;
    const double t33 = 2.0*Ay_i;
    const double t34 = -t13*xi_perp_r + t28*t33 + t29*t32;
    const double t35 = -t13*xi_perp_i - t28*t32 + t29*t33;
    const double t36 = Ay_i*beta_r + Ay_r*beta_i;
    J[0] = -t0*t1 + t12 + t17;
    J[1] = -t0*t15 - t20 - t21;
    J[2] = -2.0*Ay_r*t0 + 2.0*t22;
    J[3] = -2.0*Ay_i*t0 - 2.0*t23;
    J[4] = t1*t24 + t21 + t25;
    J[5] = t15*t24 + t17 + t26;
    J[6] = 2.0*Ay_r*t24 + 2.0*t23;
    J[7] = 2.0*Ay_i*t24 + 2.0*t22;
    J[8] = -2.0*Ax_r*t27 + 2.0*t30;
    J[9] = -2.0*Ax_i*t27 - 2.0*t31;
    J[10] = t12 - t27*t32 + t34;
    J[11] = -t20 - t27*t33 - t35;
    J[12] = 2.0*Ax_r*t36 + 2.0*t31;
    J[13] = 2.0*Ax_i*t36 + 2.0*t30;
    J[14] = t25 + t32*t36 + t35;
    J[15] = t26 + t33*t36 + t34;
}

/* eq. (linearised about quasisteady): da/dt = L a about A = e^(i nu t) Abar, L[i*SF_DIM + j] */
static inline void sf_linearisation(const double *restrict abar, double nu, const double *restrict p, double *restrict L)
{
    const double abar0 = abar[0];
    const double abar1 = abar[1];
    const double abar2 = abar[2];
    const double abar3 = abar[3];
    const double alpha_r = p[0];
    const double alpha_i = p[1];
    const double beta_r = p[2];
    const double beta_i = p[3];
    const double gamma_r = p[4];
    const double gamma_i = p[5];
    const double xi_par_r = p[6];
    const double xi_par_i = p[7];
    const double xi_perp_r = p[8];
    const double xi_perp_i = p[9];
    const double dF = p[10];
    const double G = p[11];
    const double t0 = (abar3*abar3);
    const double t1 = alpha_r*t0;
    const double t2 = (abar0*abar0);
    const double t3 = alpha_r*t2;
    const double t4 = beta_r*t2;
    const double t5 = abar0*abar1;
    const double t6 = 2.0*t5;
    const double t7 = beta_i*t6;
    const double t8 = (abar2*abar2);
    const double t9 = beta_r*t8;
    const double t10 = beta_r*t0;
    const double t11 = dF*gamma_r;
    const double t12 = (G*G);
    const double t13 = t10 + t11 - t12*xi_par_r + t9;
    const double t14 = (abar1*abar1);
    const double t15 = beta_r*t14;
    const double t16 = 2.0*alpha_i;
    const double t17 = t16*t5;
    const double t18 = abar2*abar3;
    const double t19 = t16*t18;
    const double t20 = t15 - t17 - t19;
    const double t21 = alpha_r*t14;
    const double t22 = alpha_r*t8;
    const double t23 = t21 + t22;
    const double t24 = alpha_i*t8;
    const double t25 = alpha_i*t14;
    const double t26 = beta_i*t14;
    const double t27 = -nu;
    const double t28 = beta_i*t8;
    const double t29 = beta_i*t0;
    const double t30 = dF*gamma_i;
    const double t31 = -t12*xi_par_i + t27 + t28 + t29 + t30;
    const double t32 = beta_i*t2;
    const double t33 = -2.0*abar0*abar1*alpha_r - 2.0*abar2*abar3*alpha_r + t32;
    const double t34 = alpha_i*t2;
    const double t35 = alpha_i*t0;
    const double t36 = t34 + t35;
    const double t37 = abar1*abar2;
    const double t38 = beta_i*t37;
    const double t39 = abar0*abar2;
    const double t40 = abar3*alpha_r;
    const double t41 = abar1*t40 + alpha_r*t39;
    const double t42 = beta_r*t39 + t41;
    const double t43 = alpha_i*t37;
    const double t44 = abar0*abar3;
    const double t45 = alpha_i*t44;
    const double t46 = t43 - t45;
    const double t47 = abar1*abar3;
    const double t48 = alpha_i*t39 + alpha_i*t47;
    const double t49 = beta_i*t47 + t48;
    const double t50 = abar0*t40;
    const double t51 = alpha_r*t37;
    const double t52 = t50 - t51;
    const double t53 = t24 + t25 + t26;
    const double t54 = 2.0*abar2*t40 + alpha_r*t6;
    const double t55 = t1 + t3 + t4;
    const double t56 = t17 + t19;
    const double t57 = beta_i*t39 + t48;
    const double t58 = beta_i*t44;
    const double t59 = beta_r*t47 + t41;
    const double t60 = -t43 + t45;
    const double t61 = -t50 + t51;
    const double t62 = 2.0*t18;
    const double t63 = beta_i*t62;
    const double t64 = t11 - t12*xi_perp_r;
    const double t65 = -t12*xi_perp_i + t27 + t30;
    L[0] = -t1 + t13 + t20 + t23 + 3.0*t3 + 3.0*t4 - t7;
    L[1] = 2.0*abar0*abar1*beta_r + t24 - 3.0*t25 - 3.0*t26 - t31 - t33 - t36;
    L[2] = -2.0*t38 + 2.0*t42 + 2.0*t46;
    L[3] = 2.0*abar0*abar3*beta_r - 2.0*t49 - 2.0*t52;
    L[4] = beta_r*t6 + t31 + 3.0*t32 + 3.0*t34 - t35 + t53 + t54;
    L[5] = t13 + 3.0*t15 + 3.0*t21 - t22 + t55 + t56 + t7;
    L[6] = 2.0*beta_r*t37 + 2.0*t52 + 2.0*t57;
    L[7] = 2.0*t46 + 2.0*t58 + 2.0*t59;
    L[8] = 2.0*t42 - 2.0*t58 + 2.0*t60;
    L[9] = 2.0*abar1*abar2*beta_r - 2.0*t49 - 2.0*t61;
    L[10] = t10 + t20 - t21 + 3.0*t22 + t55 - t63 + t64 + 3.0*t9;
    L[11] = 2.0*abar2*abar3*beta_r - t28 - 3.0*t29 - t33 + t34 - 3.0*t35 - t53 - t65;
    L[12] = 2.0*beta_r*t44 + 2.0*t57 + 2.0*t61;
    L[13] = 2.0*t38 + 2.0*t59 + 2.0*t60;
    L[14] = beta_r*t62 + 3.0*t24 - t25 + t26 + 3.0*t28 + t29 + t32 + t36 + t54 + t65;
    L[15] = 3.0*t1 + 3.0*t10 + t15 + t23 - t3 + t4 + t56 + t63 + t64 + t9;
}

/* eq. (amplitude steady): residual of A = e^(i nu t) Abar (zero on a quasi-steady state) */
static inline void sf_steady_residual(const double *restrict abar, double nu, const double *restrict p, double *restrict r)
{
    const double abar0 = abar[0];
    const double abar1 = abar[1];
    const double abar2 = abar[2];
    const double abar3 = abar[3];
    const double alpha_r = p[0];
    const double alpha_i = p[1];
    const double beta_r = p[2];
    const double beta_i = p[3];
    const double gamma_r = p[4];
    const double gamma_i = p[5];
    const double xi_par_r = p[6];
    const double xi_par_i = p[7];
    const double xi_perp_r = p[8];
    const double xi_perp_i = p[9];
    const double dF = p[10];
    const double G = p[11];
    const double t0 = abar1*dF;
    const double t1 = (G*G);
    const double t2 = abar0*alpha_i - abar1*alpha_r;
    const double t3 = 2.0*t2;
    const double t4 = abar0*abar1;
    const double t5 = abar0*beta_i - abar1*beta_r;
    const double t6 = 2.0*t4;
    const double t7 = abar2*abar3;
    const double t8 = abar0*alpha_r + abar1*alpha_i;
    const double t9 = (abar0*abar0) - (abar1*abar1);
    const double t10 = abar0*beta_r + abar1*beta_i;
    const double t11 = (abar2*abar2) - (abar3*abar3);
    const double t12 = abar0*abar3 + abar1*abar2;
    const double t13 = abar0*abar2 - abar1*abar3;
    const double t14 = abar2*t12 - abar3*t13;
    const double t15 = abar2*t13 + abar3*t12;
    const double t16 = 2.0*t7;
    const double t17 = abar3*dF;
    const double t18 = abar2*alpha_i - abar3*alpha_r;
    const double t19 = abar2*beta_i - abar3*beta_r;
    const double t20 = abar2*alpha_r + abar3*alpha_i;
    const double t21 = abar2*beta_r + abar3*beta_i;
    const double t22 = abar0*t12 - abar1*t13;
    const double t23 = abar0*t13 + abar1*t12;
    r[0] = abar0*dF*gamma_r + abar1*nu - beta_i*t14 + beta_r*t15 - gamma_i*t0 - t1*(abar0*xi_par_r - abar1*xi_par_i) + t10*t9 + t11*t8 - t3*t4 - t3*t7 - t5*t6 + t8*t9;
    r[1] = abar0*dF*gamma_i - abar0*nu + beta_i*t15 + beta_r*t14 + gamma_r*t0 - t1*(abar0*xi_par_i + abar1*xi_par_r) + t10*t6 + t11*t2 + t16*t8 + t2*t9 + t5*t9 + t6*t8;
    r[2] = abar2*dF*gamma_r + abar3*nu - beta_i*t22 + beta_r*t23 - gamma_i*t17 - t1*(abar2*xi_perp_r - abar3*xi_perp_i) + t11*t20 + t11*t21 - t16*t18 - t16*t19 - t18*t6 + t20*t9;
    r[3] = abar2*dF*gamma_i - abar2*nu + beta_i*t23 + beta_r*t22 + gamma_r*t17 - t1*(abar2*xi_perp_i + abar3*xi_perp_r) + t11*t18 + t11*t19 + t16*t20 + t16*t21 + t18*t9 + t20*t6;
}

#endif /* SF_KERNEL_DISTRIBUTED_LOAD_C */
