/* The shared FMI 2.0 Co-Simulation layer of every native tirefriction FMU.
 *
 * It owns everything FMI: the call-sequence state machine, argument and value checks, logging
 * with categories, get/set/serialize of the FMU state.  The model (model.h) only computes.
 * config.h, generated from the declarations (tirefriction.fmi.native), declares the variables.
 *
 * Statuses: an illegal call or argument returns fmi2Error with a message and changes nothing;
 * invalid parameters make fmi2ExitInitializationMode return fmi2Error (still in initialization
 * mode: fix the value and call it again, or reset); a step with an input or tunable parameter
 * out of its bounds returns fmi2Discard with the state unchanged, and the instance is in the
 * stepFailed state of FMI 2.0 until fmi2SetFMUstate or fmi2Reset; a degraded input regime
 * (Fn < 0) returns fmi2Warning.  Errors are always logged; other messages when logging is on
 * and their category is enabled.
 */
#include <float.h>
#include <limits.h>
#include <stddef.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "config.h"
#include "model.h"

static const Variable VARIABLES[N_VARIABLES] = VARIABLE_TABLE;

typedef enum {
    PHASE_INSTANTIATED = 1 << 0,
    PHASE_INITIALIZATION = 1 << 1,
    PHASE_STEP_COMPLETE = 1 << 2,
    PHASE_TERMINATED = 1 << 3,
    PHASE_STEP_FAILED = 1 << 4, /* after fmi2Discard: only reads, state functions, terminate, reset */
} Phase;

#define INITIALIZED (PHASE_STEP_COMPLETE | PHASE_STEP_FAILED | PHASE_TERMINATED)
#define ANY_PHASE (PHASE_INSTANTIATED | PHASE_INITIALIZATION | INITIALIZED)

static const char *const LOG_CATEGORY_NAMES[N_LOG_CATEGORIES] = LOG_CATEGORY_TABLE;

/* Where an instance is: everything fmi2GetFMUstate saves besides the model state. */
typedef struct {
    Phase phase;
    double time, stop_time;
    int stop_time_defined, warning_active, parameters_changed;
    double values[N_VARIABLES];
} Progress;

/* A saved FMU state, in one flat block (also the serialized form). */
typedef struct {
    char token[sizeof(INSTANTIATION_TOKEN)];
    size_t size; /* bytes of this block */
    uint32_t checksum; /* CRC-32 of the block with this field 0: bytes changed on the way are refused */
    Progress run;
    size_t state_size;
    double state[]; /* the model state */
} Snapshot;

typedef struct {
    char *name;
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment environment;
    int logging_on;
    int categories[N_LOG_CATEGORIES];
    Progress run;
    double *state, *work;
    double *backup; /* the state before the step in progress, to take back a step with non-finite outputs */
    size_t state_size; /* doubles in state and backup (work is scratch: its size is only needed to allocate it) */
} Instance;

static void log_message(Instance *instance, fmi2Status status, const char *format, ...) {
    static const int by_status[] = {LOG_logAll,         LOG_logStatusWarning, LOG_logStatusDiscard,
                                    LOG_logStatusError, LOG_logStatusFatal,   LOG_logAll};
    int category = by_status[status];
    char message[1024];
    va_list arguments;
    int always = status == fmi2Error || status == fmi2Fatal;
    if (!instance->logger) return;
    if (!always && !(instance->logging_on && (instance->categories[category] || instance->categories[LOG_logAll])))
        return;
    va_start(arguments, format);
    vsnprintf(message, sizeof(message), format, arguments);
    va_end(arguments);
    instance->logger(instance->environment, instance->name, status, LOG_CATEGORY_NAMES[category], "%s", message);
}

static const char *phase_name(Phase phase) {
    switch (phase) {
        case PHASE_INSTANTIATED:
            return "instantiated";
        case PHASE_INITIALIZATION:
            return "in initialization mode";
        case PHASE_STEP_COMPLETE:
            return "initialized";
        case PHASE_STEP_FAILED:
            return "stopped by a refused step: restore a saved state or reset";
        default:
            return "terminated";
    }
}

/* fmi2Error with a message unless the instance is in one of the phases. */
static int illegal_call(Instance *instance, const char *function, int phases) {
    if (instance->run.phase & phases) return 0;
    log_message(instance, fmi2Error, "%s: illegal call sequence (the instance is %s)", function,
                phase_name(instance->run.phase));
    return 1;
}

