/* Elementary functions shared by the friction models (tirefriction.models.numerics and .kinematics). */
#ifndef TIREFRICTION_NUMERICS_H
#define TIREFRICTION_NUMERICS_H

/* (1 - exp(-x))/x for x >= 0, phi1(0) = 1. */
double phi1(double x);
/* (x - 1 + exp(-x))/x^2 for x >= 0, phi2(0) = 1/2. */
double phi2(double x);
/* h*phi1(a*h), h*phi2(a*h), h*phi3(a*h) [s] for a >= 0; 1/a, 1/a, 1/(2a) where a*h overflows. */
void relaxation_integrals(double a, double h, double weights[3]);
/* z(h) and its mean over the step of dz/dt = b - a*z held from z (tirefriction.models.numerics.held_relaxation). */
void held_relaxation(double z, double b, double a, double h, double *end, double *mean);
/* phi2(x)/phi1(x): the cell rule that is exact for profiles A + B*exp(-x*s). */
double exponential_cell_weight(double x);
/* vr = r*omega - v [m/s] */
double relative_velocity(double v, double omega, double r);

/* Speeds below it count as at rest [m/s, and rad/s for a wheel] (tirefriction.models.kinematics.REST_SPEED). */
#define REST_SPEED 1e-5
/* Braking (|r*omega| <= |v|): (v - r*omega)/v; driving: (r*omega - v)/(r*omega); 0 at standstill. */
double slip_ratio(double v, double omega, double r);
/* g(vr) = mu_c + (mu_s - mu_c)*exp(-|vr/v_s|^alpha) */
double stribeck(double vr, double mu_c, double mu_s, double v_s, double alpha);
/* theta*sigma0*|vr|/g(vr) [1/s] */
double bristle_decay_rate(double vr, double sigma0, double mu_c, double mu_s, double v_s, double alpha, double theta);
/* sigma1*exp(-(vr/v_d)^2) [s/m]; v_d <= 0: sigma1 */
double bristle_damping(double vr, double sigma1, double v_d);
/* (1/2 - phi2(x))/x for x >= 0, phi3(0) = 1/6. */
double phi3(double x);
/* The divided difference exp[x_0..x_(count-1)] of exp at finite points, count <= 4 (repeats allowed). */
double exp_divided_difference(const double *points, int count);
/* M_k(x) = integral over [0, 1] of v^k*exp(-x*v) dv, k = 1..4, for x >= 0. */
void power_moments(double x, double moments[4]);
/* exp[0, -x, -q] and exp[0, 0, -x, -q] for x, q >= 0 (integrals of exp over a triangle and a tetrahedron). */
void simplex_integrals(double x, double q, double *triangle, double *tetrahedron);
/* The 12-point Gauss-Legendre rule on [0, 1] (numerics.GAUSS_LEGENDRE_12) */
extern const double GAUSS_LEGENDRE_12_NODES[12], GAUSS_LEGENDRE_12_WEIGHTS[12];

/* omega0 = v0*(1 - slip0)/r [rad/s]: the wheel at the initial braking slip slip0 of a hub at v0 [m/s]
 * (tirefriction.models.wheel.initial_wheel_speed). */
double initial_wheel_speed(double v0, double slip0, double r);
/* omega [rad/s] after h [s] of J*domega/dt = T_drive - T_brake*sgn(omega) - r*F with F and the torques
 * held, the Coulomb brake locking (and releasing) the wheel within the step
 * (tirefriction.models.wheel.wheel_step). */
double wheel_rotation_step(double omega, double F, double T_drive, double T_brake, double h, double J, double r);
/* E = exp(A) of the n x n matrix A (row major, n <= 8): scaling and squaring of the Taylor series
 * (tirefriction.models.vehicle.matrix_exponential). */
void matrix_exponential(const double *A, int n, double *E);

#endif
