/*
 * Stopper3: the smallest FMI 3.0 co-simulation FMU that uses the standard's own stop, for
 * the master's tests. Its output y is its time; the step that reaches the parameter t_stop
 * ends there and sets fmi3DoStep's terminateSimulation (lastSuccessfulTime = t_stop, y frozen
 * at t_stop); a later step is refused.
 *
 * Value references: 1 t_stop (parameter, s), 2 y (output, s). Only what fmpy's FMU3Slave
 * calls for co-simulation is implemented; every other fmi3 function is exported as a stub
 * that returns fmi3Error (fmpy binds them all when it loads the library).
 */
#include <stdlib.h>
#include <string.h>

#include "fmi3PlatformTypes.h"

typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String,
                                       fmi3String);

typedef struct {
    double time, t_stop, y;
    int stopped;
} Stopper;

const char *fmi3GetVersion(void) { return "3.0"; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String res,
                                         fmi3Boolean visible, fmi3Boolean logging,
                                         fmi3Boolean eventMode, fmi3Boolean early,
                                         const fmi3ValueReference req[], size_t nreq,
                                         fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback log, void *update) {
    Stopper *s;
    (void)name; (void)res; (void)visible; (void)logging; (void)eventMode; (void)early;
    (void)req; (void)nreq; (void)env; (void)log; (void)update;
    if (!token || strcmp(token, "{7c1d9e52-stopper3}") != 0) return NULL;
    s = (Stopper *)calloc(1, sizeof(Stopper));
    if (s) s->t_stop = 1.0;
    return s;
}

void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String k[]) {
    (void)c; (void)on; (void)n; (void)k; return fmi3OK;
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDefined, fmi3Float64 tol,
                                       fmi3Float64 t0, fmi3Boolean stopDefined, fmi3Float64 t1) {
    Stopper *s = (Stopper *)c;
    (void)tolDefined; (void)tol; (void)stopDefined; (void)t1;
    s->time = s->y = t0;
    s->stopped = 0;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { (void)c; return fmi3OK; }
fmi3Status fmi3EnterStepMode(fmi3Instance c) { (void)c; return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { (void)c; return fmi3OK; }

fmi3Status fmi3Reset(fmi3Instance c) {
    Stopper *s = (Stopper *)c;
    s->time = s->y = 0.0; s->t_stop = 1.0; s->stopped = 0;
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          fmi3Float64 v[], size_t nv) {
    Stopper *s = (Stopper *)c;
    size_t k;
    (void)nv;
    for (k = 0; k < n; k++) {
        if (vr[k] == 1) v[k] = s->t_stop;
        else if (vr[k] == 2) v[k] = s->y;
        else return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          const fmi3Float64 v[], size_t nv) {
    Stopper *s = (Stopper *)c;
    size_t k;
    (void)nv;
    for (k = 0; k < n; k++) {
        if (vr[k] != 1) return fmi3Error;
        s->t_stop = v[k];
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetPrior,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    Stopper *s = (Stopper *)c;
    (void)noSetPrior;
    *eventHandlingNeeded = fmi3False;
    *earlyReturn = fmi3False;
    *terminateSimulation = fmi3False;
    if (s->stopped) { *lastSuccessfulTime = s->time; return fmi3Error; }
    if (t + h >= s->t_stop) {
        s->time = s->y = s->t_stop;
        s->stopped = 1;
        *terminateSimulation = fmi3True;
    } else {
        s->time = s->y = t + h;
    }
    *lastSuccessfulTime = s->time;
    return fmi3OK;
}

#define STUB(name) int name(void) { return fmi3Error; }
STUB(fmi3ActivateModelPartition)
STUB(fmi3CompletedIntegratorStep)
STUB(fmi3DeserializeFMUState)
STUB(fmi3EnterConfigurationMode)
STUB(fmi3EnterContinuousTimeMode)
STUB(fmi3EnterEventMode)
STUB(fmi3EvaluateDiscreteStates)
STUB(fmi3ExitConfigurationMode)
STUB(fmi3FreeFMUState)
STUB(fmi3GetAdjointDerivative)
STUB(fmi3GetBinary)
STUB(fmi3GetBoolean)
STUB(fmi3GetClock)
STUB(fmi3GetContinuousStateDerivatives)
STUB(fmi3GetContinuousStates)
STUB(fmi3GetDirectionalDerivative)
STUB(fmi3GetEventIndicators)
STUB(fmi3GetFMUState)
STUB(fmi3GetFloat32)
STUB(fmi3GetInt16)
STUB(fmi3GetInt32)
STUB(fmi3GetInt64)
STUB(fmi3GetInt8)
STUB(fmi3GetIntervalDecimal)
STUB(fmi3GetIntervalFraction)
STUB(fmi3GetNominalsOfContinuousStates)
STUB(fmi3GetNumberOfContinuousStates)
STUB(fmi3GetNumberOfEventIndicators)
STUB(fmi3GetNumberOfVariableDependencies)
STUB(fmi3GetOutputDerivatives)
STUB(fmi3GetShiftDecimal)
STUB(fmi3GetShiftFraction)
STUB(fmi3GetString)
STUB(fmi3GetUInt16)
STUB(fmi3GetUInt32)
STUB(fmi3GetUInt64)
STUB(fmi3GetUInt8)
STUB(fmi3GetVariableDependencies)
STUB(fmi3InstantiateModelExchange)
STUB(fmi3InstantiateScheduledExecution)
STUB(fmi3SerializeFMUState)
STUB(fmi3SerializedFMUStateSize)
STUB(fmi3SetBinary)
STUB(fmi3SetBoolean)
STUB(fmi3SetClock)
STUB(fmi3SetContinuousStates)
STUB(fmi3SetFMUState)
STUB(fmi3SetFloat32)
STUB(fmi3SetInt16)
STUB(fmi3SetInt32)
STUB(fmi3SetInt64)
STUB(fmi3SetInt8)
STUB(fmi3SetIntervalDecimal)
STUB(fmi3SetIntervalFraction)
STUB(fmi3SetShiftDecimal)
STUB(fmi3SetShiftFraction)
STUB(fmi3SetString)
STUB(fmi3SetTime)
STUB(fmi3SetUInt16)
STUB(fmi3SetUInt32)
STUB(fmi3SetUInt64)
STUB(fmi3SetUInt8)
STUB(fmi3UpdateDiscreteStates)