#define BEGIN(function, phases)                                                                                        \
    Instance *instance = (Instance *)c;                                                                                \
    if (!instance) return fmi2Error;                                                                                   \
    if (illegal_call(instance, function, phases)) return fmi2Error

/* Whether a value is finite and within the bounds of its variable (false for NaN and infinities:
 * every bound is finite). */
static int within_bounds(const Variable *v, double value) { return value >= v->lowest && value <= v->highest; }

/* A message naming the variable and the bound its value breaks, or 0 when it is within them. */
static int bound_violation(int reference, double value, char *message, size_t size) {
    const Variable *v = &VARIABLES[reference];
    const char *bound;
    char text[32];
    if (within_bounds(v, value)) return 0;
    if (!isfinite(value))
        bound = "finite";
    else if (!(value >= v->lowest))
        bound = ">=";
    else
        bound = "<=";
    snprintf(message, size, "%s%s = %s must be %s", v->causality == CAUSALITY_INPUT ? "input " : "", v->name,
             format_number(value, text), bound);
    if (strcmp(bound, "finite"))
        snprintf(message + strlen(message), size - strlen(message), " %g", bound[0] == '<' ? v->highest : v->lowest);
    return 1;
}

static void output_start_values(Instance *instance) {
    for (int reference = N_INPUTS; reference < N_INPUTS + N_OUTPUTS; reference++)
        instance->run.values[reference] = VARIABLES[reference].start;
}

/* "the outputs F = nan, ... are not finite" for the outputs just computed. */
static void non_finite_outputs(Instance *instance, char *message, size_t size) {
    char text[32];
    snprintf(message, size, "the outputs");
    for (int reference = N_INPUTS; reference < N_INPUTS + N_OUTPUTS; reference++)
        if (!isfinite(instance->run.values[reference]))
            snprintf(message + strlen(message), size - strlen(message), " %s = %s", VARIABLES[reference].name,
                     format_number(instance->run.values[reference], text));
    snprintf(message + strlen(message), size - strlen(message),
             " are not finite (the parameters or the "
             "step size are beyond what the arithmetic of this model can represent)");
}

/* Append text to a "; "-separated list of messages. */
static void append_message(char *message, size_t size, const char *text) {
    size_t used = strlen(message);
    snprintf(message + used, size - used, "%s%s", used ? "; " : "", text);
}

/* The messages of every value out of its bounds among the first `end` variables, then of the
 * constraints between parameters (when they are checked); 1 if there is any. */
static int describe_problems(Instance *instance, int end, int cross_checks, char *message, size_t size) {
    char problem[256];
    message[0] = '\0';
    for (int reference = 0; reference < end; reference++) {
        if (VARIABLES[reference].causality == CAUSALITY_OUTPUT) continue;
        if (bound_violation(reference, instance->run.values[reference], problem, sizeof(problem)))
            append_message(message, size, problem);
    }
#if MODEL_CROSS_CHECKS
    if (!message[0] && cross_checks && model_cross_check(instance->run.values, problem, sizeof(problem)))
        append_message(message, size, problem);
#else
    (void)cross_checks;
#endif
    return message[0] != '\0';
}

/* Every input and parameter (parameters only when they changed) against its bounds, then the
 * constraints between parameters: 1 with the messages, or 0 when all hold. */
static int value_problems(Instance *instance, int parameters_too, char *message, size_t size) {
    const int end = parameters_too ? N_VARIABLES : N_INPUTS;
    int all_within = 1;
    for (int reference = 0; reference < end; reference++) /* the fast path of every step */
        all_within &= VARIABLES[reference].causality == CAUSALITY_OUTPUT ||
                      within_bounds(&VARIABLES[reference], instance->run.values[reference]);
    if (all_within && !(parameters_too && MODEL_CROSS_CHECKS)) return 0;
    return describe_problems(instance, end, parameters_too, message, size);
}

static void free_model_data(Instance *instance) {
    free(instance->state);
    free(instance->work);
    free(instance->backup);
    instance->state = instance->work = instance->backup = NULL;
    instance->state_size = 0;
}

