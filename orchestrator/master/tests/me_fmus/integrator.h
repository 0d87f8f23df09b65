/* An integrator y' = u with an input u (no feedthrough: y is a state). vr 0 y, 1 der(y), 2 u. */
#define MODEL_GUID "{0f4a7c52-8f0e-4d3b-a3f2-11d2c1b0e001}"
#define MODEL_NX 1
#define MODEL_NZ 0
#define MODEL_NR 3
#define MODEL_NI 0
static const unsigned STATE_VR[] = {0};
static const unsigned DER_VR[] = {1};
static void model_start(Model *m) { m->r[0] = 1.0; m->r[2] = 0.0; }
static void model_derivatives(Model *m) { m->r[1] = m->r[2]; }
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
static void model_initialize(Model *m) { (void)m; }
static void model_event(Model *m, fmi2EventInfo *info) { (void)m; (void)info; }
