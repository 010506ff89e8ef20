/* Lumped 2D LuGre friction with the aligning moment (tirefriction.models.lumped2d), normalized by Fn:
 *   vr = (r*omega - v, -v_y),  c = |r*omega|,  C_i = theta*sigma0_i*|M_k^2 vr|/(g(vr)*mu_ki^2)
 *   dz_x/dt = vr_x - a_x*z_x,  a_x = C_x + kappa*c
 *   dz_y/dt = vr_y - a_y*z_y,  a_y = C_y + kappa_y*c
 *   dz_m/dt = -b*z_m - r*omega*z_y,  b = C_y + 6*c/L  (z_m along the wheel's x axis)
 *   Fx/Fn = sigma0*z_x + sigma1(vr)*dz_x/dt + sigma2*vr_x, Fy/Fn alike, Mz/Fn = sigma0_y*z_m + sigma1_y(vr)*dz_m/dt
 * For held inputs the rates are constant and the step is exact (divided differences of exp).
 * At rest (|v|, |v_y|, |omega| <= REST_SPEED) the state is released and the forces are 0. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "config.h"
#include "model.h"
#include "numerics.h"

#define P(name) values[VR_##name]

typedef struct {
    double vr_x, vr_y, a_x, a_y, b, c, w, damping_x, damping_y; /* w = r*omega */
} Rates;

size_t model_state_size(const double *values) {
    (void)values;
    return 3;
}

size_t model_work_size(const double *values) {
    (void)values;
    return 0;
}

size_t model_state_used(const double *values, const double *state) {
    (void)values, (void)state;
    return 3;
}

void model_initial_state(const double *values, double *state) {
    (void)values;
    memset(state, 0, 3 * sizeof(double));
}

/* a restored state: three finite deflections (the layer has checked its size) */
int model_state_valid(const double *values, const double *state) {
    (void)values;
    return all_finite(state, 3);
}

int model_cross_check(const double *values, char *message, size_t size) {
    char first[32], second[32];
    if (P(mu_s) < P(mu_c)) {
        snprintf(message, size, CHECK_STRIBECK_ORDER, format_number(P(mu_s), first), format_number(P(mu_c), second));
        return 1;
    }
    if (P(mu_s_y) < P(mu_c_y)) {
        snprintf(message, size, CHECK_LATERAL_STRIBECK_ORDER, format_number(P(mu_s_y), first),
                 format_number(P(mu_c_y), second));
        return 1;
    }
    return 0;
}

int model_input_warning(const double *values, char *message, size_t size) {
    char Fn[32];
    if (!(P(Fn) < 0.0)) return 0;
    snprintf(message, size, "Fn = %s < 0: wheel off the ground, Fx = Fy = Mz = 0", format_number(P(Fn), Fn));
    return 1;
}

static int at_rest(const double *values) {
    return fabs(P(v)) <= REST_SPEED && fabs(P(v_y)) <= REST_SPEED && fabs(P(omega)) <= REST_SPEED;
}

/* sqrt(x^2 + y^2), by hypot only where the squares would underflow or overflow */
static double norm(double x, double y) {
    double square = x * x + y * y;
    return square > 1e-290 && square < 1e290 ? sqrt(square) : hypot(x, y);
}

static Rates rates(const double *values) {
    Rates q;
    double speed, C_x = 0.0, C_y = 0.0;
    q.vr_x = relative_velocity(P(v), P(omega), P(r));
    q.vr_y = -P(v_y);
    q.w = P(r) * P(omega);
    q.c = fabs(q.w);
    speed = norm(q.vr_x, q.vr_y);
    if (speed > 0.0) {
        double u_x = q.vr_x / speed, u_y = q.vr_y / speed; /* the unit vector: no underflow of M*vr */
        double kinetic_norm = norm(P(mu_c) * P(mu_c) * u_x, P(mu_c_y) * P(mu_c_y) * u_y); /* |M_k^2 u| */
        double kinetic = kinetic_norm / norm(P(mu_c) * u_x, P(mu_c_y) * u_y);
        double static_ =
            norm(P(mu_s) * P(mu_s) * u_x, P(mu_s_y) * P(mu_s_y) * u_y) / norm(P(mu_s) * u_x, P(mu_s_y) * u_y);
        double g = kinetic + (static_ - kinetic) * exp(-pow(speed / P(v_s), P(gamma)));
        double lambda = P(theta) * speed * kinetic_norm / g;
        C_x = lambda * P(sigma0) / (P(mu_c) * P(mu_c));
        C_y = lambda * P(sigma0_y) / (P(mu_c_y) * P(mu_c_y));
    }
    q.a_x = C_x + P(kappa) * q.c;
    q.a_y = C_y + P(kappa_y) * q.c;
    q.b = C_y + 6.0 * q.c / P(L);
    q.damping_x = bristle_damping(speed, P(sigma1), P(v_d));
    q.damping_y = bristle_damping(speed, P(sigma1_y), P(v_d));
    return q;
}

/* the normalized forces at (z_x, z_y, z_m), or at their step means: they are affine in them */
static void forces(const double *values, const Rates *q, const double *z, double *f) {
    f[0] = P(sigma0) * z[0] + q->damping_x * (q->vr_x - q->a_x * z[0]) + P(sigma2) * q->vr_x;
    f[1] = P(sigma0_y) * z[1] + q->damping_y * (q->vr_y - q->a_y * z[1]) + P(sigma2_y) * q->vr_y;
    f[2] = P(sigma0_y) * z[2] + q->damping_y * (-q->b * z[2] - q->w * z[1]);
}

static void write_forces(double *values, const double *f, int means) {
    double load = fmax(P(Fn), 0.0);
    double *out = means ? &values[VR_Fx_mean] : &values[VR_Fx];
    int rest = at_rest(values);
    out[0] = rest ? 0.0 : load * f[0];
    out[VR_Fy - VR_Fx] = rest ? 0.0 : load * f[1];
    out[VR_Mz - VR_Fx] = rest ? 0.0 : load * f[2];
}

/* the outputs at a state, with the rates of the inputs */
static void outputs_at(double *values, const Rates *q, const double *state) {
    double f[3];
    forces(values, q, state, f);
    write_forces(values, f, 0);
    write_forces(values, f, 1);
    P(slip) = slip_ratio(P(v), P(omega), P(r));
    P(alpha) = atan2(-P(v_y), fabs(P(v)));
}

void model_outputs(double *values, const double *state, double *work, double t) {
    Rates q = rates(values);
    (void)work, (void)t;
    outputs_at(values, &q, state);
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

const char *model_step(double *values, double *state, double *work, double t, double h) {
    Rates q = rates(values);
    double end[3], mean[3], f[3];
    if (at_rest(values)) {
        model_initial_state(values, state);
        model_outputs(values, state, work, t + h);
        return NULL;
    }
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
    forces(values, &q, mean, f);
    memcpy(state, end, sizeof end);
    outputs_at(values, &q, state); /* the inputs are held: the same rates */
    write_forces(values, f, 1);
    return NULL;
}
