/* A second-order plant y'' + 2 zeta w y' + w^2 y = k w^2 u, with y = x1 (a state) and x2 = y'.
   vr 0 x1 (output y), 1 x2, 2 der(x1), 3 der(x2), 4 u (input), 5 w, 6 zeta, 7 k. */
#define MODEL_GUID "{6b1f0e7a-2c44-4f0b-9d51-7a3c0f1e2b01}"
#define MODEL_NX 2
#define MODEL_NZ 0
#define MODEL_NR 8
#define MODEL_NI 0
static const unsigned STATE_VR[] = {0, 1};
static const unsigned DER_VR[] = {2, 3};
static void model_start(Model *m) {
    m->r[0] = 0.0; m->r[1] = 0.0; m->r[4] = 0.0; m->r[5] = 1.0; m->r[6] = 0.5; m->r[7] = 1.0;
}
static void model_derivatives(Model *m) {
    double w = m->r[5], zeta = m->r[6], k = m->r[7];
    m->r[2] = m->r[1];
    m->r[3] = -w * w * m->r[0] - 2.0 * zeta * w * m->r[1] + k * w * w * m->r[4];
}
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
static void model_initialize(Model *m) { (void)m; }
static void model_event(Model *m, fmi2EventInfo *info) { (void)m; (void)info; }