/* Model state and scratch sized for these parameter values; 0 when out of memory. */
static int allocate_model_data(Instance *instance, const double *values) {
    size_t state_size = model_state_size(values), work_size = model_work_size(values);
    free_model_data(instance);
    instance->state = calloc(state_size ? state_size : 1, sizeof(double));
    instance->work = calloc(work_size ? work_size : 1, sizeof(double));
    instance->backup = calloc(state_size ? state_size : 1, sizeof(double));
    if (!instance->state || !instance->work || !instance->backup) {
        free_model_data(instance);
        return 0;
    }
    instance->state_size = state_size;
    return 1;
}

static void reset_instance(Instance *instance) {
    free_model_data(instance);
    memset(&instance->run, 0, sizeof(instance->run));
    instance->run.phase = PHASE_INSTANTIATED;
    instance->run.parameters_changed = 1;
    for (int reference = 0; reference < N_VARIABLES; reference++)
        instance->run.values[reference] = VARIABLES[reference].start;
}

/* Log the input warning when it first appears; fmi2Warning while it holds. */
static fmi2Status input_warning(Instance *instance) {
#if MODEL_INPUT_WARNING
    char message[256];
    int active = model_input_warning(instance->run.values, message, sizeof(message));
    if (active && !instance->run.warning_active) log_message(instance, fmi2Warning, "%s", message);
    instance->run.warning_active = active;
    return active ? fmi2Warning : fmi2OK;
#else
    (void)instance;
    return fmi2OK;
#endif
}

/* ---------------------------------------------------------------- inquiry, logging, life cycle */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    BEGIN("fmi2SetDebugLogging", ANY_PHASE);
    if (nCategories > 0 && !categories) {
        log_message(instance, fmi2Error, "fmi2SetDebugLogging: categories is NULL");
        return fmi2Error;
    }
    for (size_t i = 0; i < nCategories; i++) {
        int known = 0;
        for (int k = 0; k < N_LOG_CATEGORIES; k++)
            known |= categories[i] && !strcmp(categories[i], LOG_CATEGORY_NAMES[k]);
        if (!known) {
            log_message(instance, fmi2Error, "fmi2SetDebugLogging: unknown log category '%s'",
                        categories[i] ? categories[i] : "(null)");
            return fmi2Error;
        }
    }
    /* on: the given categories only (all when none is given); off: none */
    instance->logging_on = loggingOn != fmi2False;
    for (int k = 0; k < N_LOG_CATEGORIES; k++) {
        instance->categories[k] = instance->logging_on && nCategories == 0;
        for (size_t i = 0; i < nCategories; i++)
            if (!strcmp(categories[i], LOG_CATEGORY_NAMES[k])) instance->categories[k] = instance->logging_on;
    }
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *instance;
    fmi2CallbackLogger logger = functions ? functions->logger : NULL;
    fmi2ComponentEnvironment environment = functions ? functions->componentEnvironment : NULL;
    const char *problem = NULL;
    (void)fmuResourceLocation, (void)visible;
    if (!instanceName || !instanceName[0])
        problem = "instanceName is missing";
    else if (fmuType != fmi2CoSimulation)
        problem = "this FMU supports Co-Simulation only";
    else if (!fmuGUID || strcmp(fmuGUID, INSTANTIATION_TOKEN))
        problem = "fmuGUID does not match the GUID of this FMU's modelDescription.xml";
    if (problem) {
        if (logger)
            logger(environment, instanceName ? instanceName : "?", fmi2Error, "logStatusError", "fmi2Instantiate: %s",
                   problem);
        return NULL;
    }
    instance = calloc(1, sizeof(Instance));
    if (!instance || !(instance->name = malloc(strlen(instanceName) + 1))) {
        free(instance);
        if (logger) logger(environment, instanceName, fmi2Error, "logStatusError", "fmi2Instantiate: out of memory");
        return NULL;
    }
    strcpy(instance->name, instanceName);
    instance->logger = logger;
    instance->environment = environment;
    instance->logging_on = loggingOn != fmi2False;
    for (int k = 0; k < N_LOG_CATEGORIES; k++) instance->categories[k] = instance->logging_on;
    reset_instance(instance);
    return instance;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *instance = (Instance *)c;
    if (!instance) return;
    free_model_data(instance);
    free(instance->name);
    free(instance);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    BEGIN("fmi2SetupExperiment", PHASE_INSTANTIATED);
    (void)toleranceDefined, (void)tolerance; /* every step is exact: there is no tolerance */
    if (!isfinite(startTime) || (stopTimeDefined && !(stopTime >= startTime && isfinite(stopTime)))) {
        char start[32], stop[32];
        log_message(instance, fmi2Error,
                    "fmi2SetupExperiment: startTime = %s must be finite and "
                    "stopTime = %s finite and >= startTime",
                    format_number(startTime, start), format_number(stopTime, stop));
        return fmi2Error;
    }
    instance->run.time = startTime;
    instance->run.stop_time = stopTime;
    instance->run.stop_time_defined = stopTimeDefined != fmi2False;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    BEGIN("fmi2EnterInitializationMode", PHASE_INSTANTIATED);
    instance->run.phase = PHASE_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    char message[1024];
    BEGIN("fmi2ExitInitializationMode", PHASE_INITIALIZATION);
    if (value_problems(instance, 1, message, sizeof(message))) {
        log_message(instance, fmi2Error, "initialization failed: %s", message);
        return fmi2Error;
    }
    if (!allocate_model_data(instance, instance->run.values)) {
        log_message(instance, fmi2Error, "initialization failed: out of memory");
        return fmi2Error;
    }
    model_initial_state(instance->run.values, instance->state);
    model_outputs(instance->run.values, instance->state, instance->work, instance->run.time);
    if (!all_finite(&instance->run.values[N_INPUTS], N_OUTPUTS)) {
        non_finite_outputs(instance, message, sizeof(message));
        free_model_data(instance);
        output_start_values(instance);
        log_message(instance, fmi2Error, "initialization failed: %s", message);
        return fmi2Error;
    }
    instance->run.parameters_changed = 0;
    instance->run.phase = PHASE_STEP_COMPLETE;
    return input_warning(instance);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    BEGIN("fmi2Terminate", PHASE_STEP_COMPLETE | PHASE_STEP_FAILED);
    instance->run.phase = PHASE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    BEGIN("fmi2Reset", ANY_PHASE);
    reset_instance(instance);
    return fmi2OK;
}

