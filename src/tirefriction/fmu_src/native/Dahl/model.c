/* Dahl friction (tirefriction.models.dahl), normalized by Fn.  With u = sigma0*z/mu_c:
 *   du/dt = (sigma0/mu_c)*vr*|1 - u*sgn(vr)|^beta*sgn(1 - u*sgn(vr)),  F/Fn = sigma0*z.
 * For held inputs w = 1 - u*sgn(vr) obeys dw/dt = -k*|w|^beta*sgn(w), k = sigma0*|vr|/mu_c,
 * which has a closed form for every beta, so the step is exact at any step size. */
#include <math.h>

#include "config.h"
#include "friction.h"
#include "numerics.h"

#define P(name) values[VR_##name]

/* Gauss-Legendre rule on [0, 1]: numpy.polynomial.legendre.leggauss(20) mapped to [0, 1] */
static const double GL_NODES[20] = {
    0.003435700407452502, 0.018014036361043095, 0.04388278587433703, 0.08044151408889061, 0.1268340467699246,
    0.1819731596367425,   0.24456649902458644,  0.3131469556422902,  0.38610707442917747, 0.46173673943325133,
    0.5382632605667487,   0.6138929255708225,   0.6868530443577098,  0.7554335009754136,  0.8180268403632576,
    0.8731659532300754,   0.9195584859111094,   0.956117214125663,   0.981985963638957,   0.9965642995925474};
static const double GL_WEIGHTS[20] = {
    0.008807003569575447, 0.020300714900193223, 0.031336024167054395, 0.04163837078835236,  0.05096505990862035,
    0.0590972659807593,   0.06584431922458844,  0.0710480546591912,   0.07458649323630212,  0.07637669356536314,
    0.07637669356536314,  0.07458649323630212,  0.0710480546591912,   0.06584431922458844,  0.0590972659807593,
    0.05096505990862035,  0.04163837078835236,  0.031336024167054395, 0.020300714900193223, 0.008807003569575447};

size_t law_state_size(const double *values) {
    (void)values;
    return 1;
}

size_t law_work_size(const double *values) {
    (void)values;
    return 0;
}

size_t law_state_used(const double *values, const double *state) {
    (void)values, (void)state;
    return 1;
}

void law_initial_state(const double *values, double *state) { (void)values, (void)state; } /* z = 0 */

/* 1 - D(1), where D(tau) = w(tau*h)/w0 and y = k*h*|w0|^(beta-1) */
static double decay_deficit(double y, double beta) {
    double c;
    if (isinf(y)) return 1.0; /* a step long beyond overflow: w has reached 0 */
    if (beta == 1.0) return -expm1(-y);
    c = (beta - 1.0) * y;
    if (c <= -1.0) return 1.0; /* beta < 1: w reached 0 within the step */
    return -expm1(-log1p(c) / (beta - 1.0));
}

/* 1 - mean over the step of D(tau) */
static double mean_decay_deficit(double y, double beta) {
    double c, exponent;
    if (isinf(y)) return 1.0;
    if (beta == 1.0) return y * phi2(y);
    c = (beta - 1.0) * y;
    if (y < 0.1 && fabs(c) < 0.5) {
        /* the closed form loses digits here; the integrand is analytic, 20 Gauss points are exact */
        double m = -1.0 / (beta - 1.0), sum = 0.0;
        for (int i = 0; i < 20; i++) sum += GL_WEIGHTS[i] * -expm1(m * log1p(c * GL_NODES[i]));
        return sum;
    }
    exponent = (beta - 2.0) / (beta - 1.0);
    if (c <= -1.0) return 1.0 - 1.0 / (fabs(c) * exponent);
    if (exponent == 0.0) return 1.0 - log1p(c) / c; /* beta = 2 */
    return 1.0 - expm1(exponent * log1p(c)) / (exponent * c);
}

double law_step(const double *values, double *state, double *work, double h, double *cost) {
    double vr = relative_velocity(P(v), P(omega), P(r)), z = state[0], z_ss, w0, y;
    (void)work, (void)cost;
    if (vr == 0.0) return P(sigma0) * z;
    z_ss = copysign(P(mu_c) / P(sigma0), vr); /* steady deflection for this sign of vr */
    w0 = 1.0 - z / z_ss;
    if (w0 == 0.0) return P(sigma0) * z;
    y = P(sigma0) * fabs(vr) / P(mu_c) * h * pow(fabs(w0), P(beta) - 1.0);
    state[0] = z + (z_ss - z) * decay_deficit(y, P(beta));
    return P(sigma0) * (z + (z_ss - z) * mean_decay_deficit(y, P(beta)));
}

void law_friction(const double *values, const double *state, double *work, double *z, double *mu) {
    (void)work;
    *z = state[0];
    *mu = P(sigma0) * state[0];
}
