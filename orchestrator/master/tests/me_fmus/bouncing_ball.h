/* The bouncing ball (the Reference FMUs' BouncingBall): h' = v, v' = g; when h reaches 0 falling,
 * v <- -e v, and below v_min the ball rests. vr 0 h, 1 der(h), 2 v, 3 der(v), 4 g, 5 e,
 * 6 v_min. aux[0] = 1 once the ball rests. */
#define MODEL_GUID "{1aeb6dd8-6cb6-4d50-9d92-3d5f6a1e2c01}"
#define MODEL_NX 2
#define MODEL_NZ 1
#define MODEL_NR 7
#define MODEL_NI 0
static const unsigned STATE_VR[] = {0, 2};
static const unsigned DER_VR[] = {1, 3};
static void model_start(Model *m) {
    m->r[0] = 1.0; m->r[2] = 0.0; m->r[4] = -9.81; m->r[5] = 0.7; m->r[6] = 0.1;
    m->aux[0] = 0.0;
}
static void model_derivatives(Model *m) {
    int resting = m->aux[0] != 0.0;
    m->r[1] = resting ? 0.0 : m->r[2];
    m->r[3] = resting ? 0.0 : m->r[4];
}
/* The height, except at rest (then no more events). */
static void model_indicators(Model *m, double *z) { z[0] = m->aux[0] != 0.0 ? 1.0 : m->r[0]; }
static void model_initialize(Model *m) { (void)m; }
static void model_event(Model *m, fmi2EventInfo *info) {
    if (m->aux[0] == 0.0 && m->r[0] <= 0.0 && m->r[2] < 0.0) {
        m->r[2] = -m->r[5] * m->r[2];
        /* Just above the floor, so that the indicator is back in its domain h > 0. */
        m->r[0] = DBL_MIN;
        if (m->r[2] < m->r[6]) {
            m->aux[0] = 1.0;
            m->r[0] = 0.0;
            m->r[2] = 0.0;
        }
        info->valuesOfContinuousStatesChanged = 1;
    }
}