/* ---------------------------------------------------------------- values */

/* fmi2Error unless every value reference is one of this FMU's variables of the given type. */
static inline int bad_references(Instance *instance, const char *function, const fmi2ValueReference vr[], size_t nvr,
                                 const void *values, VariableType type) {
    if (nvr > 0 && (!vr || !values)) {
        log_message(instance, fmi2Error, "%s: NULL array with nvr = %zu", function, nvr);
        return 1;
    }
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] >= N_VARIABLES || VARIABLES[vr[i]].type != type) {
            log_message(instance, fmi2Error, "%s: value reference %u is not a variable of this type", function, vr[i]);
            return 1;
        }
    }
    return 0;
}

static fmi2Status get_values(fmi2Component c, const char *function, const fmi2ValueReference vr[], size_t nvr,
                             void *out, VariableType type) {
    char unused[1024];
    BEGIN(function, PHASE_INITIALIZATION | INITIALIZED);
    if (bad_references(instance, function, vr, nvr, out, type)) return fmi2Error;
    /* initialization mode: the outputs at the initial state of the values set so far (start
     * values of the outputs while some value is out of its bounds, or where they are not finite) */
    if (instance->run.phase == PHASE_INITIALIZATION) {
        if (!value_problems(instance, 1, unused, sizeof(unused)) &&
            allocate_model_data(instance, instance->run.values)) {
            model_initial_state(instance->run.values, instance->state);
            model_outputs(instance->run.values, instance->state, instance->work, instance->run.time);
            if (!all_finite(&instance->run.values[N_INPUTS], N_OUTPUTS)) output_start_values(instance);
        } else {
            output_start_values(instance);
        }
    }
    for (size_t i = 0; i < nvr; i++) {
        if (type == TYPE_REAL)
            ((fmi2Real *)out)[i] = instance->run.values[vr[i]];
        else
            ((fmi2Integer *)out)[i] = (fmi2Integer)instance->run.values[vr[i]];
    }
    return fmi2OK;
}

