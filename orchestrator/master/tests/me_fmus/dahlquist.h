/* Dahlquist's test equation x' = -k x (the Reference FMUs' Dahlquist). vr 0 x, 1 der(x), 2 k. */
#define MODEL_GUID "{8c4e810f-3df3-4a00-8276-176fa3c9f000}"
#define MODEL_NX 1
#define MODEL_NZ 0
#define MODEL_NR 3
#define MODEL_NI 0
static const unsigned STATE_VR[] = {0};
static const unsigned DER_VR[] = {1};
static void model_start(Model *m) { m->r[0] = 1.0; m->r[2] = 1.0; }
static void model_derivatives(Model *m) { m->r[1] = -m->r[2] * m->r[0]; }
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
static void model_initialize(Model *m) { (void)m; }
static void model_event(Model *m, fmi2EventInfo *info) { (void)m; (void)info; }
