/* The model of a friction FMU around a normalized friction law (tirefriction.fmi.friction_laws.friction_model):
 * F = max(Fn, 0)*F/Fn, so a lifted wheel (Fn < 0) transmits no force, with a warning. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "config.h"
#include "friction.h"
#include "model.h"
#include "numerics.h"

size_t model_state_size(const double *values) { return law_state_size(values); }

size_t model_work_size(const double *values) { return law_work_size(values); }

size_t model_state_used(const double *values, const double *state) { return law_state_used(values, state); }

#if LAW_STATE_CHECK
int model_state_valid(const double *values, const double *state) { return law_state_valid(values, state); }
#endif

void model_initial_state(const double *values, double *state) {
    memset(state, 0, law_state_size(values) * sizeof(double));
    law_initial_state(values, state);
}

void model_outputs(double *values, const double *state, double *work, double t) {
    double load = fmax(values[VR_Fn], 0.0), z, mu;
    (void)t;
    contact_friction(values, state, work, &z, &mu);
    values[VR_F] = load * mu;
    values[VR_F_mean] = load * mu;
    values[VR_mu] = load > 0.0 ? mu : 0.0;
    values[VR_vr] = relative_velocity(values[VR_v], values[VR_omega], values[VR_r]);
    values[VR_slip] = slip_ratio(values[VR_v], values[VR_omega], values[VR_r]);
    values[VR_z] = z;
}

const char *model_step(double *values, double *state, double *work, double t, double h) {
    double cost = 0.0, mu_mean = contact_step(values, state, work, h, &cost); /* bounded in the corner modules */
    model_outputs(values, state, work, t + h);
    values[VR_F_mean] = fmax(values[VR_Fn], 0.0) * mu_mean;
    return NULL;
}
