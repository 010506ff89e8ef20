/* A normalized friction law, as each friction model's model.c provides it; friction.c turns it
 * into the model of a friction FMU (tirefriction.fmi.friction_laws.friction_model). */
#ifndef TIREFRICTION_FRICTION_H
#define TIREFRICTION_FRICTION_H

#include <stddef.h>

size_t law_state_size(const double *values);
size_t law_work_size(const double *values);
/* The doubles of the state in use (a prefix of it). */
size_t law_state_used(const double *values, const double *state);
/* The bristles at rest. */
void law_initial_state(const double *values, double *state);

/* Advance the state over h [s] with v, omega held; returns the mean of F/Fn over the step.  A law
 * whose cost varies adds its work to *cost (beyond the 1 of every step; the units of
 * tirefriction.models.numerics.StepWork). */
double law_step(const double *values, double *state, double *work, double h, double *cost);

/* The mean bristle deflection z [m] and F/Fn at a state with v, omega applied. */
void law_friction(const double *values, const double *state, double *work, double *z, double *mu);

/* law_step and law_friction, but at rest (|v|, |omega| <= REST_SPEED) the state is released to the
 * law's initial state and F = 0 (friction_checks.c); what the friction FMU and the corner module call.
 * contact_step adds the step's work to *cost: 1, and what law_step adds. */
double contact_step(const double *values, double *state, double *work, double h, double *cost);
void contact_friction(const double *values, const double *state, double *work, double *z, double *mu);

/* Only where config.h sets LAW_OWN_CHECKS (the law's own constraints instead of mu_s >= mu_c, and
 * its own warnings besides the lifted wheel): as model_cross_check and model_input_warning. */
int law_cross_check(const double *values, char *message, size_t size);
int law_input_warning(const double *values, char *message, size_t size);

/* Only where config.h sets LAW_STATE_CHECK: whether a restored law state is one the law can have. */
int law_state_valid(const double *values, const double *state);

#endif
