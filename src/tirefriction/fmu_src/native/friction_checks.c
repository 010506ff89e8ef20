/* The parameter constraints, input warnings and the contact at rest of a friction law, shared by
 * its friction FMU (friction.c) and its corner module (corner.c): the law's own (LAW_OWN_CHECKS) or
 * mu_s >= mu_c, the lifted wheel (Fn < 0: F = 0), and at rest (|v|, |omega| <= REST_SPEED,
 * tirefriction.models.kinematics.at_rest) the state released and F = 0. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "config.h"
#include "friction.h"
#include "model.h"
#include "numerics.h"

int model_cross_check(const double *values, char *message, size_t size) {
#if LAW_OWN_CHECKS
    return law_cross_check(values, message, size);
#elif defined(VR_mu_s)
    if (values[VR_mu_s] < values[VR_mu_c]) {
        char mu_s[32], mu_c[32];
        snprintf(message, size, CHECK_STRIBECK_ORDER, format_number(values[VR_mu_s], mu_s),
                 format_number(values[VR_mu_c], mu_c));
        return 1;
    }
    return 0;
#else
    (void)values, (void)message, (void)size;
    return 0;
#endif
}

int model_input_warning(const double *values, char *message, size_t size) {
    char Fn[32];
#if LAW_OWN_CHECKS
    if (law_input_warning(values, message, size)) return 1;
#endif
    if (!(values[VR_Fn] < 0.0)) return 0;
    snprintf(message, size, "Fn = %s < 0: wheel off the ground, F = 0", format_number(values[VR_Fn], Fn));
    return 1;
}

static int at_rest(const double *values) {
    return fabs(values[VR_v]) <= REST_SPEED && fabs(values[VR_omega]) <= REST_SPEED;
}

double contact_step(const double *values, double *state, double *work, double h, double *cost) {
    *cost += 1.0;
    if (!at_rest(values)) return law_step(values, state, work, h, cost);
    memset(state, 0, law_state_size(values) * sizeof(double));
    law_initial_state(values, state);
    return 0.0;
}

void contact_friction(const double *values, const double *state, double *work, double *z, double *mu) {
    law_friction(values, state, work, z, mu);
    if (at_rest(values)) *mu = 0.0;
}