/* Whether a variable may be set now: inputs and parameters before initialization ends, then
 * inputs and tunable parameters.  Bounds are checked when they are used (initialization end,
 * the next step), so that the host can set related values in any order. */
static int cannot_set(Instance *instance, const char *function, fmi2ValueReference reference, double value) {
    const Variable *v = &VARIABLES[reference];
    if (v->causality == CAUSALITY_OUTPUT) {
        log_message(instance, fmi2Error, "%s: %s is an output and cannot be set", function, v->name);
        return 1;
    }
    if (v->causality == CAUSALITY_PARAMETER && !v->tunable && (instance->run.phase & INITIALIZED) &&
        value != instance->run.values[reference]) {
        char text[32], now[32];
        log_message(instance, fmi2Error, "%s: %s = %s is fixed: it cannot change after initialization (is %s)",
                    function, v->name, format_number(value, text), format_number(instance->run.values[reference], now));
        return 1;
    }
    return 0;
}

static fmi2Status set_values(fmi2Component c, const char *function, const fmi2ValueReference vr[], size_t nvr,
                             const void *in, VariableType type) {
    int parameters = 0;
    BEGIN(function, PHASE_INSTANTIATED | PHASE_INITIALIZATION | PHASE_STEP_COMPLETE);
    if (bad_references(instance, function, vr, nvr, in, type)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) { /* every value first: all of them are set, or none */
        if (VARIABLES[vr[i]].causality == CAUSALITY_INPUT) continue;
        if (cannot_set(instance, function, vr[i],
                       type == TYPE_REAL ? ((const fmi2Real *)in)[i] : ((const fmi2Integer *)in)[i]))
            return fmi2Error;
        parameters = 1;
    }
    if (type == TYPE_REAL)
        for (size_t i = 0; i < nvr; i++) instance->run.values[vr[i]] = ((const fmi2Real *)in)[i];
    else
        for (size_t i = 0; i < nvr; i++) instance->run.values[vr[i]] = ((const fmi2Integer *)in)[i];
    instance->run.parameters_changed |= parameters;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    return get_values(c, "fmi2GetReal", vr, nvr, value, TYPE_REAL);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    return get_values(c, "fmi2GetInteger", vr, nvr, value, TYPE_INTEGER);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    return set_values(c, "fmi2SetReal", vr, nvr, value, TYPE_REAL);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    return set_values(c, "fmi2SetInteger", vr, nvr, value, TYPE_INTEGER);
}

/* No Boolean or String variables: only empty requests are legal. */
static fmi2Status no_variables(fmi2Component c, const char *function, size_t nvr, int phases) {
    BEGIN(function, phases);
    if (nvr == 0) return fmi2OK;
    log_message(instance, fmi2Error, "%s: this FMU has no variables of this type", function);
    return fmi2Error;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    (void)vr, (void)value;
    return no_variables(c, "fmi2GetBoolean", nvr, PHASE_INITIALIZATION | INITIALIZED);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    (void)vr, (void)value;
    return no_variables(c, "fmi2GetString", nvr, PHASE_INITIALIZATION | INITIALIZED);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    (void)vr, (void)value;
    return no_variables(c, "fmi2SetBoolean", nvr, PHASE_INSTANTIATED | PHASE_INITIALIZATION | PHASE_STEP_COMPLETE);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    (void)vr, (void)value;
    return no_variables(c, "fmi2SetString", nvr, PHASE_INSTANTIATED | PHASE_INITIALIZATION | PHASE_STEP_COMPLETE);
}

/* ---------------------------------------------------------------- FMU state */

static size_t snapshot_bytes(size_t state_size) { return sizeof(Snapshot) + state_size * sizeof(double); }

/* CRC-32 (IEEE 802.3, reflected, as zlib's crc32) of a block whose checksum field counts as 0:
 * it detects every change of up to 32 consecutive bits, so every single corrupted byte.  Four bits
 * at a time from a constant table: no state, safe in any thread. */
