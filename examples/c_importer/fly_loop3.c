/*
 * fly_loop3: fly_loop.c for the FMI 3.0 FMUs (build/fmu/fmi3/), for any platform it is
 * compiled for: it loads binaries/<arch>-linux/<id>.so of this machine's architecture, so a
 * copy cross-compiled for aarch64-linux flies the aarch64 binaries (under qemu-aarch64 on an
 * x86-64 machine: tests/fmu_src/test_platforms.py), and a copy built for Windows (zig cc
 * -target x86_64-windows-gnu; dynlib.h) loads binaries/x86_64-windows/<id>.dll.
 *
 *   fly_loop3 PLANT_DIR GUIDANCE_DIR [h] [density_factor] [cd_factor]
 *
 * The same Gauss-Seidel loop as fly_loop.c, call for call: at t_k = k h read the plant's
 * outputs, set them as the guidance's inputs, read the command, set the plant's bank input
 * (degrees), stop once flight_end != 0, else step both from t_k to t_k + h. Prints the end
 * state, one "name value" line each (%.17g).
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "dynlib.h"

#if !defined(__aarch64__) && !defined(__x86_64__)
#error "fly_loop3: x86_64 or aarch64 only"
#endif

typedef struct {
    void *lib;
    fmi3Instance c;
    char *xml;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter_init;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3TerminateTYPE *terminate;
    fmi3GetFloat64TYPE *get_real;
    fmi3SetFloat64TYPE *set_real;
    fmi3GetInt32TYPE *get_integer;
    fmi3SetStringTYPE *set_string;
    fmi3DoStepTYPE *do_step;
} Fmu;

static void die(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "fly_loop3: ");
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\n");
    va_end(ap);
    exit(1);
}

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message) {
    (void)env; (void)category;
    if (status >= fmi3Warning) fprintf(stderr, "%s\n", message);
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

/* the value of attribute attr in the element that starts at p (up to the next '>') */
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

/* the value reference of the variable called name (any type element of ModelVariables) */
static fmi3ValueReference vr_of(const Fmu *f, const char *name) {
    const char *p = strstr(f->xml, "<ModelVariables"), *stop = strstr(f->xml, "</ModelVariables");
    char buf[256];
    while (p && (p = strchr(p + 1, '<')) != NULL && (!stop || p < stop)) {
        if (attribute(p, "name", buf, sizeof buf) && strcmp(buf, name) == 0 &&
            attribute(p, "valueReference", buf, sizeof buf))
            return (fmi3ValueReference)strtoul(buf, NULL, 10);
    }
    die("no variable %s", name);
    return 0;
}

static void *sym(Fmu *f, const char *name) {
    void *s = dlsym(f->lib, name);
    if (!s) die("%s: %s", name, dlerror());
    return s;
}

static void load(Fmu *f, const char *dir, const char *instance) {
    char path[4096], id[256], token[256], resources[4200];
    const char *root;
    fmi3InstantiateCoSimulationTYPE *instantiate;
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    f->xml = read_file(path);
    root = strstr(f->xml, "<fmiModelDescription");
    if (!root || !attribute(root, "instantiationToken", token, sizeof token))
        die("%s: no instantiationToken", path);
    if (!attribute(strstr(f->xml, "<CoSimulation"), "modelIdentifier", id, sizeof id))
        die("%s: no co-simulation model identifier", path);
    snprintf(path, sizeof path, "%s/binaries/" BINARIES_FMI3 "/%s" LIB_SUFFIX, dir, id);
    f->lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!f->lib) die("dlopen %s: %s", path, dlerror());
    instantiate = (fmi3InstantiateCoSimulationTYPE *)sym(f, "fmi3InstantiateCoSimulation");
    f->free_instance = (fmi3FreeInstanceTYPE *)sym(f, "fmi3FreeInstance");
    f->enter_init = (fmi3EnterInitializationModeTYPE *)sym(f, "fmi3EnterInitializationMode");
    f->exit_init = (fmi3ExitInitializationModeTYPE *)sym(f, "fmi3ExitInitializationMode");
    f->terminate = (fmi3TerminateTYPE *)sym(f, "fmi3Terminate");
    f->get_real = (fmi3GetFloat64TYPE *)sym(f, "fmi3GetFloat64");
    f->set_real = (fmi3SetFloat64TYPE *)sym(f, "fmi3SetFloat64");
    f->get_integer = (fmi3GetInt32TYPE *)sym(f, "fmi3GetInt32");
    f->set_string = (fmi3SetStringTYPE *)sym(f, "fmi3SetString");
    f->do_step = (fmi3DoStepTYPE *)sym(f, "fmi3DoStep");
    snprintf(resources, sizeof resources, "%s/resources/", dir);
    f->c = instantiate(instance, token, resources, fmi3False, fmi3False, fmi3False, fmi3False,
                       NULL, 0, NULL, logger, NULL);
    if (!f->c) die("%s: fmi3InstantiateCoSimulation failed", id);
}

