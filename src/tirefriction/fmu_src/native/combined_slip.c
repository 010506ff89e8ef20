/* The model of a combined-slip FMU around a normalized combined-slip law (combined_slip.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "combined_slip.h"
#include "config.h"
#include "model.h"
#include "numerics.h"

#define P(name) values[VR_##name]

size_t model_state_size(const double *values) { return law2d_state_size(values); }

size_t model_work_size(const double *values) { return law2d_work_size(values); }

size_t model_state_used(const double *values, const double *state) { return law2d_state_used(values, state); }

void model_initial_state(const double *values, double *state) {
    memset(state, 0, law2d_state_size(values) * sizeof(double));
    law2d_initial_state(values, state);
}

int model_state_valid(const double *values, const double *state) { return law2d_state_valid(values, state); }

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

DecayRates decay_rates(const double *values) {
    DecayRates q;
    q.vr_x = relative_velocity(P(v), P(omega), P(r));
    q.vr_y = -P(v_y);
    q.speed = norm(q.vr_x, q.vr_y);
    q.C_x = q.C_y = 0.0;
    if (q.speed > 0.0) {
        double u_x = q.vr_x / q.speed, u_y = q.vr_y / q.speed; /* the unit vector: no underflow of M*vr */
        double kinetic_norm = norm(P(mu_c) * P(mu_c) * u_x, P(mu_c_y) * P(mu_c_y) * u_y); /* |M_k^2 u| */
        double kinetic = kinetic_norm / norm(P(mu_c) * u_x, P(mu_c_y) * u_y);
        double static_ =
            norm(P(mu_s) * P(mu_s) * u_x, P(mu_s_y) * P(mu_s_y) * u_y) / norm(P(mu_s) * u_x, P(mu_s_y) * u_y);
        double g = kinetic + (static_ - kinetic) * exp(-pow(q.speed / P(v_s), P(gamma)));
        double lambda = P(theta) * q.speed * kinetic_norm / g;
        q.C_x = lambda * P(sigma0) / (P(mu_c) * P(mu_c));
        q.C_y = lambda * P(sigma0_y) / (P(mu_c_y) * P(mu_c_y));
    }
    return q;
}

static void write_forces(double *values, const double *f, int means) {
    double load = fmax(P(Fn), 0.0);
    double *out = means ? &values[VR_Fx_mean] : &values[VR_Fx];
    int rest = at_rest(values);
    out[0] = rest ? 0.0 : load * f[0];
    out[VR_Fy - VR_Fx] = rest ? 0.0 : load * f[1];
    out[VR_Mz - VR_Fx] = rest ? 0.0 : load * f[2];
}

static void write_kinematics(double *values) {
    P(slip) = slip_ratio(P(v), P(omega), P(r));
    P(alpha) = atan2(-P(v_y), fabs(P(v)));
}

void model_outputs(double *values, const double *state, double *work, double t) {
    double f[3];
    (void)t;
    law2d_forces(values, state, work, f);
    write_forces(values, f, 0);
    write_forces(values, f, 1);
    write_kinematics(values);
}

const char *model_step(double *values, double *state, double *work, double t, double h) {
    double means[3], ends[3];
    if (at_rest(values)) {
        model_initial_state(values, state);
        model_outputs(values, state, work, t + h);
        return NULL;
    }
    law2d_step(values, state, work, h, means, ends);
    write_forces(values, ends, 0);
    write_forces(values, means, 1);
    write_kinematics(values);
    return NULL;
}
