/* Brake torque ramp (tirefriction.models.wheel.brake_ramp): 0 before t_start, linear to T_max at
 * t_start + t_ramp, then held.  No state. */
#include "config.h"
#include "model.h"

#define P(name) values[VR_##name]

size_t model_state_size(const double *values) {
    (void)values;
    return 0;
}

size_t model_work_size(const double *values) {
    (void)values;
    return 0;
}

size_t model_state_used(const double *values, const double *state) {
    (void)values, (void)state;
    return 0;
}

void model_initial_state(const double *values, double *state) { (void)values, (void)state; }

void model_outputs(double *values, const double *state, double *work, double t) {
    (void)state, (void)work;
    if (t <= P(t_start))
        values[VR_T_brake] = 0.0;
    else if (t >= P(t_start) + P(t_ramp))
        values[VR_T_brake] = P(T_max);
    else
        values[VR_T_brake] = P(T_max) * (t - P(t_start)) / P(t_ramp);
}

const char *model_step(double *values, double *state, double *work, double t, double h) {
    model_outputs(values, state, work, t + h);
    return NULL;
}