static uint32_t snapshot_checksum(const Snapshot *snapshot, size_t bytes) {
    static const uint32_t table[16] = {0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u,
                                       0x4DB26158u, 0x5005713Cu, 0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu,
                                       0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu};
    const unsigned char *data = (const unsigned char *)snapshot;
    const size_t field = offsetof(Snapshot, checksum);
    uint32_t crc = 0xFFFFFFFFu;
    for (size_t i = 0; i < bytes; i++) {
        crc ^= i >= field && i < field + sizeof(uint32_t) ? 0u : data[i];
        crc = (crc >> 4) ^ table[crc & 15u];
        crc = (crc >> 4) ^ table[crc & 15u];
    }
    return crc ^ 0xFFFFFFFFu;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Snapshot *snapshot;
    size_t state_size;
    BEGIN("fmi2GetFMUstate", ANY_PHASE);
    if (!FMUstate) {
        log_message(instance, fmi2Error, "fmi2GetFMUstate: FMUstate is NULL");
        return fmi2Error;
    }
    /* before initialization ends the model state is only scratch of the initialization-mode
     * outputs; after it, the part in use */
    state_size = (instance->run.phase & INITIALIZED) ? model_state_used(instance->run.values, instance->state) : 0;
    snapshot = realloc(*FMUstate, snapshot_bytes(state_size)); /* reuses a given state */
    if (!snapshot) {
        log_message(instance, fmi2Error, "fmi2GetFMUstate: out of memory");
        return fmi2Error;
    }
    memset(snapshot, 0, snapshot_bytes(state_size)); /* no stale bytes in the padding */
    memcpy(snapshot->token, INSTANTIATION_TOKEN, sizeof(INSTANTIATION_TOKEN));
    snapshot->size = snapshot_bytes(state_size);
    snapshot->run = instance->run;
    snapshot->state_size = state_size;
    if (state_size) memcpy(snapshot->state, instance->state, state_size * sizeof(double));
    snapshot->checksum = snapshot_checksum(snapshot, snapshot->size);
    *FMUstate = snapshot;
    return fmi2OK;
}

/* NULL if the block is a state of this FMU: its token, consistent sizes, a phase, a finite time
 * (and stop time), its fixed parameters (which size the model state) within their bounds, a
 * model state of the size they give, finite outputs and a finite model state; else what is
 * wrong.  Inputs and tunable parameters are checked at the next step, as when a host sets them. */
