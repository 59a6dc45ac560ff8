/*
 * fly_loop: a co-simulation master in plain C, the stand-in for a non-Python FMI importer.
 *
 * It loads the native plant (EntryPlantC) and guidance (DragGuidanceC) FMI 2.0 FMUs from
 * their unpacked folders with dlopen, reads the GUIDs and value references from their
 * modelDescription.xml, and flies the closed loop with a fixed communication step h,
 * Gauss-Seidel (the master of cosim/master/algorithm.py, call for call): at t_k = k h read the plant's
 * outputs, set them as the guidance's inputs, read the command, set the plant's bank input
 * (degrees), record, stop once flight_end != 0, else step both from t_k to t_k + h.
 *
 *   fly_loop PLANT_DIR GUIDANCE_DIR [h] [density_factor] [cd_factor] [flights]
 *
 * prints the end state (one "name value" line each, %.17g) and, with flights > 1, the
 * mean wall time per flight (the instances are reset between flights, as our master does).
 * Needs nothing but the C library, libm and libdl: it runs with an empty environment. Built
 * for Windows (zig cc -target x86_64-windows-gnu; dynlib.h) it loads binaries/win64/<id>.dll.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "dynlib.h"

typedef struct {
    void *lib;
    fmi2Component c;
    char *xml;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter_init;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2ResetTYPE *reset;
    fmi2TerminateTYPE *terminate;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2GetIntegerTYPE *get_integer;
    fmi2SetStringTYPE *set_string;
    fmi2DoStepTYPE *do_step;
} Fmu;

static void die(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "fly_loop: ");
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\n");
    va_end(ap);
    exit(1);
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env; (void)category;
    if (status >= fmi2Warning) fprintf(stderr, "[%s] %s\n", name ? name : "?", message);
}

static char *read_file(const char *path) {
    FILE *fh = fopen(path, "rb");
    long n;
    char *buf;
    if (!fh) die("cannot open %s", path);
    fseek(fh, 0, SEEK_END);
    n = ftell(fh);
    fseek(fh, 0, SEEK_SET);
    buf = (char *)malloc((size_t)n + 1);
    if (!buf || fread(buf, 1, (size_t)n, fh) != (size_t)n) die("cannot read %s", path);
    buf[n] = 0;
    fclose(fh);
    return buf;
}

/* the value of attribute attr in the text from p up to the next '>' */
static int attribute(const char *p, const char *attr, char *out, size_t n) {
    char key[64];
    const char *end = strchr(p, '>'), *a, *q;
    snprintf(key, sizeof key, " %s=\"", attr);
    a = strstr(p, key);
    if (!a || (end && a > end)) return 0;
    a += strlen(key);
    q = strchr(a, '"');
    if (!q || (size_t)(q - a) >= n) return 0;
    memcpy(out, a, (size_t)(q - a));
    out[q - a] = 0;
    return 1;
}

static fmi2ValueReference vr_of(const Fmu *f, const char *name) {
    const char *p = f->xml;
    char buf[256];
    while ((p = strstr(p, "<ScalarVariable")) != NULL) {
        if (attribute(p, "name", buf, sizeof buf) && strcmp(buf, name) == 0 &&
            attribute(p, "valueReference", buf, sizeof buf))
            return (fmi2ValueReference)strtoul(buf, NULL, 10);
        p++;
    }
    die("no variable %s", name);
    return 0;
}

static void *sym(Fmu *f, const char *name) {
    void *s = dlsym(f->lib, name);
    if (!s) die("%s: %s", name, dlerror());
    return s;
}

static void load(Fmu *f, const char *dir, const char *instance, fmi2CallbackFunctions *cb) {
    char path[4096], id[256], guid[256], uri[4200];
    const char *root;
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    f->xml = read_file(path);
    root = strstr(f->xml, "<fmiModelDescription");
    if (!root || !attribute(root, "guid", guid, sizeof guid)) die("%s: no guid", path);
    if (!attribute(strstr(f->xml, "<CoSimulation"), "modelIdentifier", id, sizeof id))
        die("%s: no co-simulation model identifier", path);
    snprintf(path, sizeof path, "%s/binaries/" BINARIES_FMI2 "/%s" LIB_SUFFIX, dir, id);
    f->lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!f->lib) die("dlopen %s: %s", path, dlerror());
    f->instantiate = (fmi2InstantiateTYPE *)sym(f, "fmi2Instantiate");
    f->free_instance = (fmi2FreeInstanceTYPE *)sym(f, "fmi2FreeInstance");
    f->setup = (fmi2SetupExperimentTYPE *)sym(f, "fmi2SetupExperiment");
    f->enter_init = (fmi2EnterInitializationModeTYPE *)sym(f, "fmi2EnterInitializationMode");
    f->exit_init = (fmi2ExitInitializationModeTYPE *)sym(f, "fmi2ExitInitializationMode");
    f->reset = (fmi2ResetTYPE *)sym(f, "fmi2Reset");
    f->terminate = (fmi2TerminateTYPE *)sym(f, "fmi2Terminate");
    f->get_real = (fmi2GetRealTYPE *)sym(f, "fmi2GetReal");
    f->set_real = (fmi2SetRealTYPE *)sym(f, "fmi2SetReal");
    f->get_integer = (fmi2GetIntegerTYPE *)sym(f, "fmi2GetInteger");
    f->set_string = (fmi2SetStringTYPE *)sym(f, "fmi2SetString");
    f->do_step = (fmi2DoStepTYPE *)sym(f, "fmi2DoStep");
    snprintf(uri, sizeof uri, "file://%s/resources", dir);
    f->c = f->instantiate(instance, fmi2CoSimulation, guid, uri, cb, fmi2False, fmi2True);
    if (!f->c) die("%s: fmi2Instantiate failed", id);
}