#define CHECK(call, what) do { if ((call) > fmi3Warning) die("%s failed", what); } while (0)

#define N_FEED 7
static const char *const FEED[N_FEED][2] = {
    {"drag_acc", "drag_accel"}, {"lift_acc", "lift_accel"}, {"speed", "velocity"},
    {"gamma", "flight_path_angle"}, {"r", "radius"}, {"drag_acc_rate", "drag_rate"},
    {"downrange", "downrange"}};
static const char *const SHOW[] = {"t_state", "downrange", "altitude", "speed", "gamma",
                                   "crossrange"};

int main(int argc, char **argv) {
    Fmu plant, guid;
    double h = 0.1, density = 1.0, cd = 1.0, deg = 180.0 / 3.14159265358979323846;
    int k, i;
    fmi3ValueReference p_out[N_FEED], g_in[N_FEED], g_bank, p_bank, p_end, p_dens, p_cd,
        p_show[6], g_src;
    fmi3String observer = "observer";
    fmi3Int32 flight_end = 0;
    fmi3Boolean event, terminate, early;
    fmi3Float64 last, y[N_FEED], bank, cmd, shown[6];
    if (argc < 3) {
        fprintf(stderr, "usage: fly_loop3 PLANT_DIR GUIDANCE_DIR [h] [density_factor] "
                "[cd_factor]\n");
        return 2;
    }
    if (argc > 3) h = atof(argv[3]);
    if (argc > 4) density = atof(argv[4]);
    if (argc > 5) cd = atof(argv[5]);
    memset(&plant, 0, sizeof plant);
    memset(&guid, 0, sizeof guid);
    load(&plant, argv[1], "plant");
    load(&guid, argv[2], "controller");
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
    CHECK(plant.enter_init(plant.c, fmi3False, 0.0, 0.0, fmi3False, 0.0), "plant enter init");
    CHECK(plant.set_real(plant.c, &p_dens, 1, &density, 1), "set density_factor");
    CHECK(plant.set_real(plant.c, &p_cd, 1, &cd, 1), "set cd_factor");
    CHECK(plant.exit_init(plant.c), "plant exit initialization");
    CHECK(guid.enter_init(guid.c, fmi3False, 0.0, 0.0, fmi3False, 0.0), "guidance enter init");
    CHECK(guid.set_string(guid.c, &g_src, 1, &observer, 1), "set drag_rate_source");
    CHECK(guid.exit_init(guid.c), "guidance exit initialization");
    for (k = 0;; k++) {
        double t = 0.0 + k * h; /* from the step counter, never accumulated */
        CHECK(plant.get_real(plant.c, p_out, N_FEED, y, N_FEED), "plant fmi3GetFloat64");
        CHECK(plant.get_integer(plant.c, &p_end, 1, &flight_end, 1), "plant fmi3GetInt32");
        CHECK(guid.set_real(guid.c, g_in, N_FEED, y, N_FEED), "guidance fmi3SetFloat64");
        CHECK(guid.get_real(guid.c, &g_bank, 1, &bank, 1), "guidance fmi3GetFloat64");
        cmd = bank * deg;
        CHECK(plant.set_real(plant.c, &p_bank, 1, &cmd, 1), "plant fmi3SetFloat64");
        if (flight_end != 0 || t >= 1000.0) break;
        CHECK(plant.do_step(plant.c, t, h, fmi3True, &event, &terminate, &early, &last),
              "plant fmi3DoStep");
        CHECK(guid.do_step(guid.c, t, h, fmi3True, &event, &terminate, &early, &last),
              "guidance fmi3DoStep");
    }
    CHECK(plant.get_real(plant.c, p_show, 6, shown, 6), "plant fmi3GetFloat64");
    for (i = 0; i < 6; i++) printf("%s %.17g\n", SHOW[i], shown[i]);
    printf("flight_end %d\nsteps %d\nplatform %s\n", (int)flight_end, k, BINARIES_FMI3);
    CHECK(plant.terminate(plant.c), "plant fmi3Terminate");
    CHECK(guid.terminate(guid.c), "guidance fmi3Terminate");
    plant.free_instance(plant.c);
    guid.free_instance(guid.c);
    dlclose(plant.lib);
    dlclose(guid.lib);
    free(plant.xml);
    free(guid.xml);
    return 0;
}