static const char *snapshot_problem(const Snapshot *snapshot, size_t bytes) {
    if (bytes < sizeof(Snapshot) || memcmp(snapshot->token, INSTANTIATION_TOKEN, sizeof(INSTANTIATION_TOKEN)) ||
        snapshot->size != bytes || snapshot->state_size > (bytes - sizeof(Snapshot)) / sizeof(double) ||
        snapshot_bytes(snapshot->state_size) != bytes)
        return "not a state of this FMU (another FMU, version or platform)";
    if (snapshot->checksum != snapshot_checksum(snapshot, bytes)) return "its bytes were changed (checksum)";
    switch (snapshot->run.phase) {
        case PHASE_INSTANTIATED:
        case PHASE_INITIALIZATION:
        case PHASE_STEP_COMPLETE:
        case PHASE_STEP_FAILED:
        case PHASE_TERMINATED:
            break;
        default:
            return "not a state of this FMU (no such phase)";
    }
    if (!isfinite(snapshot->run.time) || (snapshot->run.stop_time_defined && !isfinite(snapshot->run.stop_time)))
        return "its time or stop time is not finite";
    if (!all_finite(&snapshot->run.values[N_INPUTS], N_OUTPUTS)) return "an output is not finite";
    for (int reference = 0; reference < N_VARIABLES; reference++) {
        double value = snapshot->run.values[reference];
        if (VARIABLES[reference].type == TYPE_INTEGER &&
            !(value == floor(value) && value >= INT_MIN && value <= INT_MAX))
            return "an Integer variable is not a 32-bit integer";
    }
    if (!(snapshot->run.phase & INITIALIZED))
        return snapshot->state_size == 0 ? NULL : "not a state of this FMU (a model state before initialization)";
    for (int reference = 0; reference < N_VARIABLES; reference++)
        if (VARIABLES[reference].causality == CAUSALITY_PARAMETER && !VARIABLES[reference].tunable &&
            !within_bounds(&VARIABLES[reference], snapshot->run.values[reference]))
            return "a fixed parameter is out of its bounds";
    if (snapshot->state_size > model_state_size(snapshot->run.values) ||
        (snapshot->state_size ? model_state_used(snapshot->run.values, snapshot->state)
                              : model_state_size(snapshot->run.values)) != snapshot->state_size)
        return "not a state of this FMU (model state of another size)";
#if MODEL_STATE_CHECK
    return model_state_valid(snapshot->run.values, snapshot->state) ? NULL
                                                                    : "its model state is not one of this "
                                                                      "model (not finite or out of range)";
#else
    return all_finite(snapshot->state, snapshot->state_size) ? NULL : "its model state is not finite";
#endif
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    const Snapshot *snapshot = (const Snapshot *)FMUstate;
    const char *problem;
    BEGIN("fmi2SetFMUstate", ANY_PHASE);
    if (!snapshot) {
        log_message(instance, fmi2Error, "fmi2SetFMUstate: FMUstate is NULL");
        return fmi2Error;
    }
    if ((problem = snapshot_problem(snapshot, snapshot->size))) {
        log_message(instance, fmi2Error, "fmi2SetFMUstate: %s; nothing changed", problem);
        return fmi2Error;
    }
    if (snapshot->run.phase & INITIALIZED) {
        if (!allocate_model_data(instance, snapshot->run.values)) {
            reset_instance(instance);
            log_message(instance, fmi2Error, "fmi2SetFMUstate: out of memory; the instance was reset");
            return fmi2Error;
        }
        if (snapshot->state_size) memcpy(instance->state, snapshot->state, snapshot->state_size * sizeof(double));
    } else {
        free_model_data(instance);
    }
    instance->run = snapshot->run;
    instance->run.parameters_changed = 1; /* checked again at the next step: bytes may come from a file */
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    BEGIN("fmi2FreeFMUstate", ANY_PHASE);
    if (FMUstate) {
        free(*FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    BEGIN("fmi2SerializedFMUstateSize", ANY_PHASE);
    if (!FMUstate || !size) {
        log_message(instance, fmi2Error, "fmi2SerializedFMUstateSize: NULL argument");
        return fmi2Error;
    }
    *size = ((const Snapshot *)FMUstate)->size;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    BEGIN("fmi2SerializeFMUstate", ANY_PHASE);
    if (!FMUstate || !serializedState || size < ((const Snapshot *)FMUstate)->size) {
        log_message(instance, fmi2Error, "fmi2SerializeFMUstate: NULL argument or buffer too small");
        return fmi2Error;
    }
    memcpy(serializedState, FMUstate, ((const Snapshot *)FMUstate)->size);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    Snapshot *snapshot;
    const char *problem;
    BEGIN("fmi2DeSerializeFMUstate", ANY_PHASE);
    if (!serializedState || !FMUstate || size < sizeof(Snapshot)) {
        log_message(instance, fmi2Error,
                    "fmi2DeSerializeFMUstate: NULL argument, or not a state of this FMU (too few bytes)");
        return fmi2Error;
    }
    snapshot = malloc(size);
    if (!snapshot) {
        log_message(instance, fmi2Error, "fmi2DeSerializeFMUstate: out of memory");
        return fmi2Error;
    }
    memcpy(snapshot, serializedState, size); /* copied first: serializedState may be unaligned */
    if ((problem = snapshot_problem(snapshot, size))) {
        free(snapshot);
        log_message(instance, fmi2Error, "fmi2DeSerializeFMUstate: %s", problem);
        return fmi2Error;
    }
    free(*FMUstate);
    *FMUstate = snapshot;
    return fmi2OK;
}

/* ---------------------------------------------------------------- stepping */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    double t = currentCommunicationPoint, h = communicationStepSize, time_scale, stop, outputs[N_OUTPUTS];
    char message[1024], text[2][32];
    const char *refusal;
    size_t used;
    BEGIN("fmi2DoStep", PHASE_STEP_COMPLETE);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!(h > 0.0 && isfinite(h))) {
        log_message(instance, fmi2Error, "fmi2DoStep: communication step size %s must be > 0 and finite",
                    format_number(h, text[0]));
        return fmi2Error;
    }
    time_scale = fabs(instance->run.time) > 1.0 ? fabs(instance->run.time) : 1.0;
    if (!(fabs(t - instance->run.time) <= 64 * DBL_EPSILON * time_scale)) { /* a few rounding errors */
        log_message(instance, fmi2Error,
                    "fmi2DoStep: currentCommunicationPoint = %s is not the time of "
                    "the FMU, %s",
                    format_number(t, text[0]), format_number(instance->run.time, text[1]));
        return fmi2Error;
    }
    if (!isfinite(t + h)) {
        log_message(instance, fmi2Error, "fmi2DoStep: the step would end at t + h = %s, not a finite time",
                    format_number(t + h, text[0]));
        return fmi2Error;
    }
    /* a few rounding errors of a host's running time past the stop time are accepted, for any sign */
    stop = instance->run.stop_time;
    if (instance->run.stop_time_defined && t + h > stop + STOP_TIME_TOLERANCE * (fabs(stop) > 1.0 ? fabs(stop) : 1.0)) {
        log_message(instance, fmi2Error,
                    "fmi2DoStep: t = %s would pass the stop time %s given to "
                    "fmi2SetupExperiment",
                    format_number(t + h, text[0]), format_number(stop, text[1]));
        return fmi2Error;
    }
    if (value_problems(instance, instance->run.parameters_changed, message, sizeof(message))) {
        log_message(instance, fmi2Discard, "step refused at t = %s, state unchanged: %s", format_number(t, text[0]),
                    message);
        instance->run.phase = PHASE_STEP_FAILED;
        return fmi2Discard;
    }
    instance->run.parameters_changed = 0;
    memcpy(outputs, &instance->run.values[N_INPUTS], sizeof(outputs));
    used = model_state_used(instance->run.values, instance->state);
    memcpy(instance->backup, instance->state, used * sizeof(double));
    refusal = model_step(instance->run.values, instance->state, instance->work, t, h);
    if (refusal || !all_finite(&instance->run.values[N_INPUTS], N_OUTPUTS)) { /* the last line of defence */
        if (refusal)
            snprintf(message, sizeof(message), "%s", refusal);
        else
            non_finite_outputs(instance, message, sizeof(message));
        memcpy(&instance->run.values[N_INPUTS], outputs, sizeof(outputs));
        memcpy(instance->state, instance->backup, used * sizeof(double));
        log_message(instance, fmi2Discard, "step refused at t = %s with h = %s, state unchanged: %s",
                    format_number(t, text[0]), format_number(h, text[1]), message);
        instance->run.phase = PHASE_STEP_FAILED;
        return fmi2Discard;
    }
    instance->run.time = t + h;
    return input_warning(instance);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    BEGIN("fmi2CancelStep", PHASE_STEP_COMPLETE);
    log_message(instance, fmi2Error, "fmi2CancelStep: fmi2DoStep never returns fmi2Pending");
    return fmi2Error;
}