#define CHECK(call, what) do { if ((call) > fmi2Warning) die("%s failed", what); } while (0)

/* plant outputs read each step, in the order they feed the guidance's inputs */
#define N_FEED 7
static const char *const FEED[N_FEED][2] = {
    {"drag_acc", "drag_accel"}, {"lift_acc", "lift_accel"}, {"speed", "velocity"},
    {"gamma", "flight_path_angle"}, {"r", "radius"}, {"drag_acc_rate", "drag_rate"},
    {"downrange", "downrange"}};
static const char *const SHOW[] = {"t_state", "downrange", "altitude", "speed", "gamma",
                                   "crossrange"};

int main(int argc, char **argv) {
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    Fmu plant, guid;
    double h = 0.1, density = 1.0, cd = 1.0, total = 0.0, deg = 180.0 / 3.14159265358979323846;
    int flights = 1, n, k = 0, end = 0, i;
    fmi2ValueReference p_out[N_FEED], g_in[N_FEED], g_bank, p_bank, p_end, p_dens, p_cd, p_show[6];
    fmi2ValueReference g_src;
    fmi2String observer = "observer";
    double y[N_FEED], bank, cmd, shown[6];
    if (argc < 3) {
        fprintf(stderr, "usage: fly_loop PLANT_DIR GUIDANCE_DIR [h] [density_factor] "
                "[cd_factor] [flights]\n");
        return 2;
    }
    if (argc > 3) h = atof(argv[3]);
    if (argc > 4) density = atof(argv[4]);
    if (argc > 5) cd = atof(argv[5]);
    if (argc > 6) flights = atoi(argv[6]);
    memset(&plant, 0, sizeof plant);
    memset(&guid, 0, sizeof guid);
    load(&plant, argv[1], "plant", &cb);
    load(&guid, argv[2], "controller", &cb);
    for (i = 0; i < N_FEED; i++) {
        p_out[i] = vr_of(&plant, FEED[i][0]);
        g_in[i] = vr_of(&guid, FEED[i][1]);
    }
    for (i = 0; i < 6; i++) p_show[i] = vr_of(&plant, SHOW[i]);
    g_bank = vr_of(&guid, "bank_angle");
    g_src = vr_of(&guid, "drag_rate_source");
    p_bank = vr_of(&plant, "bank_cmd_deg");
    p_dens = vr_of(&plant, "density_factor");
    p_cd = vr_of(&plant, "cd_factor");
    p_end = vr_of(&plant, "flight_end");
    for (n = 0; n < flights; n++) {
        double t0;
        fmi2Integer flight_end = 0;
        t0 = monotonic_seconds();
        if (n > 0) {
            CHECK(plant.reset(plant.c), "plant fmi2Reset");
            CHECK(guid.reset(guid.c), "guidance fmi2Reset");
        }
        CHECK(plant.setup(plant.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "plant setup");
        CHECK(plant.enter_init(plant.c), "plant enter initialization");
        CHECK(plant.set_real(plant.c, &p_dens, 1, &density), "set density_factor");
        CHECK(plant.set_real(plant.c, &p_cd, 1, &cd), "set cd_factor");
        CHECK(plant.exit_init(plant.c), "plant exit initialization");
        CHECK(guid.setup(guid.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "guidance setup");
        CHECK(guid.enter_init(guid.c), "guidance enter initialization");
        CHECK(guid.set_string(guid.c, &g_src, 1, &observer), "set drag_rate_source");
        CHECK(guid.exit_init(guid.c), "guidance exit initialization");
        for (k = 0;; k++) {
            double t = 0.0 + k * h; /* from the step counter, never accumulated */
            CHECK(plant.get_real(plant.c, p_out, N_FEED, y), "plant fmi2GetReal");
            CHECK(plant.get_integer(plant.c, &p_end, 1, &flight_end), "plant fmi2GetInteger");
            CHECK(guid.set_real(guid.c, g_in, N_FEED, y), "guidance fmi2SetReal");
            CHECK(guid.get_real(guid.c, &g_bank, 1, &bank), "guidance fmi2GetReal");
            cmd = bank * deg;
            CHECK(plant.set_real(plant.c, &p_bank, 1, &cmd), "plant fmi2SetReal");
            if (flight_end != 0 || t >= 1000.0) break;
            CHECK(plant.do_step(plant.c, t, h, fmi2True), "plant fmi2DoStep");
            CHECK(guid.do_step(guid.c, t, h, fmi2True), "guidance fmi2DoStep");
        }
        CHECK(plant.get_real(plant.c, p_show, 6, shown), "plant fmi2GetReal");
        end = flight_end;
        CHECK(plant.terminate(plant.c), "plant fmi2Terminate");
        CHECK(guid.terminate(guid.c), "guidance fmi2Terminate");
        total += monotonic_seconds() - t0;
    }
    for (i = 0; i < 6; i++) printf("%s %.17g\n", SHOW[i], shown[i]);
    printf("flight_end %d\nsteps %d\n", end, k);
    if (flights > 1) printf("seconds_per_flight %.6g\n", total / flights);
    plant.free_instance(plant.c);
    guid.free_instance(guid.c);
    dlclose(plant.lib);
    dlclose(guid.lib);
    free(plant.xml);
    free(guid.xml);
    return 0;
}
