/* Lumped LuGre friction with the Stribeck effect (tirefriction.models.lumped), normalized by Fn:
 *   dz/dt = vr - a*z,  a = theta*sigma0*|vr|/g(vr) + kappa*|r*omega|  [1/s]
 *   F/Fn  = sigma0*z + sigma1(vr)*dz/dt + sigma2*vr,  sigma1(vr) = sigma1*exp(-(vr/v_d)^2)  (v_d = 0: sigma1)
 * For held inputs a is constant: z(h) = z0*exp(-a*h) + vr*h*phi1(a*h), exactly (vr/a once a*h
 * overflows). */
#include <math.h>

#include "config.h"
#include "friction.h"
#include "numerics.h"

#define P(name) values[VR_##name]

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

static double decay_rate(const double *values, double vr) {
    return bristle_decay_rate(vr, P(sigma0), P(mu_c), P(mu_s), P(v_s), P(alpha), P(theta)) +
           P(kappa) * fabs(P(r) * P(omega));
}

double law_step(const double *values, double *state, double *work, double h, double *cost) {
    double vr = relative_velocity(P(v), P(omega), P(r)), a = decay_rate(values, vr), z = state[0];
    double z_mean;
    (void)work, (void)cost;
    held_relaxation(z, vr, a, h, &state[0], &z_mean);
    /* F/Fn is affine in z for held inputs: its step mean is its value at the mean of z */
    return P(sigma0) * z_mean + bristle_damping(vr, P(sigma1), P(v_d)) * (vr - a * z_mean) + P(sigma2) * vr;
}

void law_friction(const double *values, const double *state, double *work, double *z, double *mu) {
    double vr = relative_velocity(P(v), P(omega), P(r));
    double rate = vr - state[0] * decay_rate(values, vr);
    (void)work;
    *z = state[0];
    *mu = P(sigma0) * state[0] + bristle_damping(vr, P(sigma1), P(v_d)) * rate + P(sigma2) * vr;
}
