/* Van der Pol: x0' = x1, x1' = mu (1 - x0^2) x1 - x0 (the Reference FMUs' VanDerPol).
 * vr 0 x0, 1 der(x0), 2 x1, 3 der(x1), 4 mu. */
#define MODEL_GUID "{8c4e810f-3da3-4a00-8276-176fa3c9f003}"
#define MODEL_NX 2
#define MODEL_NZ 0
#define MODEL_NR 5
#define MODEL_NI 0
static const unsigned STATE_VR[] = {0, 2};
static const unsigned DER_VR[] = {1, 3};
static void model_start(Model *m) { m->r[0] = 2.0; m->r[2] = 0.0; m->r[4] = 1.0; }
static void model_derivatives(Model *m) {
    double x0 = m->r[0], x1 = m->r[2], mu = m->r[4];
    m->r[1] = x1;
    m->r[3] = mu * (1.0 - x0 * x0) * x1 - x0;
}
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
static void model_initialize(Model *m) { (void)m; }
static void model_event(Model *m, fmi2EventInfo *info) { (void)m; (void)info; }
