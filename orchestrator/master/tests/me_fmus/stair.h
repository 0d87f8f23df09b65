/* A stair (the Reference FMUs' Stair): the Integer counter starts at 1 and counts up by one at
 * each time event, every second; when it reaches counter_max the FMU asks to terminate.
 * Integer vr 0 counter, 1 counter_max, 2 stuck (1: a faulty FMU whose next event time never
 * advances, for the master's guard against a run that would hang). No continuous state. */
#define MODEL_GUID "{6a9b1f3e-2f7c-4c4a-9c77-5b1d3e8a4a10}"
#define MODEL_NX 0
#define MODEL_NZ 0
#define MODEL_NR 0
#define MODEL_NI 3
static const unsigned STATE_VR[] = {0};
static const unsigned DER_VR[] = {0};
static void model_start(Model *m) { m->i[0] = 1; m->i[1] = 1000; m->i[2] = 0; }
static void model_derivatives(Model *m) { (void)m; }
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
static void model_initialize(Model *m) {
    m->next_event_defined = 1;
    m->next_event_time = floor(m->time) + 1.0;
}
static void model_event(Model *m, fmi2EventInfo *info) {
    (void)info;
    if (m->next_event_defined && m->time >= m->next_event_time) {
        m->i[0] += 1;
        if (!m->i[2]) m->next_event_time += 1.0;
        if (m->i[0] >= m->i[1]) m->terminate = 1;
    }
}
