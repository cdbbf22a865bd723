/*
 * Amplitude equation kernel, scene "planar_order2" (state dimension 2).
 * GENERATED FILE -- DO NOT EDIT. Regenerate with: python -m codegen emit
 *
 * Source:  amplitude_equation_order2.json
 *   expression sha256: 1b7fa31b8f4add1880ccc4f48d74fe3fecb105f40d4da1dbcf32909d61395385  (of the two srepr strings)
 *   declared sha256:   1b7fa31b8f4add1880ccc4f48d74fe3fecb105f40d4da1dbcf32909d61395385
 * Emitter sha256:      7eadd1fd907ac99bcdb009256205ae1f0f0c9255d5b8f881b24ce7a2b41a76fd
 *
 * Paper: Schnitzer, shear filament, section 4.2:
 *   eq. (amplitude shear)                 -> sf_rhs, sf_jacobian
 *   eq. (linearised about quasisteady)    -> sf_linearisation (derived: A = e^(i nu t)(Abar + a))
 *   eq. (amplitude steady)                -> sf_steady_residual
 * Scene: the invariant subspace A_y = 0 (2-dimensional)
 * State y = (Ax_r, Ax_i); p = (alpha_r, alpha_i, beta_r, beta_i, gamma_r, gamma_i, xi_par_r, xi_par_i, xi_perp_r, xi_perp_i, gamma2_r, gamma2_i, eta_par_r, eta_par_i, eta_perp_r, eta_perp_i, zeta_par_r, zeta_par_i, zeta_perp_r, zeta_perp_i, alpha2_r, alpha2_i, beta2_r, beta2_i, mu_par_1_r, mu_par_1_i, mu_par_2_r, mu_par_2_i, mu_par_3_r, mu_par_3_i, mu_perp_1_r, mu_perp_1_i, mu_perp_2_r, mu_perp_2_i, mu_perp_3_r, mu_perp_3_i, rho1_r, rho1_i, rho2_r, rho2_i, rho3_r, rho3_i, dF, G).
 *
 * Self-contained C99: every function is static inline and nothing is included, so a C program may
 * #include this file and call any subset of the functions (clean under -Wall -Wextra -Werror).
 */

#ifndef SF_KERNEL_PLANAR_ORDER2_C
#define SF_KERNEL_PLANAR_ORDER2_C

