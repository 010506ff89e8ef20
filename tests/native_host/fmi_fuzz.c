/* A seeded fuzzer of random FMI 2.0 call sequences against one native FMU, built together with the
 * FMU's own sources, normally with ASan and UBSan.  It includes the FMI layer (fmi2_layer.c) so
 * that it can also look at what FMI does not show: the model state of an instance.
 *
 *   fmi_fuzz SEED SEQUENCES            run SEQUENCES sequences; exit 1 on the first broken invariant
 *   fmi_fuzz SEED SEQUENCES K          print sequence K (the same one the run made) and run it alone
 *
 * A sequence is up to 40 calls of the Co-Simulation functions with valid and invalid arguments:
 * values inside and outside the declared bounds, extreme and non-finite ones, steps from 5e-324
 * to 1.8e308 s and of every sign, times that are not the FMU's, state save/restore/serialize,
 * serialized bytes with a byte or a double corrupted, reset, terminate.  After every call:
 *   - the status is OK, Warning, Discard or Error (the native FMUs never return Fatal or Pending);
 *   - an output read with fmi2OK is finite, and so is the FMU's time (fmi2LastSuccessfulTime);
 *   - a step that ends at or before the stop time is never refused for passing it, and one that
 *     ends past it is never taken;
 *   - a refused step (Discard or Error) leaves every value, the time and the model state as they
 *     were, bit for bit;
 *   - outputs are refused as not finite only after a step longer than 1000 s (inside the bounds,
 *     the models' own arithmetic stays finite);
 *   - a serialized state restores, and one whose bytes were changed does not;
 *   - what each FMU documents of an accepted step (documented_invariants): the bristle bound of
 *     Dahl and the LuGre models (the output z within the largest mu_s/(theta*sigma0), Dahl
 *     mu_c/sigma0, of the parameter values of the run's initialization and accepted steps: every
 *     held step keeps each bristle between its deflection and the steady one); no force from a
 *     lifted tire (Fn < 0: F = F_mean = mu = 0) and none from a contact at rest (|v|, |omega| <=
 *     REST_SPEED: F = 0); a stopped wheel held by a brake that can hold it (Wheel, OneWheel); a
 *     car at rest on locked wheels stays at rest (Vehicle); the brake ramp within [0, T_max]
 *     (BrakeTorque); the ABS's brake torques within [0, the larger of the torque before and the
 *     demand], its phases 0, 1 or 2;
 *   - a "replay" call checks rollback and migration: after fmi2GetFMUstate and a few steps,
 *     fmi2SetFMUstate and the same steps give the same outputs bit for bit, and so does a second
 *     instance restored from the serialized state.
 * A broken invariant is reported with the sequence, minimized (calls removed while it still
 * breaks), one call per line: a regression test to keep.
 */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_layer.c" /* the FMI layer itself: Instance, Snapshot and VARIABLES */
#include "numerics.h" /* REST_SPEED */

enum { SETUP, ENTER, EXIT, SET, GET, STEP, SAVE, RESTORE, SERIALIZE, CORRUPT, RESET, TERMINATE, REPLAY, OTHER, KINDS };
static const char *const KIND_NAMES[KINDS] = {"setup", "enter",     "exit",    "set",       "get",
                                              "step",  "save",      "restore", "serialize", "corrupt",
                                              "reset", "terminate", "replay",  "other"};
#define MAX_CALLS 40
#define SLOTS 3

typedef struct {
    int kind, reference, slot, flag; /* flag: stop time defined; corrupt: which bytes */
    double a, b; /* setup: start, stop; set: value; step: time offset, h */
} Call;

typedef struct {
    Call calls[MAX_CALLS];
    int n;
} Sequence;

/* ---------------------------------------------------------------- random numbers (splitmix64) */

