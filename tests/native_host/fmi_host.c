/* A small FMI 2.0 Co-Simulation host with no Python in the process, for the tests.
 *
 * It reads a script from stdin, one command per line, and fails loudly (exit 1) on any call
 * whose status is fmi2Discard, fmi2Error or fmi2Fatal unless the line says which status it
 * expects ("expect <status> <command ...>"):
 *
 *   load <fmu> <shared library> <guid>     dlopen an FMU binary (RTLD_LOCAL)
 *   new <instance> <fmu> [logging 0|1]     fmi2Instantiate; the new instance becomes current
 *   use <instance>                         make an instance current
 *   setup <start> [<stop>]  enter  exit  terminate  reset  free
 *   set <vr> <real>   seti <vr> <integer>  fmi2SetReal / fmi2SetInteger
 *   copy <instance> <vr> <vr>              set the current instance's input from another's output
 *   step <t> <h>                           fmi2DoStep
 *   get <vr> ...                           prints "values <instance> <v> ..." (%.17g)
 *   save <slot>  restore <slot>  drop <slot>     fmi2Get/Set/FreeFMUstate
 *   serialize <slot>                       round trip through fmi2SerializeFMUstate and
 *                                          fmi2DeSerializeFMUstate (the slot then holds the copy)
 *   garbage <slot>                         fmi2DeSerializeFMUstate of bytes that are no state
 *   logging <0|1> [<category> ...]         fmi2SetDebugLogging
 *   status <status>                        compare with the status of the last step
 *
 * Log messages are printed as "log <instance> <status> <category>: <message>".
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#define OPEN_LIBRARY(path) ((void *)LoadLibraryA(path))
#define LIBRARY_SYMBOL(library, name) ((void *)GetProcAddress((HMODULE)(library), name))
#define CLOSE_LIBRARY(library) FreeLibrary((HMODULE)(library))
#else
#include <dlfcn.h>
#define OPEN_LIBRARY(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define LIBRARY_SYMBOL(library, name) dlsym(library, name)
#define CLOSE_LIBRARY(library) dlclose(library)
#endif

#include "fmi2Functions.h"

#define MAX_FMUS 8
#define MAX_INSTANCES 32
#define MAX_SLOTS 16

typedef struct {
    char name[64], guid[64];
    void *library;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_initialization;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
    fmi2GetFMUstateTYPE *get_state;
    fmi2SetFMUstateTYPE *set_state;
    fmi2FreeFMUstateTYPE *free_state;
    fmi2SerializedFMUstateSizeTYPE *serialized_size;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2DeSerializeFMUstateTYPE *deserialize;
    fmi2SetDebugLoggingTYPE *set_logging;
} Fmu;

typedef struct {
    char name[64];
    Fmu *fmu;
    fmi2Component component;
    fmi2FMUstate slots[MAX_SLOTS];
} Instance;

static Fmu fmus[MAX_FMUS];
static Instance instances[MAX_INSTANCES];
static int n_fmus, n_instances, line_number;
static Instance *current;
static const char *const STATUS_NAMES[] = {"ok", "warning", "discard", "error", "fatal", "pending"};

static void fail(const char *format, ...) {
    va_list arguments;
    fprintf(stderr, "fmi_host: line %d: ", line_number);
    va_start(arguments, format);
    vfprintf(stderr, format, arguments);
    va_end(arguments);
    fputc('\n', stderr);
    exit(1);
}

static void logger(fmi2ComponentEnvironment environment, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    char text[2048];
    va_list arguments;
    (void)environment;
    va_start(arguments, message);
    vsnprintf(text, sizeof(text), message, arguments);
    va_end(arguments);
    printf("log %s %s %s: %s\n", instance, STATUS_NAMES[status], category, text);
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

static void *symbol(Fmu *fmu, const char *name) {
    void *address = LIBRARY_SYMBOL(fmu->library, name);
    if (!address) fail("%s does not export %s", fmu->name, name);
    return address;
}

static void load(const char *name, const char *path, const char *guid) {
    Fmu *fmu = &fmus[n_fmus];
    if (n_fmus == MAX_FMUS) fail("too many FMUs");
    snprintf(fmu->name, sizeof(fmu->name), "%s", name);
    snprintf(fmu->guid, sizeof(fmu->guid), "%s", guid);
    if (!(fmu->library = OPEN_LIBRARY(path))) fail("cannot load %s", path);
    fmu->instantiate = (fmi2InstantiateTYPE *)symbol(fmu, "fmi2Instantiate");
    fmu->free_instance = (fmi2FreeInstanceTYPE *)symbol(fmu, "fmi2FreeInstance");
    fmu->setup = (fmi2SetupExperimentTYPE *)symbol(fmu, "fmi2SetupExperiment");
    fmu->enter = (fmi2EnterInitializationModeTYPE *)symbol(fmu, "fmi2EnterInitializationMode");
    fmu->exit_initialization = (fmi2ExitInitializationModeTYPE *)symbol(fmu, "fmi2ExitInitializationMode");
    fmu->terminate = (fmi2TerminateTYPE *)symbol(fmu, "fmi2Terminate");
    fmu->reset = (fmi2ResetTYPE *)symbol(fmu, "fmi2Reset");
    fmu->set_real = (fmi2SetRealTYPE *)symbol(fmu, "fmi2SetReal");
    fmu->set_integer = (fmi2SetIntegerTYPE *)symbol(fmu, "fmi2SetInteger");
    fmu->get_real = (fmi2GetRealTYPE *)symbol(fmu, "fmi2GetReal");
    fmu->do_step = (fmi2DoStepTYPE *)symbol(fmu, "fmi2DoStep");
    fmu->get_state = (fmi2GetFMUstateTYPE *)symbol(fmu, "fmi2GetFMUstate");
    fmu->set_state = (fmi2SetFMUstateTYPE *)symbol(fmu, "fmi2SetFMUstate");
    fmu->free_state = (fmi2FreeFMUstateTYPE *)symbol(fmu, "fmi2FreeFMUstate");
    fmu->serialized_size = (fmi2SerializedFMUstateSizeTYPE *)symbol(fmu, "fmi2SerializedFMUstateSize");
    fmu->serialize = (fmi2SerializeFMUstateTYPE *)symbol(fmu, "fmi2SerializeFMUstate");
    fmu->deserialize = (fmi2DeSerializeFMUstateTYPE *)symbol(fmu, "fmi2DeSerializeFMUstate");
    fmu->set_logging = (fmi2SetDebugLoggingTYPE *)symbol(fmu, "fmi2SetDebugLogging");
    n_fmus++;
}

static Fmu *find_fmu(const char *name) {
    for (int i = 0; i < n_fmus; i++)
        if (!strcmp(fmus[i].name, name)) return &fmus[i];
    fail("no FMU %s", name);
    return NULL;
}

static Instance *find_instance(const char *name) {
    for (int i = 0; i < n_instances; i++)
        if (!strcmp(instances[i].name, name)) return &instances[i];
    fail("no instance %s", name);
    return NULL;
}

static Instance *instance(void) {
    if (!current || !current->component) fail("no current instance");
    return current;
}

static int slot(const char *text) {
    int k = atoi(text);
    if (k < 0 || k >= MAX_SLOTS) fail("slot %s out of range", text);
    return k;
}

/* Run one command; returns its status. */
static fmi2Status run(int argc, char **argv) {
    const char *command = argv[0];
    if (!strcmp(command, "load") && argc == 4) {
        load(argv[1], argv[2], argv[3]);
        return fmi2OK;
    }
    if (!strcmp(command, "new") && argc >= 3) {
        Instance *created = &instances[n_instances];
        if (n_instances == MAX_INSTANCES) fail("too many instances");
        snprintf(created->name, sizeof(created->name), "%s", argv[1]);
        created->fmu = find_fmu(argv[2]);
        created->component = created->fmu->instantiate(argv[1], fmi2CoSimulation, created->fmu->guid, "", &CALLBACKS,
                                                       fmi2False, argc < 4 || atoi(argv[3]));
        n_instances++;
        if (!created->component) return fmi2Error;
        current = created;
        return fmi2OK;
    }
    if (!strcmp(command, "use") && argc == 2) {
        current = find_instance(argv[1]);
        return fmi2OK;
    }
    if (!strcmp(command, "setup") && argc >= 2)
        return instance()->fmu->setup(instance()->component, fmi2False, 0.0, atof(argv[1]), argc > 2,
                                      argc > 2 ? atof(argv[2]) : 0.0);
    if (!strcmp(command, "enter")) return instance()->fmu->enter(instance()->component);
    if (!strcmp(command, "exit")) return instance()->fmu->exit_initialization(instance()->component);
    if (!strcmp(command, "terminate")) return instance()->fmu->terminate(instance()->component);
    if (!strcmp(command, "reset")) return instance()->fmu->reset(instance()->component);
    if (!strcmp(command, "free")) {
        Instance *freed = instance();
        for (int k = 0; k < MAX_SLOTS; k++) freed->fmu->free_state(freed->component, &freed->slots[k]);
        freed->fmu->free_instance(freed->component);
        freed->component = NULL;
        return fmi2OK;
    }
    if (!strcmp(command, "set") && argc == 3) {
        fmi2ValueReference vr = (fmi2ValueReference)atoi(argv[1]);
        fmi2Real value = strtod(argv[2], NULL);
        return instance()->fmu->set_real(instance()->component, &vr, 1, &value);
    }
    if (!strcmp(command, "seti") && argc == 3) {
        fmi2ValueReference vr = (fmi2ValueReference)atoi(argv[1]);
        fmi2Integer value = atoi(argv[2]);
        return instance()->fmu->set_integer(instance()->component, &vr, 1, &value);
    }
    if (!strcmp(command, "copy") && argc == 4) {
        Instance *source = find_instance(argv[1]);
        fmi2ValueReference from = (fmi2ValueReference)atoi(argv[2]), to = (fmi2ValueReference)atoi(argv[3]);
        fmi2Real value;
        fmi2Status status = source->fmu->get_real(source->component, &from, 1, &value);
        if (status > fmi2Warning) fail("fmi2GetReal of %s failed", source->name);
        return instance()->fmu->set_real(instance()->component, &to, 1, &value);
    }
    if (!strcmp(command, "step") && argc == 3)
        return instance()->fmu->do_step(instance()->component, strtod(argv[1], NULL), strtod(argv[2], NULL), fmi2True);
    if (!strcmp(command, "get") && argc >= 2) {
        printf("values %s", instance()->name);
        for (int i = 1; i < argc; i++) {
            fmi2ValueReference vr = (fmi2ValueReference)atoi(argv[i]);
            fmi2Real value;
            fmi2Status status = instance()->fmu->get_real(instance()->component, &vr, 1, &value);
            if (status > fmi2Warning) return status;
            printf(" %.17g", value);
        }
        printf("\n");
        return fmi2OK;
    }
    if (!strcmp(command, "save") && argc == 2)
        return instance()->fmu->get_state(instance()->component, &instance()->slots[slot(argv[1])]);
    if (!strcmp(command, "restore") && argc == 2)
        return instance()->fmu->set_state(instance()->component, instance()->slots[slot(argv[1])]);
    if (!strcmp(command, "drop") && argc == 2)
        return instance()->fmu->free_state(instance()->component, &instance()->slots[slot(argv[1])]);
    if (!strcmp(command, "serialize") && argc == 2) {
        Instance *self = instance();
        fmi2FMUstate *state = &self->slots[slot(argv[1])];
        size_t size = 0;
        fmi2Byte *bytes;
        fmi2Status status = self->fmu->serialized_size(self->component, *state, &size);
        if (status != fmi2OK) return status;
        if (!(bytes = malloc(size))) fail("out of memory");
        status = self->fmu->serialize(self->component, *state, bytes, size);
        if (status == fmi2OK) {
            self->fmu->free_state(self->component, state);
            status = self->fmu->deserialize(self->component, bytes, size, state);
        }
        free(bytes);
        return status;
    }
    if (!strcmp(command, "garbage") && argc == 2) {
        fmi2Byte bytes[256];
        memset(bytes, 0x5a, sizeof(bytes));
        return instance()->fmu->deserialize(instance()->component, bytes, sizeof(bytes),
                                            &instance()->slots[slot(argv[1])]);
    }
    if (!strcmp(command, "logging") && argc >= 2)
        return instance()->fmu->set_logging(instance()->component, atoi(argv[1]), (size_t)(argc - 2),
                                            (const fmi2String *)(argv + 2));
    fail("unknown command or wrong number of arguments: %s", command);
    return fmi2Fatal;
}