#define SF_SCENE "planar_order2"
#define SF_DIM 2
#define SF_NPAR 44
#define SF_SOURCE_SHA256 "1b7fa31b8f4add1880ccc4f48d74fe3fecb105f40d4da1dbcf32909d61395385"
#define SF_EXPRESSION_SHA256 "1b7fa31b8f4add1880ccc4f48d74fe3fecb105f40d4da1dbcf32909d61395385"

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
    const double gamma2_r = p[10];
    const double gamma2_i = p[11];
    const double eta_par_r = p[12];
    const double eta_par_i = p[13];
    const double zeta_par_r = p[16];
    const double zeta_par_i = p[17];
    const double alpha2_r = p[20];
    const double alpha2_i = p[21];
    const double beta2_r = p[22];
    const double beta2_i = p[23];
    const double mu_par_1_r = p[24];
    const double mu_par_1_i = p[25];
    const double rho1_r = p[36];
    const double rho1_i = p[37];
    const double rho2_r = p[38];
    const double rho2_i = p[39];
    const double rho3_r = p[40];
    const double rho3_i = p[41];
    const double dF = p[42];
    const double G = p[43];
    const double t0 = Ax_i*alpha_r - Ax_r*alpha_i;
    const double t1 = Ax_i*beta_r - Ax_r*beta_i;
    const double t2 = Ax_i*alpha2_r - Ax_r*alpha2_i;
    const double t3 = Ax_i*beta2_r - Ax_r*beta2_i;
    const double t4 = Ax_i*alpha_i + Ax_r*alpha_r;
    const double t5 = (Ax_i*Ax_i);
    const double t6 = (Ax_r*Ax_r);
    const double t7 = -t6;
    const double t8 = t5 + t7;
    const double t9 = Ax_i*beta_i + Ax_r*beta_r;
    const double t10 = Ax_i*alpha2_i + Ax_r*alpha2_r;
    const double t11 = dF*t8;
    const double t12 = Ax_i*beta2_i + Ax_r*beta2_r;
    const double t13 = (G*G*G*G);
    const double t14 = (dF*dF);
    const double t15 = (G*G);
    const double t16 = dF*t15;
    const double t17 = dF*gamma_i + eta_par_i*t16 + gamma2_i*t14 + t13*zeta_par_i - t15*xi_par_i;
    const double t18 = dF*gamma_r + eta_par_r*t16 + gamma2_r*t14 + t13*zeta_par_r - t15*xi_par_r;
    const double t19 = Ax_i*mu_par_1_r - Ax_r*mu_par_1_i;
    const double t20 = 2.0*Ax_i*Ax_r;
    const double t21 = Ax_i*mu_par_1_i + Ax_r*mu_par_1_r;
    const double t22 = Ax_i*(-t5 + 3.0*t6);
    const double t23 = 3.0*t5 + t7;
    const double t24 = Ax_r*rho1_i*t23 - rho1_r*t22;
    const double t25 = Ax_r*rho2_i*t23 - rho2_r*t22;
    const double t26 = Ax_r*rho3_i*t23 - rho3_r*t22;
    const double t27 = Ax_r*t23;
    const double t28 = rho1_i*t22 + rho1_r*t27;
    const double t29 = rho2_i*t22 + rho2_r*t27;
    const double t30 = rho3_i*t22 + rho3_r*t27;
    const double t31 = dF*t20;
    dy[0] = 2.0*Ax_i*Ax_r*dF*t2 + 2.0*Ax_i*Ax_r*dF*t3 + 2.0*Ax_i*Ax_r*t0 + 2.0*Ax_i*Ax_r*t1 - Ax_i*t17 + Ax_r*t18 - t10*t11 - t11*t12 - t15*(-t19*t20 + t21*t8) - t20*t24 - t20*t25 - t20*t26 + t28*t8 + t29*t8 + t30*t8 - t4*t8 - t8*t9;
    dy[1] = Ax_i*t18 + Ax_r*t17 + t0*t8 + t1*t8 + t10*t31 + t11*t2 + t11*t3 + t12*t31 + t15*(t19*t8 + t20*t21) + t20*t28 + t20*t29 + t20*t30 + t20*t4 + t20*t9 + t24*t8 + t25*t8 + t26*t8;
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
    const double gamma2_r = p[10];
    const double gamma2_i = p[11];
    const double eta_par_r = p[12];
    const double eta_par_i = p[13];
    const double zeta_par_r = p[16];
    const double zeta_par_i = p[17];
    const double alpha2_r = p[20];
    const double alpha2_i = p[21];
    const double beta2_r = p[22];
    const double beta2_i = p[23];
    const double mu_par_1_r = p[24];
    const double mu_par_1_i = p[25];
    const double rho1_r = p[36];
    const double rho1_i = p[37];
    const double rho2_r = p[38];
    const double rho2_i = p[39];
    const double rho3_r = p[40];
    const double rho3_i = p[41];
    const double dF = p[42];
    const double G = p[43];
    const double t0 = (Ax_i*Ax_i);
    const double t1 = (Ax_r*Ax_r);
    const double t2 = -t1;
    const double t3 = t0 + t2;
    const double t4 = alpha_r*t3;
    const double t5 = beta_r*t3;
    const double t6 = (G*G);
    const double t7 = Ax_i*mu_par_1_r;
    const double t8 = Ax_r*mu_par_1_i;
    const double t9 = t7 - t8;
    const double t10 = 2.0*Ax_i;
    const double t11 = t10*t9;
    const double t12 = Ax_i*mu_par_1_i + Ax_r*mu_par_1_r;
    const double t13 = 2.0*Ax_r;
    const double t14 = t12*t13;
    const double t15 = mu_par_1_r*t3 + t10*t8;
    const double t16 = Ax_i*(-t0 + 3.0*t1);
    const double t17 = 3.0*t0 + t2;
    const double t18 = -Ax_r*rho1_i*t17 + rho1_r*t16;
    const double t19 = -t18;
    const double t20 = -Ax_r*rho2_i*t17 + rho2_r*t16;
    const double t21 = -t20;
    const double t22 = -Ax_r*rho3_i*t17 + rho3_r*t16;
    const double t23 = -t22;
    const double t24 = rho1_i*t16;
    const double t25 = Ax_r*t17;
    const double t26 = rho1_r*t25 + t24;
    const double t27 = rho2_i*t16;
    const double t28 = rho2_r*t25 + t27;
    const double t29 = rho3_i*t16;
    const double t30 = rho3_r*t25 + t29;
    const double t31 = Ax_r*t10;
    const double t32 = rho1_i*t31;
    const double t33 = rho1_r*t3 + t32;
    const double t34 = 3.0*t3;
    const double t35 = rho2_i*t31;
    const double t36 = rho2_r*t3 + t35;
    const double t37 = rho3_i*t31;
    const double t38 = rho3_r*t3 + t37;
    const double t39 = dF*t3;
    const double t40 = alpha2_r*t39;
    const double t41 = beta2_r*t39;
    const double t42 = Ax_r*alpha_i;
    const double t43 = t10*t42;
    const double t44 = Ax_r*beta_i;
    const double t45 = t10*t44;
    const double t46 = rho1_r*t31;
    const double t47 = -rho1_i*t3 + t46;
    const double t48 = 6.0*Ax_i*Ax_r;
    const double t49 = rho2_r*t31;
    const double t50 = -rho2_i*t3 + t49;
    const double t51 = rho3_r*t31;
    const double t52 = -rho3_i*t3 + t51;
    const double t53 = Ax_r*alpha2_i;
    const double t54 = dF*t10;
    const double t55 = t53*t54;
    const double t56 = Ax_r*beta2_i;
    const double t57 = t54*t56;
    const double t58 = (dF*dF);
    const double t59 = (G*G*G*G);
    const double t60 = Ax_i*alpha_r;
    const double t61 = -t42 + t60;
    const double t62 = Ax_i*beta_r;
    const double t63 = -t44 + t62;
    const double t64 = Ax_i*alpha_i + Ax_r*alpha_r;
    const double t65 = Ax_i*beta_i + Ax_r*beta_r;
    const double t66 = dF*t6;
    const double t67 = Ax_i*alpha2_r;
    const double t68 = -t53 + t67;
    const double t69 = Ax_i*beta2_r;
    const double t70 = -t56 + t69;
    const double t71 = Ax_i*alpha2_i + Ax_r*alpha2_r;
    const double t72 = dF*t13;
    const double t73 = Ax_i*beta2_i + Ax_r*beta2_r;
    const double t74 = dF*gamma_r + eta_par_r*t66 + gamma2_r*t58 + t10*t61 + t10*t63 + t13*t64 + t13*t65 + t54*t68 + t54*t70 + t59*zeta_par_r - t6*xi_par_r + t71*t72 + t72*t73;
    const double t75 = alpha_i*t3;
    const double t76 = beta_i*t3;
    const double t77 = t10*t12;
    const double t78 = t13*t9;
    const double t79 = -mu_par_1_i*t3 + t13*t7;
    const double t80 = t13*t19;
    const double t81 = t13*t21;
    const double t82 = t13*t23;
    const double t83 = alpha2_i*t39;
    const double t84 = beta2_i*t39;
    const double t85 = dF*gamma_i + eta_par_i*t66 + gamma2_i*t58 + t10*t64 + t10*t65 - t13*t61 - t13*t63 + t33*t48 - t34*t47 - t34*t50 - t34*t52 + t36*t48 + t38*t48 + t54*t71 + t54*t73 + t59*zeta_par_i - t6*xi_par_i - t68*t72 - t70*t72;
    const double t86 = -Ax_r*t17;
    const double t87 = -t3;
    J[0] = -t10*t19 - t10*t21 - t10*t23 - t13*t26 - t13*t28 - t13*t30 + t33*t34 + t34*t36 + t34*t38 - t4 - t40 - t41 - t43 - t45 + t47*t48 + t48*t50 + t48*t52 - t5 - t55 - t57 - t6*(-t11 - t14 + t15) + t74;
    J[1] = 2.0*Ax_i*Ax_r*alpha2_r*dF + 2.0*Ax_i*Ax_r*alpha_r + 2.0*Ax_i*Ax_r*beta2_r*dF + 2.0*Ax_i*Ax_r*beta_r + 2.0*Ax_i*t26 + 2.0*Ax_i*t28 + 2.0*Ax_i*t30 + t6*(-t77 + t78 + t79) - t75 - t76 - t80 - t81 - t82 - t83 - t84 - t85;
    J[2] = t10*t26 + t10*t28 + t10*t30 + t13*t60 + t13*t62 + t6*(t77 - t78 + t79) + t67*t72 + t69*t72 - t75 - t76 - t80 - t81 - t82 - t83 - t84 + t85;
    J[3] = -t10*t18 - t10*t20 - t10*t22 + t13*(-rho1_r*t86 + t24) + t13*(-rho2_r*t86 + t27) + t13*(-rho3_r*t86 + t29) + t34*(-rho1_r*t87 + t32) + t34*(-rho2_r*t87 + t35) + t34*(-rho3_r*t87 + t37) + t4 + t40 + t41 + t43 + t45 + t48*(rho1_i*t87 + t46) + t48*(rho2_i*t87 + t49) + t48*(rho3_i*t87 + t51) + t5 + t55 + t57 + t6*(t11 + t14 + t15) + t74;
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
    const double gamma2_r = p[10];
    const double gamma2_i = p[11];
    const double eta_par_r = p[12];
    const double eta_par_i = p[13];
    const double zeta_par_r = p[16];
    const double zeta_par_i = p[17];
    const double alpha2_r = p[20];
    const double alpha2_i = p[21];
    const double beta2_r = p[22];
    const double beta2_i = p[23];
    const double mu_par_1_r = p[24];
    const double mu_par_1_i = p[25];
    const double rho1_r = p[36];
    const double rho1_i = p[37];
    const double rho2_r = p[38];
    const double rho2_i = p[39];
    const double rho3_r = p[40];
    const double rho3_i = p[41];
    const double dF = p[42];
    const double G = p[43];
    const double t0 = (abar1*abar1);
    const double t1 = alpha_r*t0;
    const double t2 = beta_r*t0;
    const double t3 = (abar1*abar1*abar1*abar1);
    const double t4 = rho1_r*t3;
    const double t5 = rho2_r*t3;
    const double t6 = rho3_r*t3;
    const double t7 = (abar0*abar0);
    const double t8 = alpha_r*t7;
    const double t9 = beta_r*t7;
    const double t10 = (abar0*abar0*abar0*abar0);
    const double t11 = rho1_r*t10;
    const double t12 = rho2_r*t10;
    const double t13 = rho3_r*t10;
    const double t14 = dF*t0;
    const double t15 = alpha2_r*t14;
    const double t16 = beta2_r*t14;
    const double t17 = (G*G);
    const double t18 = t0*t17;
    const double t19 = mu_par_1_r*t18;
    const double t20 = 4.0*rho1_i;
    const double t21 = (abar1*abar1*abar1);
    const double t22 = abar0*t21;
    const double t23 = t20*t22;
    const double t24 = 4.0*t22;
    const double t25 = rho2_i*t24;
    const double t26 = rho3_i*t24;
    const double t27 = (abar0*abar0*abar0);
    const double t28 = abar1*t27;
    const double t29 = t20*t28;
    const double t30 = 4.0*t28;
    const double t31 = rho2_i*t30;
    const double t32 = rho3_i*t30;
    const double t33 = 2.0*abar0*abar1;
    const double t34 = alpha_i*t33;
    const double t35 = beta_i*t33;
    const double t36 = dF*t7;
    const double t37 = alpha2_r*t36;
    const double t38 = beta2_r*t36;
    const double t39 = t17*t7;
    const double t40 = mu_par_1_r*t39;
    const double t41 = dF*t33;
    const double t42 = alpha2_i*t41;
    const double t43 = beta2_i*t41;
    const double t44 = t17*t33;
    const double t45 = mu_par_1_i*t44;
    const double t46 = (dF*dF);
    const double t47 = (G*G*G*G);
    const double t48 = dF*t17;
    const double t49 = 6.0*t0*t7;
    const double t50 = dF*gamma_r + eta_par_r*t48 + gamma2_r*t46 + rho1_r*t49 + rho2_r*t49 + rho3_r*t49 - t17*xi_par_r + t47*zeta_par_r;
    const double t51 = alpha_i*t7;
    const double t52 = beta_i*t7;
    const double t53 = rho1_i*t10;
    const double t54 = rho2_i*t10;
    const double t55 = rho3_i*t10;
    const double t56 = alpha_i*t0;
    const double t57 = beta_i*t0;
    const double t58 = rho1_i*t3;
    const double t59 = rho2_i*t3;
    const double t60 = rho3_i*t3;
    const double t61 = alpha2_i*t36;
    const double t62 = beta2_i*t36;
    const double t63 = mu_par_1_i*t39;
    const double t64 = alpha2_i*t14;
    const double t65 = beta2_i*t14;
    const double t66 = mu_par_1_i*t18;
    const double t67 = dF*gamma_i + eta_par_i*t48 + gamma2_i*t46 - nu + rho1_i*t49 + rho2_i*t49 + rho3_i*t49 - t17*xi_par_i + t47*zeta_par_i;
    L[0] = t1 + 5.0*t11 + 5.0*t12 + 5.0*t13 + t15 + t16 + t19 + t2 - t23 - t25 - t26 - t29 - t31 - t32 - t34 - t35 + 3.0*t37 + 3.0*t38 + t4 + 3.0*t40 - t42 - t43 - t45 + t5 + t50 + t6 + 3.0*t8 + 3.0*t9;
    L[1] = 2.0*abar0*abar1*alpha2_r*dF + 2.0*abar0*abar1*alpha_r + 2.0*abar0*abar1*beta2_r*dF + 2.0*abar0*abar1*beta_r + 2.0*abar0*abar1*mu_par_1_r*t17 + 4.0*abar0*rho1_r*t21 + 4.0*abar0*rho2_r*t21 + 4.0*abar0*rho3_r*t21 + 4.0*abar1*rho1_r*t27 + 4.0*abar1*rho2_r*t27 + 4.0*abar1*rho3_r*t27 - t51 - t52 - t53 - t54 - t55 - 3.0*t56 - 3.0*t57 - 5.0*t58 - 5.0*t59 - 5.0*t60 - t61 - t62 - t63 - 3.0*t64 - 3.0*t65 - 3.0*t66 - t67;
    L[2] = alpha2_r*t41 + alpha_r*t33 + beta2_r*t41 + beta_r*t33 + mu_par_1_r*t44 + rho1_r*t24 + rho1_r*t30 + rho2_r*t24 + rho2_r*t30 + rho3_r*t24 + rho3_r*t30 + 3.0*t51 + 3.0*t52 + 5.0*t53 + 5.0*t54 + 5.0*t55 + t56 + t57 + t58 + t59 + t60 + 3.0*t61 + 3.0*t62 + 3.0*t63 + t64 + t65 + t66 + t67;
    L[3] = 3.0*t1 + t11 + t12 + t13 + 3.0*t15 + 3.0*t16 + 3.0*t19 + 3.0*t2 + t23 + t25 + t26 + t29 + t31 + t32 + t34 + t35 + t37 + t38 + 5.0*t4 + t40 + t42 + t43 + t45 + 5.0*t5 + t50 + 5.0*t6 + t8 + t9;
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
    const double gamma2_r = p[10];
    const double gamma2_i = p[11];
    const double eta_par_r = p[12];
    const double eta_par_i = p[13];
    const double zeta_par_r = p[16];
    const double zeta_par_i = p[17];
    const double alpha2_r = p[20];
    const double alpha2_i = p[21];
    const double beta2_r = p[22];
    const double beta2_i = p[23];
    const double mu_par_1_r = p[24];
    const double mu_par_1_i = p[25];
    const double rho1_r = p[36];
    const double rho1_i = p[37];
    const double rho2_r = p[38];
    const double rho2_i = p[39];
    const double rho3_r = p[40];
    const double rho3_i = p[41];
    const double dF = p[42];
    const double G = p[43];
    const double t0 = abar1*dF;
    const double t1 = (G*G);
    const double t2 = abar0*alpha_i - abar1*alpha_r;
    const double t3 = 2.0*abar1;
    const double t4 = abar0*t3;
    const double t5 = abar0*beta_i - abar1*beta_r;
    const double t6 = (G*G*G*G);
    const double t7 = (dF*dF);
    const double t8 = abar0*alpha2_i - abar1*alpha2_r;
    const double t9 = abar0*dF;
    const double t10 = t3*t9;
    const double t11 = abar0*beta2_i - abar1*beta2_r;
    const double t12 = abar0*alpha_r + abar1*alpha_i;
    const double t13 = (abar0*abar0);
    const double t14 = (abar1*abar1);
    const double t15 = -t14;
    const double t16 = t13 + t15;
    const double t17 = abar0*beta_r + abar1*beta_i;
    const double t18 = abar0*alpha2_r + abar1*alpha2_i;
    const double t19 = abar0*beta2_r + abar1*beta2_i;
    const double t20 = abar0*(-t13 + 3.0*t14);
    const double t21 = abar1*(3.0*t13 + t15);
    const double t22 = rho1_i*t20 - rho1_r*t21;
    const double t23 = rho2_i*t20 - rho2_r*t21;
    const double t24 = rho3_i*t20 - rho3_r*t21;
    const double t25 = abar0*mu_par_1_i - abar1*mu_par_1_r;
    const double t26 = abar0*mu_par_1_r + abar1*mu_par_1_i;
    const double t27 = rho1_i*t21 + rho1_r*t20;
    const double t28 = rho2_i*t21 + rho2_r*t20;
    const double t29 = rho3_i*t21 + rho3_r*t20;
    const double t30 = dF*t16;
    r[0] = abar0*dF*gamma_r + abar1*nu + dF*t1*(abar0*eta_par_r - abar1*eta_par_i) + dF*t16*t18 + dF*t16*t19 - gamma_i*t0 - t1*(abar0*xi_par_r - abar1*xi_par_i) - t1*(-t16*t26 + t25*t4) - t10*t11 - t10*t8 + t12*t16 + t16*t17 - t16*t27 - t16*t28 - t16*t29 - t2*t4 - t22*t4 - t23*t4 - t24*t4 - t4*t5 + t6*(abar0*zeta_par_r - abar1*zeta_par_i) + t7*(abar0*gamma2_r - abar1*gamma2_i);
    r[1] = -abar0*nu + dF*t1*(abar0*eta_par_i + abar1*eta_par_r) + gamma_i*t9 + gamma_r*t0 - t1*(abar0*xi_par_i + abar1*xi_par_r) + t1*(t16*t25 + t26*t4) + t10*t18 + t10*t19 + t11*t30 + t12*t4 + t16*t2 - t16*t22 - t16*t23 - t16*t24 + t16*t5 + t17*t4 + t27*t4 + t28*t4 + t29*t4 + t30*t8 + t6*(abar0*zeta_par_i + abar1*zeta_par_r) + t7*(abar0*gamma2_i + abar1*gamma2_r);
}

#endif /* SF_KERNEL_PLANAR_ORDER2_C */
