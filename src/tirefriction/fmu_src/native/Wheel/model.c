/* Rotation of one wheel with a Coulomb brake (tirefriction.models.wheel.wheel_step):
 *   J*domega/dt = T_drive - T_brake*sgn(omega) - r*F
 * exact for held inputs, locking and releasing within the step included.  State: omega [rad/s]. */
#include "config.h"
#include "model.h"
#include "numerics.h"

#define P(name) values[VR_##name]

size_t model_state_size(const double *values) {
    (void)values;
    return 1;
}

size_t model_work_size(const double *values) {
    (void)values;
    return 0;
}

size_t model_state_used(const double *values, const double *state) {
    (void)values, (void)state;
    return 1;
}

void model_initial_state(const double *values, double *state) { state[0] = initial_wheel_speed(P(v0), P(slip0), P(r)); }

void model_outputs(double *values, const double *state, double *work, double t) {
    (void)work, (void)t;
    values[VR_omega] = state[0];
}

const char *model_step(double *values, double *state, double *work, double t, double h) {
    state[0] = wheel_rotation_step(state[0], P(F), P(T_drive), P(T_brake), h, P(J), P(r));
    model_outputs(values, state, work, t + h);
    return NULL;
}
