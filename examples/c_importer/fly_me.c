/*
 * fly_me: a Model Exchange importer in plain C, with its own integrator: the stand-in for a
 * non-Python tool that runs EntryPlantC's FMI 2.0 Model Exchange interface.
 *
 * It loads the unpacked FMU with dlopen, instantiates it for Model Exchange, initializes it,
 * holds the bank input and integrates the continuous states with classical RK4 at a fixed
 * step h (calling fmi2SetTime, fmi2SetContinuousStates, fmi2GetDerivatives). After each step
 * it reads the event indicators; when one has fallen through 0 it locates the crossing by
 * bisection on the length of the last step (to 1e-12 s), enters event mode, calls
 * fmi2NewDiscreteStates and stops if the FMU asks to terminate.
 *
 *   fly_me PLANT_DIR [bank_deg] [h]
 *
 * prints the event time, the states and flight_end at the event (one "name value" line
 * each, %.17g) and the number of derivative evaluations. Needs libc, libm and libdl only.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define NX 6
#define NZ 3

static void die(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "fly_me: ");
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

static int attribute(const char *p, const char *attr, char *out, size_t n) {
    char key[64];
    const char *end = p ? strchr(p, '>') : NULL, *a, *q;
    if (!p) return 0;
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

static fmi2ValueReference vr_of(const char *xml, const char *name) {
    const char *p = xml;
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

static void *sym(void *lib, const char *name) {
    void *s = dlsym(lib, name);
    if (!s) die("%s: %s", name, dlerror());
    return s;
}

static fmi2SetTimeTYPE *set_time;
static fmi2SetContinuousStatesTYPE *set_states;
static fmi2GetDerivativesTYPE *get_derivatives;
static fmi2GetEventIndicatorsTYPE *get_indicators;
static long n_rhs;

#define CHECK(call, what) do { if ((call) > fmi2Warning) die("%s failed", what); } while (0)

static void rhs(fmi2Component c, double t, const double *x, double *dx) {
    CHECK(set_time(c, t), "fmi2SetTime");
    CHECK(set_states(c, x, NX), "fmi2SetContinuousStates");
    CHECK(get_derivatives(c, dx, NX), "fmi2GetDerivatives");
    n_rhs++;
}

/* one classical RK4 step of length h from (t, x) */
static void rk4(fmi2Component c, double t, const double *x, double h, double *out) {
    double k1[NX], k2[NX], k3[NX], k4[NX], y[NX];
    int i;
    rhs(c, t, x, k1);
    for (i = 0; i < NX; i++) y[i] = x[i] + 0.5 * h * k1[i];
    rhs(c, t + 0.5 * h, y, k2);
    for (i = 0; i < NX; i++) y[i] = x[i] + 0.5 * h * k2[i];
    rhs(c, t + 0.5 * h, y, k3);
    for (i = 0; i < NX; i++) y[i] = x[i] + h * k3[i];
    rhs(c, t + h, y, k4);
    for (i = 0; i < NX; i++) out[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
}

/* the event indicators at (t, x) */
static void indicators(fmi2Component c, double t, const double *x, double *z) {
    CHECK(set_time(c, t), "fmi2SetTime");
    CHECK(set_states(c, x, NX), "fmi2SetContinuousStates");
    CHECK(get_indicators(c, z, NZ), "fmi2GetEventIndicators");
}

static int crossed(const double *z0, const double *z1) {
    int i;
    for (i = 0; i < NZ; i++)
        if (z0[i] > 0.0 && z1[i] <= 0.0) return 1;
    return 0;
}

int main(int argc, char **argv) {
    const char *dir;
    char path[4096], id[256], guid[256], uri[4200], *xml;
    const char *names[NX] = {"r", "longitude", "latitude", "speed", "gamma", "chi"};
    double bank = 50.0, h = 0.01, t, x[NX], x1[NX], z0[NZ], z1[NZ];
    long k;
    int i;
    void *lib;
    fmi2Component c;
    fmi2EventInfo info;
    fmi2Integer flight_end;
    fmi2ValueReference vr_bank, vr_end;
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    if (argc < 2) die("usage: fly_me PLANT_DIR [bank_deg] [h]");
    dir = argv[1];
    if (argc > 2) bank = atof(argv[2]);
    if (argc > 3) h = atof(argv[3]);
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    xml = read_file(path);
    if (!attribute(strstr(xml, "<fmiModelDescription"), "guid", guid, sizeof guid))
        die("%s: no guid", path);
    if (!attribute(strstr(xml, "<ModelExchange"), "modelIdentifier", id, sizeof id))
        die("%s: no Model Exchange interface", path);
    vr_bank = vr_of(xml, "bank_cmd_deg");
    vr_end = vr_of(xml, "flight_end");
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
    lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) die("dlopen %s: %s", path, dlerror());
    set_time = (fmi2SetTimeTYPE *)sym(lib, "fmi2SetTime");
    set_states = (fmi2SetContinuousStatesTYPE *)sym(lib, "fmi2SetContinuousStates");
    get_derivatives = (fmi2GetDerivativesTYPE *)sym(lib, "fmi2GetDerivatives");
    get_indicators = (fmi2GetEventIndicatorsTYPE *)sym(lib, "fmi2GetEventIndicators");
    snprintf(uri, sizeof uri, "file://%s/resources", dir);
    c = ((fmi2InstantiateTYPE *)sym(lib, "fmi2Instantiate"))(
        "plant", fmi2ModelExchange, guid, uri, &cb, fmi2False, fmi2False);
    if (!c) die("fmi2Instantiate (Model Exchange) failed");
    CHECK(((fmi2SetupExperimentTYPE *)sym(lib, "fmi2SetupExperiment"))(
        c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
    CHECK(((fmi2EnterInitializationModeTYPE *)sym(lib, "fmi2EnterInitializationMode"))(c),
          "fmi2EnterInitializationMode");
    CHECK(((fmi2ExitInitializationModeTYPE *)sym(lib, "fmi2ExitInitializationMode"))(c),
          "fmi2ExitInitializationMode");
    CHECK(((fmi2SetRealTYPE *)sym(lib, "fmi2SetReal"))(c, &vr_bank, 1, &bank), "fmi2SetReal");
    CHECK(((fmi2NewDiscreteStatesTYPE *)sym(lib, "fmi2NewDiscreteStates"))(c, &info),
          "fmi2NewDiscreteStates");
    CHECK(((fmi2EnterContinuousTimeModeTYPE *)sym(lib, "fmi2EnterContinuousTimeMode"))(c),
          "fmi2EnterContinuousTimeMode");
    CHECK(((fmi2GetContinuousStatesTYPE *)sym(lib, "fmi2GetContinuousStates"))(c, x, NX),
          "fmi2GetContinuousStates");
    indicators(c, 0.0, x, z0);
    for (k = 0;; k++) {
        t = k * h; /* time from the step counter */
        if (t > 2000.0) die("no event before t = 2000 s");
        rk4(c, t, x, h, x1);
        indicators(c, t + h, x1, z1);
        if (crossed(z0, z1)) { /* bisect the length of this step */
            double lo = 0.0, hi = h, mid, xm[NX], zm[NZ];
            while (hi - lo > 1e-12) {
                mid = 0.5 * (lo + hi);
                rk4(c, t, x, mid, xm);
                indicators(c, t + mid, xm, zm);
                if (crossed(z0, zm)) hi = mid;
                else lo = mid;
            }
            rk4(c, t, x, hi, x1);
            indicators(c, t + hi, x1, z1);
            t += hi;
            break;
        }
        memcpy(x, x1, sizeof x);
        memcpy(z0, z1, sizeof z0);
    }
    CHECK(((fmi2EnterEventModeTYPE *)sym(lib, "fmi2EnterEventMode"))(c), "fmi2EnterEventMode");
    CHECK(((fmi2NewDiscreteStatesTYPE *)sym(lib, "fmi2NewDiscreteStates"))(c, &info),
          "fmi2NewDiscreteStates");
    CHECK(((fmi2GetIntegerTYPE *)sym(lib, "fmi2GetInteger"))(c, &vr_end, 1, &flight_end),
          "fmi2GetInteger");
    printf("t_event %.17g\n", t);
    for (i = 0; i < NX; i++) printf("%s %.17g\n", names[i], x1[i]);
    printf("flight_end %d\nterminate %d\nrhs_evaluations %ld\n", (int)flight_end,
           (int)info.terminateSimulation, n_rhs);
    CHECK(((fmi2TerminateTYPE *)sym(lib, "fmi2Terminate"))(c), "fmi2Terminate");
    ((fmi2FreeInstanceTYPE *)sym(lib, "fmi2FreeInstance"))(c);
    free(xml);
    dlclose(lib);
    return 0;
}
