/* Lumped 2D LuGre friction with the aligning moment (tirefriction.models.lumped2d), normalized by Fn:
 *   vr = (r*omega - v, -v_y),  c = |r*omega|,  C_i = theta*sigma0_i*|M_k^2 vr|/(g(vr)*mu_ki^2)
 *   dz_x/dt = vr_x - a_x*z_x,  a_x = C_x + kappa*c
 *   dz_y/dt = vr_y - a_y*z_y,  a_y = C_y + kappa_y*c
 *   dz_m/dt = -b*z_m - r*omega*z_y,  b = C_y + 6*c/L  (z_m along the wheel's x axis)
 *   Fx/Fn = sigma0*z_x + sigma1(vr)*dz_x/dt + sigma2*vr_x, Fy/Fn alike, Mz/Fn = sigma0_y*z_m + sigma1_y(vr)*dz_m/dt
 * For held inputs the rates are constant and the step is exact (divided differences of exp).
 * The FMU around it: combined_slip.c. */
#include <math.h>
#include <string.h>

#include "combined_slip.h"
#include "config.h"
#include "model.h"
#include "numerics.h"

#define P(name) values[VR_##name]

typedef struct {
    double vr_x, vr_y, a_x, a_y, b, c, w, damping_x, damping_y; /* w = r*omega */
} Rates;

size_t law2d_state_size(const double *values) {
    (void)values;
    return 3;
}

size_t law2d_work_size(const double *values) {
    (void)values;
    return 0;
}

size_t law2d_state_used(const double *values, const double *state) {
    (void)values, (void)state;
    return 3;
}

void law2d_initial_state(const double *values, double *state) {
    (void)values;
    memset(state, 0, 3 * sizeof(double));
}

/* a restored state: three finite deflections (the layer has checked its size) */
int law2d_state_valid(const double *values, const double *state) {
    (void)values;
    return all_finite(state, 3);
}

static Rates rates(const double *values) {
    DecayRates d = decay_rates(values);
    Rates q;
    q.vr_x = d.vr_x;
    q.vr_y = d.vr_y;
    q.w = P(r) * P(omega);
    q.c = fabs(q.w);
    q.a_x = d.C_x + P(kappa) * q.c;
    q.a_y = d.C_y + P(kappa_y) * q.c;
    q.b = d.C_y + 6.0 * q.c / P(L);
    q.damping_x = bristle_damping(d.speed, P(sigma1), P(v_d));
    q.damping_y = bristle_damping(d.speed, P(sigma1_y), P(v_d));
    return q;
}

/* the normalized forces at (z_x, z_y, z_m), or at their step means: they are affine in them */
static void forces(const double *values, const Rates *q, const double *z, double *f) {
    f[0] = P(sigma0) * z[0] + q->damping_x * (q->vr_x - q->a_x * z[0]) + P(sigma2) * q->vr_x;
    f[1] = P(sigma0_y) * z[1] + q->damping_y * (q->vr_y - q->a_y * z[1]) + P(sigma2_y) * q->vr_y;
    f[2] = P(sigma0_y) * z[2] + q->damping_y * (-q->b * z[2] - q->w * z[1]);
}

/* T[k] = h*E[-b*h, -a*h, 0 (k times)], k = 0, 1, 2, for a*h finite (tirefriction.models.lumped2d._moment_weights):
 * T[0] = exp(-min*h)*h*phi1(|b - a|*h); with the larger rate R >= 1/h the recursion of divided differences,
 * else the Taylor series of simplex_integrals (every point within 1 of 0) */
static void moment_weights(double a, double b, double h, double T[3]) {
    double low = fmin(a, b), high = fmax(a, b), spread = (high - low) * h;
    T[0] = exp(-low * h) * (isinf(spread) ? 1.0 / (high - low) : h * phi1(spread));
    if (high * h < 1.0) {
        simplex_integrals(b * h, a * h, &T[1], &T[2]);
        T[1] *= h;
        T[2] *= h;
    } else {
        double weights[3], scale = high * h;
        relaxation_integrals(low, h, weights);
        if (isinf(scale)) { /* divided by R, then by h */
            T[1] = (weights[0] - T[0]) / high / h;
            T[2] = (weights[1] - T[1]) / high / h;
        } else {
            T[1] = (weights[0] - T[0]) / scale;
            T[2] = (weights[1] - T[1]) / scale;
        }
    }
}

void law2d_forces(const double *values, const double *state, double *work, double f[3]) {
    Rates q = rates(values);
    (void)work;
    forces(values, &q, state, f);
}

void law2d_step(const double *values, double *state, double *work, double h, double means[3], double ends[3]) {
    Rates q = rates(values);
    double end[3], mean[3];
    (void)work;
    held_relaxation(state[0], q.vr_x, q.a_x, h, &end[0], &mean[0]);
    if (isinf(q.a_y * h)) { /* the lateral states at their steady values */
        end[1] = mean[1] = q.a_y > 0.0 ? q.vr_y / q.a_y : 0.0;
        end[2] = mean[2] = q.b > 0.0 ? -q.w * end[1] / q.b : 0.0;
    } else {
        double T[3];
        held_relaxation(state[1], q.vr_y, q.a_y, h, &end[1], &mean[1]);
        moment_weights(q.a_y, q.b, h, T);
        if (q.a_y * h < 1.0) {
            end[2] = state[2] * exp(-q.b * h) - q.w * (state[1] * T[0] + (q.vr_y * h) * T[1]);
            mean[2] = state[2] * phi1(q.b * h) - q.w * (state[1] * T[1] + (q.vr_y * h) * T[2]);
        } else { /* z_y = z_s + d*exp(-a_y*t) */
            double z_s = q.vr_y / q.a_y, d = state[1] - z_s, W[3];
            relaxation_integrals(q.b, h, W);
            end[2] = state[2] * exp(-q.b * h) - q.w * (z_s * W[0] + d * T[0]);
            mean[2] = state[2] * phi1(q.b * h) - q.w * (z_s * W[1] + d * T[1]);
        }
    }
    forces(values, &q, mean, means);
    memcpy(state, end, sizeof end);
    forces(values, &q, state, ends); /* the inputs are held: the same rates */
}
