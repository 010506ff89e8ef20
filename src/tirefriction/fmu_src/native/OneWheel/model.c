/* One-wheel (quarter-car longitudinal) system with a Coulomb brake (tirefriction.models.wheel):
 *   m*dv/dt = F,   J*domega/dt = T_drive - T_brake*sgn(omega) - r*F
 * The brake holds a stopped wheel while |T_drive - r*F| <= T_brake.  For held inputs the motion
 * is piecewise linear, so the step is exact, locking and unlocking within the step included.
 * State: v [m/s], omega [rad/s]. */
#include "config.h"
#include "model.h"
#include "numerics.h"

#define P(name) values[VR_##name]

size_t model_state_size(const double *values) {
    (void)values;
    return 2;
}

size_t model_work_size(const double *values) {
    (void)values;
    return 0;
}

size_t model_state_used(const double *values, const double *state) {
    (void)values, (void)state;
    return 2;
}

void model_initial_state(const double *values, double *state) {
    state[0] = P(v0);
    state[1] = initial_wheel_speed(P(v0), P(slip0), P(r));
}

void model_outputs(double *values, const double *state, double *work, double t) {
    (void)work, (void)t;
    values[VR_v] = state[0];
    values[VR_omega] = state[1];
    values[VR_Fn] = P(m) * P(g);
}

const char *model_step(double *values, double *state, double *work, double t, double h) {
    const double v = state[0], v_end = v + P(F) * h / P(m);
    state[1] = wheel_rotation_step(state[1], P(F), P(T_drive), P(T_brake), h, P(J), P(r));
    /* at rest, or reaching v = 0 within the step, on a wheel locked at its end: held at v = 0 */
    state[0] = (state[1] == 0.0 && (v == 0.0 || (v > 0.0) != (v_end > 0.0))) ? 0.0 : v_end;
    model_outputs(values, state, work, t + h);
    return NULL;
}