static fmi2Status parse_status(const char *name) {
    for (int s = 0; s <= fmi2Pending; s++)
        if (!strcmp(name, STATUS_NAMES[s])) return (fmi2Status)s;
    fail("unknown status %s", name);
    return fmi2Fatal;
}

int main(void) {
    char line[4096];
    fmi2Status last_step = fmi2OK;
    while (fgets(line, sizeof(line), stdin)) {
        char *argv[64];
        int argc = 0, expected = -1;
        fmi2Status status;
        line_number++;
        for (char *token = strtok(line, " \t\r\n"); token && argc < 64; token = strtok(NULL, " \t\r\n"))
            argv[argc++] = token;
        if (argc == 0 || argv[0][0] == '#') continue;
        if (!strcmp(argv[0], "status") && argc == 2) {
            if (last_step != parse_status(argv[1]))
                fail("the last step returned %s, expected %s", STATUS_NAMES[last_step], argv[1]);
            continue;
        }
        if (!strcmp(argv[0], "expect") && argc >= 3) {
            expected = (int)parse_status(argv[1]);
            memmove(argv, argv + 2, (size_t)(argc - 2) * sizeof(char *));
            argc -= 2;
        }
        status = run(argc, argv);
        if (!strcmp(argv[0], "step")) last_step = status;
        if (expected >= 0 && status != (fmi2Status)expected)
            fail("%s returned %s, expected %s", argv[0], STATUS_NAMES[status], STATUS_NAMES[expected]);
        if (expected < 0 && status > fmi2Warning) fail("%s returned %s", argv[0], STATUS_NAMES[status]);
        fflush(stdout);
    }
    for (int i = 0; i < n_instances; i++) {
        if (!instances[i].component) continue;
        for (int k = 0; k < MAX_SLOTS; k++)
            instances[i].fmu->free_state(instances[i].component, &instances[i].slots[k]);
        instances[i].fmu->free_instance(instances[i].component);
    }
    for (int i = 0; i < n_fmus; i++) CLOSE_LIBRARY(fmus[i].library);
    return 0;
}