static uint64_t random_state;
static uint64_t next_random(void) {
    uint64_t z = (random_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
static int below(int n) { return (int)(next_random() % (uint64_t)n); }
static double uniform(void) { return (next_random() >> 11) * 0x1.0p-53; }

static const double EXTREMES[] = {0.0,   -0.0,    5e-324,   -5e-324,  DBL_MIN,   1e-300, 1e-162,
                                  1e300, DBL_MAX, -DBL_MAX, INFINITY, -INFINITY, NAN,    1.0,
                                  -1.0,  1e7,     -1e7,     1e4,      -1e4};
#define N_EXTREMES (sizeof(EXTREMES) / sizeof(EXTREMES[0]))

/* A value for a variable: mostly inside its bounds, sometimes at or beyond them, or extreme. */
static double value_for(const Variable *v) {
    double low = v->lowest > -1e9 ? v->lowest : -1e9, high = v->highest < 1e9 ? v->highest : 1e9;
    switch (below(8)) {
        case 0:
            return EXTREMES[below(N_EXTREMES)];
        case 1:
            return below(2) ? v->lowest : v->highest;
        case 2:
            return nextafter(below(2) ? v->lowest : v->highest, below(2) ? INFINITY : -INFINITY);
        case 3:
            return v->start;
        default:
            if (v->type == TYPE_INTEGER) return floor(low + uniform() * (high < 300 ? high - low : 300 - low));
            if (low > 0.0) return low * pow(high / low, uniform()); /* log-uniform over a positive range */
            return low + uniform() * (high - low);
    }
}

static const double STEPS[] = {1e-6,      1e-3,   1e-3,    1e-2, 0.1,   1.0, 1e3,     1e300,
                               1.797e308, 5e-324, DBL_MIN, 0.0,  -1e-3, NAN, INFINITY};
#define N_STEPS (sizeof(STEPS) / sizeof(STEPS[0]))

/* The calls no model variable decides: Integer reads, Boolean and String access (this FMU has no
 * such variables), logging, status inquiries, the functions it does not provide. */
static const char *const OTHER_NAMES[] = {"get-integer",
                                          "get-boolean",
                                          "set-boolean",
                                          "get-string",
                                          "set-string",
                                          "logging",
                                          "logging-unknown-category",
                                          "get-status",
                                          "get-real-status",
                                          "get-integer-status",
                                          "get-boolean-status",
                                          "get-string-status",
                                          "cancel-step",
                                          "directional-derivative",
                                          "set-input-derivatives",
                                          "get-output-derivatives"};
#define OTHER_CALLS ((int)(sizeof(OTHER_NAMES) / sizeof(OTHER_NAMES[0])))

static fmi2Status other_call(fmi2Component c, int which, fmi2ValueReference reference) {
    fmi2Integer integer = 0, order = 1;
    fmi2Boolean boolean = fmi2False;
    fmi2String string = "", categories[2] = {"logAll", "nonsense"};
    fmi2Status status = fmi2OK;
    fmi2Real real = 0.0;
    switch (which) {
        case 0:
            return fmi2GetInteger(c, &reference, 1, &integer);
        case 1:
            return fmi2GetBoolean(c, &reference, reference % 2, &boolean);
        case 2:
            return fmi2SetBoolean(c, &reference, reference % 2, &boolean);
        case 3:
            return fmi2GetString(c, &reference, reference % 2, &string);
        case 4:
            return fmi2SetString(c, &reference, reference % 2, &string);
        case 5:
            return fmi2SetDebugLogging(c, reference % 2, 1, categories);
        case 6:
            return fmi2SetDebugLogging(c, fmi2True, 2, categories);
        case 7:
            return fmi2GetStatus(c, fmi2DoStepStatus, &status);
        case 8:
            return fmi2GetRealStatus(c, reference % 2 ? fmi2LastSuccessfulTime : fmi2DoStepStatus, &real);
        case 9:
            return fmi2GetIntegerStatus(c, fmi2DoStepStatus, &integer);
        case 10:
            return fmi2GetBooleanStatus(c, reference % 2 ? fmi2Terminated : fmi2DoStepStatus, &boolean);
        case 11:
            return fmi2GetStringStatus(c, fmi2PendingStatus, &string);
        case 12:
            return fmi2CancelStep(c);
        case 13:
            return fmi2GetDirectionalDerivative(c, &reference, 1, &reference, 1, &real, &real);
        case 14:
            return fmi2SetRealInputDerivatives(c, &reference, 1, &order, &real);
        default:
            return fmi2GetRealOutputDerivatives(c, &reference, 1, &order, &real);
    }
}

/* fmi2SetupExperiment: start 0 or extreme (negative and huge ones too), a stop time or none. */
static void random_setup(Call *call) {
    call->kind = SETUP;
    call->a = below(3) ? 0.0 : EXTREMES[below(N_EXTREMES)];
    call->b = call->a + (below(3) ? 1.0 + below(100) : EXTREMES[below(N_EXTREMES)]);
    call->flag = below(2);
}

static Call random_call(void) {
    Call call = {0};
    int roll = below(100);
    call.kind = roll < 4    ? SETUP
                : roll < 8  ? ENTER
                : roll < 14 ? EXIT
                : roll < 38 ? SET
                : roll < 42 ? GET
                : roll < 72 ? STEP
                : roll < 77 ? SAVE
                : roll < 81 ? RESTORE
                : roll < 84 ? SERIALIZE
                : roll < 87 ? CORRUPT
                : roll < 89 ? RESET
                : roll < 91 ? TERMINATE
                : roll < 96 ? REPLAY
                            : OTHER;
    call.slot = below(SLOTS);
    call.reference = below(N_VARIABLES + 1); /* N_VARIABLES: an unknown value reference */
    call.flag = below(4);
    switch (call.kind) {
        case SETUP:
            random_setup(&call);
            break;
        case SET:
            call.a = call.reference < N_VARIABLES ? value_for(&VARIABLES[call.reference]) : 1.0;
            break;
        case STEP:
            call.a = below(10) ? 0.0 : (below(2) ? 1e-9 : -1.0); /* the FMU's time, or not */
            call.b = STEPS[below(N_STEPS)];
            break;
        case CORRUPT: /* which byte (a fraction of the size) and how it changes, or which double */
            call.a = uniform();
            call.b = 1 + below(255);
            break;
        case OTHER:
            call.flag = below(OTHER_CALLS);
            break;
        default:
            break;
    }
    return call;
}

static void print_call(FILE *out, const Call *c) {
    fprintf(out, "  %s", KIND_NAMES[c->kind]);
    switch (c->kind) {
        case SETUP:
            fprintf(out, " start=%.17g stop=%.17g defined=%d", c->a, c->b, c->flag & 1);
            break;
        case SET:
            fprintf(out, " %s=%.17g", c->reference < N_VARIABLES ? VARIABLES[c->reference].name : "<unknown vr>", c->a);
            break;
        case STEP:
            if (c->flag == 3)
                fprintf(out, " t=time%+.17g h=(stop time - time, else %.17g)", c->a, c->b);
            else
                fprintf(out, " t=time%+.17g h=%.17g", c->a, c->b);
            break;
        case SAVE:
        case RESTORE:
        case SERIALIZE:
            fprintf(out, " slot=%d", c->slot);
            break;
        case OTHER:
            fprintf(out, " %s", OTHER_NAMES[c->flag]);
            break;
        case CORRUPT:
            if (c->flag & 1)
                fprintf(out, " slot=%d double %d from the end -> nan", c->slot, 1 + (c->flag >> 1));
            else
                fprintf(out, " slot=%d byte at %.3f of the size ^= %d", c->slot, c->a, (int)c->b);
            break;
        default:
            break;
    }
    fputc('\n', out);
}

/* ---------------------------------------------------------------- running a sequence */

static char failure[2048], last_message[1024];
static int quiet_log = 1;
typedef struct {
    int defined;
    double stop;
} Experiment;
static Experiment experiment, slot_experiment[SLOTS]; /* the stop time in force, and in each saved state */
static long calls_by_status[4], steps_by_status[4], replays; /* what a run exercised */

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    va_list arguments;
    (void)env, (void)name, (void)status, (void)category;
    va_start(arguments, message);
    vsnprintf(last_message, sizeof(last_message), message, arguments);
    va_end(arguments);
    if (!quiet_log) printf("    log: %s\n", last_message);
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

static int fail(const char *format, const char *detail) {
    snprintf(failure, sizeof(failure), format, detail);
    return 1;
}

static int valid_status(fmi2Status status) { return status >= fmi2OK && status <= fmi2Error; }

/* The outputs (fmi2GetReal) into out; the status of the read. */
static fmi2Status read_outputs(fmi2Component c, double *out) {
    fmi2ValueReference references[N_OUTPUTS];
    for (int i = 0; i < N_OUTPUTS; i++) references[i] = (fmi2ValueReference)(N_INPUTS + i);
    return fmi2GetReal(c, references, N_OUTPUTS, out);
}

static int outputs_finite(fmi2Component c) {
    double out[N_OUTPUTS];
    if (read_outputs(c, out) != fmi2OK) return 1;
    for (int i = 0; i < N_OUTPUTS; i++) {
        if (!isfinite(out[i])) { /* the failure names the output and every value that produced it */
            size_t used;
            fail("fmi2GetReal returned fmi2OK with a non-finite %s, at", VARIABLES[N_INPUTS + i].name);
            for (fmi2ValueReference r = 0; r < N_VARIABLES; r++) {
                double value;
                if (VARIABLES[r].causality == CAUSALITY_OUTPUT || fmi2GetReal(c, &r, 1, &value) != fmi2OK) continue;
                used = strlen(failure);
                snprintf(failure + used, sizeof(failure) - used, " %s=%.17g", VARIABLES[r].name, value);
            }
            return 0;
        }
    }
    return 1;
}

static double fmu_time(fmi2Component c) {
    double t = 0.0;
    if (fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &t) != fmi2OK) return 0.0;
    return t;
}

/* Steps of 1 ms with the inputs as they are; 0 when one is refused. */
static int steps(fmi2Component c, int n, double *outputs) {
    double t = fmu_time(c);
    for (int k = 0; k < n; k++, t += 1e-3) {
        if (fmi2DoStep(c, t, 1e-3, fmi2True) > fmi2Warning) return 0;
        if (read_outputs(c, &outputs[k * N_OUTPUTS]) != fmi2OK) return 0;
    }
    return 1;
}

/* Rollback and migration: the same steps from a saved state give the same outputs bit for bit. */
static int replay(fmi2Component c) {
    fmi2FMUstate saved = NULL, copy = NULL;
    fmi2Component other;
    double first[4 * N_OUTPUTS], again[4 * N_OUTPUTS];
    size_t size;
    fmi2Byte *bytes;
    int ok = 1;
    if (fmi2GetFMUstate(c, &saved) != fmi2OK) return 1;
    if (fmi2SerializedFMUstateSize(c, saved, &size) != fmi2OK || !(bytes = malloc(size))) {
        fmi2FreeFMUstate(c, &saved);
        return !fail("%s", "fmi2SerializedFMUstateSize failed on a state just taken");
    }
    if (fmi2SerializeFMUstate(c, saved, bytes, size) != fmi2OK) ok = !fail("%s", "fmi2SerializeFMUstate failed");
    if (ok && steps(c, 4, first)) {
        if (fmi2SetFMUstate(c, saved) != fmi2OK)
            ok = !fail("%s", "fmi2SetFMUstate of a state just taken failed");
        else if (!steps(c, 4, again) || memcmp(first, again, sizeof(first)))
            ok = !fail("%s", "a rollback did not reproduce the outputs bit for bit");
        other =
            ok ? fmi2Instantiate("other", fmi2CoSimulation, INSTANTIATION_TOKEN, "", &CALLBACKS, fmi2False, fmi2False)
               : NULL;
        if (other) {
            if (fmi2DeSerializeFMUstate(other, bytes, size, &copy) != fmi2OK || fmi2SetFMUstate(other, copy) != fmi2OK)
                ok = !fail("%s", "a serialized state did not restore in a second instance");
            else if (!steps(other, 4, again) || memcmp(first, again, sizeof(first)))
                ok = !fail("%s", "a migrated state did not reproduce the outputs bit for bit");
            fmi2FreeFMUstate(other, &copy);
            fmi2FreeInstance(other);
        }
        replays++;
        if (ok && fmi2SetFMUstate(c, saved) != fmi2OK) ok = !fail("%s", "fmi2SetFMUstate failed");
    }
    free(bytes);
    fmi2FreeFMUstate(c, &saved);
    return ok;
}

/* The reference of a variable by name, or -1 when this FMU has none. */
static int named(const char *name) {
    for (int r = 0; r < N_VARIABLES; r++)
        if (!strcmp(VARIABLES[r].name, name)) return r;
    return -1;
}

/* The bristle bound of the instance's parameter values: mu_s/(theta*sigma0) (the LuGre models),
 * mu_c/sigma0 (Dahl); 0 for an FMU without bristles (no output z, or no sigma0). */
static double bristle_bound(fmi2Component c) {
    const double *values = ((const Instance *)c)->run.values;
    int z = named("z"), mu_s = named("mu_s"), theta = named("theta"), sigma0 = named("sigma0"), mu_c = named("mu_c");
    if (z < 0 || sigma0 < 0) return 0.0;
    return mu_s >= 0 && theta >= 0 ? values[mu_s] / (values[theta] * values[sigma0]) : values[mu_c] / values[sigma0];
}

/* The largest bristle bound of the run so far (see bristle_bound). */
static double run_bristle_bound;

/* 1 unless the output z (where there is one) is beyond the run's bristle bound. */
static int within_bristle_bound(fmi2Component c) {
    int z = named("sigma0") < 0 ? -1 : named("z");
    double value = z < 0 ? 0.0 : ((const Instance *)c)->run.values[z];
    char text[2][32];
    if (!(fabs(value) > run_bristle_bound * (1.0 + 1e-12))) return 1;
    snprintf(failure, sizeof(failure), "an accepted step left z = %s beyond the bristle bound %s",
             format_number(value, text[0]), format_number(run_bristle_bound, text[1]));
    return 0;
}

/* The value of a named variable in values, NAN where the FMU has none. */
static double value_of(const double *values, const char *name) {
    int r = named(name);
    return r < 0 ? NAN : values[r];
}

static int broken(const char *what) { return fail("an accepted step broke a documented invariant: %s", what); }

/* What the FMU documents of an accepted step, from the values before it (inputs, parameters and
 * outputs) and after it; 1 if all of it holds (see the list at the top; the bristle bound apart). */
static int documented_invariants(fmi2Component c, const double *before) {
    const double *after = ((const Instance *)c)->run.values;
    double F = value_of(before, "F"), T_drive = value_of(before, "T_drive"), T_brake = value_of(before, "T_brake");
    double r = value_of(before, "r"), v = value_of(before, "v"), omega = value_of(before, "omega");
    static const char *const corners[4] = {"FL", "FR", "RL", "RR"};
    if (value_of(before, "Fn") < 0.0 && named("mu") >= 0 &&
        (value_of(after, "F") != 0.0 || value_of(after, "F_mean") != 0.0 || value_of(after, "mu") != 0.0))
        return !broken("a lifted tire (Fn < 0) gave a force");
    if (named("z") >= 0 && fabs(v) <= REST_SPEED && fabs(omega) <= REST_SPEED && value_of(after, "F") != 0.0)
        return !broken("a contact at rest gave a force");
    if (named("F") >= 0 && VARIABLES[named("F")].causality == CAUSALITY_INPUT && named("omega") >= 0 /* a wheel */
        && value_of(before, "omega") == 0.0 && fabs(T_drive - r * F) <= T_brake * (1.0 - 1e-12) &&
        value_of(after, "omega") != 0.0)
        return !broken("a stopped wheel turned although its brake can hold it");
    if (named("F_FL") >= 0) { /* the car */
        int locked = 1;
        for (int i = 0; i < 4; i++) {
            char name[16];
            snprintf(name, sizeof(name), "omega_%s", corners[i]);
            locked &= fabs(value_of(before, name)) <= REST_SPEED;
        }
        if (locked && value_of(before, "v") == 0.0 &&
            (value_of(after, "v") != 0.0 || value_of(after, "x") != value_of(before, "x")))
            return !broken("a car at rest on locked wheels moved");
    }
    if (named("T_max") >= 0 && !(after[named("T_brake")] >= 0.0 && after[named("T_brake")] <= value_of(after, "T_max")))
        return !broken("the brake ramp left [0, T_max]");
    if (named("T_front") >= 0) { /* the ABS */
        for (int i = 0; i < 4; i++) {
            char torque[16], phase[16];
            double demand = value_of(before, i < 2 ? "T_front" : "T_rear"), T, T0;
            snprintf(torque, sizeof(torque), "T_%s", corners[i]);
            snprintf(phase, sizeof(phase), "phase_%s", corners[i]);
            T = value_of(after, torque), T0 = value_of(before, torque);
            if (!(T >= 0.0 && T <= fmax(T0, demand) * (1.0 + 1e-12)))
                return !broken("an ABS brake torque left [0, the larger of the torque before and the demand]");
            if (value_of(after, phase) != 0.0 && value_of(after, phase) != 1.0 && value_of(after, phase) != 2.0)
                return !broken("an ABS phase is not 0, 1 or 2");
        }
    }
    return 1;
}

/* Whether the run has taken a step beyond 1000 s: only that can make outputs legitimately not finite. */
static int stepped_beyond_1000_s;

/* Everything of an instance a refused call must leave as it was: its values, time and model state. */
typedef struct {
    Progress run;
    size_t state_size;
    double state[];
} Copy;

/* A copy of the instance (malloc'ed, NULL when out of memory). */
static Copy *copy_instance(fmi2Component c) {
    const Instance *instance = (const Instance *)c;
    Copy *copy = malloc(sizeof(Copy) + instance->state_size * sizeof(double));
    if (!copy) return NULL;
    copy->run = instance->run;
    copy->state_size = instance->state_size;
    if (instance->state_size) memcpy(copy->state, instance->state, instance->state_size * sizeof(double));
    return copy;
}

static int same_instance(fmi2Component c, const Copy *copy) {
    const Instance *instance = (const Instance *)c;
    return instance->state_size == copy->state_size && instance->run.time == copy->run.time &&
           !memcmp(instance->run.values, copy->run.values, sizeof(copy->run.values)) &&
           (!copy->state_size || !memcmp(instance->state, copy->state, copy->state_size * sizeof(double)));
}

/* Outputs refused as not finite, which only a step beyond 1000 s may cause. */
static int spurious_non_finite(fmi2Status status) {
    return (status == fmi2Discard || status == fmi2Error) && strstr(last_message, "are not finite") &&
           !stepped_beyond_1000_s;
}

/* Serialize a saved state, optionally change a byte or write a NaN into its last doubles, then
 * deserialize and restore it. */
static fmi2Status restore_serialized(fmi2Component c, const Call *call, fmi2FMUstate saved, int *ok) {
    fmi2Status status;
    size_t size;
    fmi2Byte *bytes;
    fmi2FMUstate copy = NULL;
    int changed = 0;
    if (fmi2SerializedFMUstateSize(c, saved, &size) != fmi2OK || !(bytes = malloc(size))) {
        *ok = !fail("%s", "fmi2SerializedFMUstateSize failed on a saved state");
        return fmi2Error;
    }
    fmi2SerializeFMUstate(c, saved, bytes, size);
    if (call->kind == CORRUPT) {
        if (call->flag & 1) { /* the last or the last but one double (model state or a value) -> NaN */
            size_t from_end = 1 + (size_t)(call->flag >> 1);
            double nan_value = NAN;
            changed = memcmp(bytes + size - sizeof(double) * from_end, &nan_value, sizeof(double)) != 0;
            memcpy(bytes + size - sizeof(double) * from_end, &nan_value, sizeof(double));
        } else { /* one byte anywhere */
            bytes[(size_t)(call->a * (double)size)] ^= (fmi2Byte)(unsigned char)(int)call->b;
            changed = 1;
        }
    }
    status = fmi2DeSerializeFMUstate(c, bytes, size, &copy);
    if (status == fmi2OK) status = fmi2SetFMUstate(c, copy);
    if (changed && status == fmi2OK) *ok = !fail("%s", "a state whose bytes were changed was restored");
    if (!changed && status != fmi2OK) *ok = !fail("%s", "a serialized state did not restore");
    if (status == fmi2OK) experiment = slot_experiment[call->slot]; /* the stop time of the state */
    fmi2FreeFMUstate(c, &copy);
    free(bytes);
    return status;
}

/* One call and its invariants; 0 with `failure` set when one breaks. */
static int perform(fmi2Component c, const Call *call, fmi2FMUstate slots[SLOTS]) {
    fmi2Status status = fmi2OK;
    fmi2ValueReference reference = (fmi2ValueReference)call->reference;
    double t0, h, end, real, bound;
    int ok = 1;
    Copy *before;
    last_message[0] = '\0';
    switch (call->kind) {
        case SETUP:
            status = fmi2SetupExperiment(c, fmi2False, 0.0, call->a, call->flag & 1, call->b);
            if (status == fmi2OK) experiment.defined = call->flag & 1, experiment.stop = call->b;
            break;
        case ENTER:
            status = fmi2EnterInitializationMode(c);
            break;
        case EXIT:
            status = fmi2ExitInitializationMode(c);
            if (spurious_non_finite(status))
                return !fail("%s", "initialization refused non-finite outputs inside the bounds");
            if (status <= fmi2Warning) run_bristle_bound = fmax(run_bristle_bound, bristle_bound(c));
            break;
        case SET:
            if (call->reference < N_VARIABLES && VARIABLES[call->reference].type == TYPE_INTEGER) {
                /* beyond the 32-bit range (or NaN): its ends, INT_MIN included (a saved state must restore it) */
                fmi2Integer value = call->a >= 2e9 ? INT_MAX : call->a > -2e9 ? (fmi2Integer)call->a : INT_MIN;
                status = fmi2SetInteger(c, &reference, 1, &value);
            } else {
                status = fmi2SetReal(c, &reference, 1, &call->a);
            }
            break;
        case GET:
            status = fmi2GetReal(c, &reference, 1, &real);
            break;
        case STEP:
            t0 = fmu_time(c);
            h = call->flag == 3 && experiment.defined ? experiment.stop - t0 : call->b; /* to the stop time */
            end = t0 + call->a + h;
            before = copy_instance(c);
            if (!before) return !fail("%s", "out of memory");
            bound = bristle_bound(c); /* of the values the step runs with */
            status = fmi2DoStep(c, t0 + call->a, h, fmi2True);
            if (status <= fmi2Warning) run_bristle_bound = fmax(run_bristle_bound, bound);
            if (status == fmi2Error && experiment.defined && strstr(last_message, "would pass the stop time") &&
                end <= experiment.stop)
                ok = !fail("%s", "a step ending at or before the stop time was refused for passing it");
            else if (status <= fmi2Warning && experiment.defined &&
                     end > experiment.stop + 1e-9 * (fabs(experiment.stop) > 1.0 ? fabs(experiment.stop) : 1.0))
                ok = !fail("%s", "a step past the stop time was taken");
            else if ((status == fmi2Discard || status == fmi2Error) && !same_instance(c, before))
                ok = !fail("%s", "a refused step changed a value, the time or the model state");
            else if (h <= 1e3 && spurious_non_finite(status))
                ok = !fail("%s", "a step of at most 1000 s was refused for non-finite outputs inside the bounds");
            else if (status <= fmi2Warning)
                ok = within_bristle_bound(c) && documented_invariants(c, before->run.values);
            stepped_beyond_1000_s |= status <= fmi2Warning && h > 1e3;
            free(before);
            if (!ok) return 0;
            break;
        case SAVE:
            status = fmi2GetFMUstate(c, &slots[call->slot]);
            if (status == fmi2OK) slot_experiment[call->slot] = experiment;
            break;
        case RESTORE:
            if (slots[call->slot]) status = fmi2SetFMUstate(c, slots[call->slot]);
            if (slots[call->slot] && status == fmi2OK) experiment = slot_experiment[call->slot];
            break;
        case SERIALIZE:
        case CORRUPT:
            if (slots[call->slot]) status = restore_serialized(c, call, slots[call->slot], &ok);
            if (!ok) return 0;
            break;
        case RESET:
            status = fmi2Reset(c);
            experiment.defined = 0;
            break;
        case TERMINATE:
            status = fmi2Terminate(c);
            break;
        case REPLAY:
            if (!replay(c)) return 0;
            break;
        case OTHER:
            status = other_call(c, call->flag, reference);
            break;
        default:
            break;
    }
    if (!valid_status(status)) return !fail("%s", "a status that is not OK, Warning, Discard or Error");
    calls_by_status[status]++;
    if (call->kind == STEP) steps_by_status[status]++;
    if (!isfinite(fmu_time(c))) return !fail("%s", "the FMU's time is not finite");
    return outputs_finite(c);
}

/* Run a sequence in a fresh instance; 1 if every invariant holds. */
static int run(const Sequence *sequence) {
    fmi2FMUstate slots[SLOTS] = {NULL};
    fmi2Component c =
        fmi2Instantiate("fuzz", fmi2CoSimulation, INSTANTIATION_TOKEN, "", &CALLBACKS, fmi2False, fmi2True);
    int ok = 1;
    experiment.defined = 0;
    stepped_beyond_1000_s = 0;
    run_bristle_bound = 0.0;
    memset(slot_experiment, 0, sizeof(slot_experiment));
    if (!c) return !fail("%s", "fmi2Instantiate failed");
    for (int i = 0; i < sequence->n && ok; i++) {
        if (!quiet_log) print_call(stdout, &sequence->calls[i]);
        ok = perform(c, &sequence->calls[i], slots);
    }
    for (int s = 0; s < SLOTS; s++) fmi2FreeFMUstate(c, &slots[s]);
    fmi2FreeInstance(c);
    return ok;
}

/* The sequence of index k of a run with this seed (independent of the others). */
static void make_sequence(uint64_t seed, long k, Sequence *sequence) {
    random_state = seed * 0x100000001B3ull + (uint64_t)k;
    sequence->n = 5 + below(MAX_CALLS - 5);
    for (int i = 0; i < sequence->n; i++) sequence->calls[i] = random_call();
    /* three in four sequences start with a valid initialization, so that most calls are steps */
    if (below(4) && sequence->n + 3 <= MAX_CALLS) {
        Call start[3] = {{SETUP, 0, 0, 0, 0.0, 0.0}, {ENTER, 0, 0, 0, 0.0, 0.0}, {EXIT, 0, 0, 0, 0.0, 0.0}};
        random_setup(&start[0]);
        memmove(&sequence->calls[3], sequence->calls, sizeof(Call) * (size_t)sequence->n);
        memcpy(sequence->calls, start, sizeof(start));
        sequence->n += 3;
    }
}

/* Remove calls while the sequence still breaks an invariant. */
static void minimize(Sequence *sequence) {
    int removed = 1;
    char kept[sizeof(failure)];
    strcpy(kept, failure);
    while (removed) {
        removed = 0;
        for (int i = sequence->n - 1; i >= 0; i--) {
            Sequence shorter = *sequence;
            memmove(&shorter.calls[i], &shorter.calls[i + 1], sizeof(Call) * (size_t)(shorter.n - i - 1));
            shorter.n--;
            if (!run(&shorter)) {
                *sequence = shorter;
                strcpy(kept, failure);
                removed = 1;
            }
        }
    }
    strcpy(failure, kept);
}

int main(int argc, char **argv) {
    Sequence sequence;
    uint64_t seed;
    long count;
    if (argc < 3) {
        fprintf(stderr, "usage: %s SEED SEQUENCES [K]\n", argv[0]);
        return 2;
    }
    seed = strtoull(argv[1], NULL, 10);
    count = strtol(argv[2], NULL, 10);
    if (argc == 4) { /* one sequence, with every call and message */
        make_sequence(seed, strtol(argv[3], NULL, 10), &sequence);
        quiet_log = 0;
        return run(&sequence) ? 0 : (printf("broken: %s\n", failure), 1);
    }
    for (long k = 0; k < count; k++) {
        make_sequence(seed, k, &sequence);
        if (!run(&sequence)) {
            minimize(&sequence);
            printf("%s fuzz seed %llu sequence %ld: %s; minimized:\n", MODEL_NAME, (unsigned long long)seed, k,
                   failure);
            for (int i = 0; i < sequence.n; i++) print_call(stdout, &sequence.calls[i]);
            fflush(stdout);
            return 1;
        }
    }
    printf("%s fuzz seed %llu: %ld sequences, no invariant broken; calls OK %ld, Warning %ld, Discard %ld, "
           "Error %ld; steps OK %ld, Warning %ld, Discard %ld, Error %ld; %ld replays\n",
           MODEL_NAME, (unsigned long long)seed, count, calls_by_status[0], calls_by_status[1], calls_by_status[2],
           calls_by_status[3], steps_by_status[0], steps_by_status[1], steps_by_status[2], steps_by_status[3], replays);
    return 0;
}
