/* A normalized combined-slip law, as each combined-slip model's model.c provides it; combined_slip.c
 * turns it into the model of a combined-slip FMU (tirefriction.fmi.friction_laws_2d.combined_slip_model):
 * Fx, Fy = max(Fn, 0) times Fx/Fn, Fy/Fn and Mz = max(Fn, 0)*Mz/Fn, so a lifted wheel (Fn < 0)
 * transmits nothing, with a warning; at rest (|v|, |v_y|, |omega| <= REST_SPEED) the state is released
 * and the forces are 0. */
#ifndef TIREFRICTION_COMBINED_SLIP_H
#define TIREFRICTION_COMBINED_SLIP_H

#include <stddef.h>

/* vr = (r*omega - v, -v_y) [m/s], |vr| and the bristle decay rates C_x, C_y [1/s] of the coupled
 * Stribeck function (tirefriction.models.lumped2d.decay_rates) */
typedef struct {
    double vr_x, vr_y, speed, C_x, C_y;
} DecayRates;
DecayRates decay_rates(const double *values);

size_t law2d_state_size(const double *values);
size_t law2d_work_size(const double *values);
/* The doubles of the state in use (a prefix of it). */
size_t law2d_state_used(const double *values, const double *state);
/* The bristles at rest. */
void law2d_initial_state(const double *values, double *state);
/* Whether a restored state is one the law can have. */
int law2d_state_valid(const double *values, const double *state);
/* Advance the state over h [s] with the inputs held: the step means of (Fx/Fn, Fy/Fn, Mz/Fn) in
 * means, those at the end of the step in ends. */
void law2d_step(const double *values, double *state, double *work, double h, double means[3], double ends[3]);
/* (Fx/Fn, Fy/Fn, Mz/Fn) at a state with the inputs applied. */
void law2d_forces(const double *values, const double *state, double *work, double forces[3]);

#endif
