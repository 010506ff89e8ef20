/* The interface between the shared FMI 2.0 layer (fmi2_layer.c) and one model.
 *
 * Every variable value lives in one array, indexed by value reference (config.h, generated from
 * the declarations by tirefriction.fmi.native, names them VR_<name> and describes them in VARIABLES).  A model keeps
 * its state in `state` and may use `work` as scratch; their sizes depend only on the parameters.
 */
#ifndef TIREFRICTION_MODEL_H
#define TIREFRICTION_MODEL_H

#include <stddef.h>

#include "rounding.h"

typedef enum { CAUSALITY_PARAMETER, CAUSALITY_INPUT, CAUSALITY_OUTPUT } Causality;
typedef enum { TYPE_REAL, TYPE_INTEGER } VariableType;

typedef struct {
    const char *name;
    Causality causality;
    VariableType type;
    int tunable; /* parameters: may change after initialization */
    double start;
    double lowest, highest; /* the (inclusive) bounds; -DBL_MAX and DBL_MAX where there is none */
} Variable;

/* Sizes (in doubles) of the model state and scratch for these parameter values. */
size_t model_state_size(const double *values);
size_t model_work_size(const double *values);

/* The doubles of the state in use, a prefix of it: the layer backs up and saves only these.  Also
 * called on restored states (at least one double), where it must not trust their values. */
size_t model_state_used(const double *values, const double *state);

/* The state at the start of the simulation. */
void model_initial_state(const double *values, double *state);

/* Only where config.h sets MODEL_CROSS_CHECKS: a violated constraint between parameters (each
 * one already within its bounds) writes a message and returns 1, else 0. */
int model_cross_check(const double *values, char *message, size_t size);

/* Only where config.h sets MODEL_INPUT_WARNING: a degraded input regime (e.g. a lifted wheel)
 * writes a warning and returns 1, else 0. */
int model_input_warning(const double *values, char *message, size_t size);

/* Only where config.h sets MODEL_STATE_CHECK (else every state value must be finite): whether a
 * restored model state is one the model can have. */
int model_state_valid(const double *values, const double *state);

/* Every output at the current state and inputs, at time t [s] (step means as if h -> 0). */
void model_outputs(double *values, const double *state, double *work, double t);

/* Advance the state over a step h [s] from t with the inputs held; then write the outputs at
 * t + h and the step means of the step.  Returns NULL, or the reason the model cannot take the
 * step (a solver that cannot meet its tolerance): the layer then refuses it with the state and
 * the outputs unchanged. */
const char *model_step(double *values, double *state, double *work, double t, double h);

/* Whether x[0..n) are all finite (shared by the layer and the models). */
int all_finite(const double *x, size_t n);

/* Number formatting shared by the messages: the shortest text that reads back as x. */
const char *format_number(double x, char buffer[32]);

#endif
