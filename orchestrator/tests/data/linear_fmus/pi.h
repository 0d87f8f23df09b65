/* A PI controller u = kp (r - y) + ki I, I' = r - y (direct feedthrough from r and y to u).
   vr 0 I, 1 der(I), 2 r (input), 3 y (input), 4 u (output), 5 kp, 6 ki. */
#define MODEL_GUID "{6b1f0e7a-2c44-4f0b-9d51-7a3c0f1e2b02}"
#define MODEL_NX 1
#define MODEL_NZ 0
#define MODEL_NR 7
#define MODEL_NI 0
static const unsigned STATE_VR[] = {0};
static const unsigned DER_VR[] = {1};
static void model_start(Model *m) {
    m->r[0] = 0.0; m->r[2] = 0.0; m->r[3] = 0.0; m->r[5] = 0.5; m->r[6] = 1.0;
}
static void model_derivatives(Model *m) {
    double e = m->r[2] - m->r[3];
    m->r[1] = e;
    m->r[4] = m->r[5] * e + m->r[6] * m->r[0];
}
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
static void model_initialize(Model *m) { (void)m; }
static void model_event(Model *m, fmi2EventInfo *info) { (void)m; (void)info; }