/* Status inquiry: only fmi2LastSuccessfulTime is defined (steps never run asynchronously). */
static fmi2Status no_status(fmi2Component c, const char *function) {
    BEGIN(function, INITIALIZED);
    log_message(instance, fmi2Discard, "%s: no such status (steps are never asynchronous)", function);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s, (void)value;
    return no_status(c, "fmi2GetStatus");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    Instance *instance = (Instance *)c;
    if (instance && s == fmi2LastSuccessfulTime && value && (instance->run.phase & INITIALIZED)) {
        *value = instance->run.time;
        return fmi2OK;
    }
    return no_status(c, "fmi2GetRealStatus");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s, (void)value;
    return no_status(c, "fmi2GetIntegerStatus");
}

/* fmi2Terminated: true after a refused step (stepFailed), so a master that asks (fmpy does)
 * stops at fmi2LastSuccessfulTime. */
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    Instance *instance = (Instance *)c;
    if (instance && s == fmi2Terminated && value && (instance->run.phase & INITIALIZED)) {
        *value = instance->run.phase == PHASE_STEP_FAILED ? fmi2True : fmi2False;
        return fmi2OK;
    }
    return no_status(c, "fmi2GetBooleanStatus");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s, (void)value;
    return no_status(c, "fmi2GetStringStatus");
}

/* ---------------------------------------------------------------- capabilities not provided */

static fmi2Status unsupported(fmi2Component c, const char *function) {
    BEGIN(function, ANY_PHASE);
    log_message(instance, fmi2Error, "%s: not supported by this FMU (see its modelDescription.xml)", function);
    return fmi2Error;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr, (void)nvr, (void)order, (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr, (void)nvr, (void)order, (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}
