"""A small Co-Simulation FMU for testing the orchestrator's importer against a third-party binary.

Built with pythonfmu (`build.sh` beside this file). Its behaviour is simple enough for a test to
predict every output exactly:

- `x` (Real output, continuous): explicit Euler integral of `gain * u` while `enabled`;
  `x(t + h) = x(t) + gain * u * h`.
- `steps` (Integer output, discrete): `steps += increment` on every successful step.
- `above` (Boolean output, discrete): `x > limit`. Crossing upwards logs a warning.
- `summary` (String output, discrete): `f"{label}:{steps}"`.
- `fail_at` (Real parameter): when >= 0, a step that would end after `fail_at` fails: with
  `fail_mode` 1 do_step returns False (the FMU reports the failure), with `fail_mode` 2 it raises
  (pythonfmu reports the exception as fmi2Fatal and logs it).

Beware: pythonfmu 0.7.0 passes a log message to the host's logger as the printf *format*, so a
`%` in a message makes the host read arguments that do not exist (FMPy and the orchestrator both
crash on it). The messages below contain no `%`.
"""
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status


class ImporterProbe(Fmi2Slave):
    author = "orchestrator tests"
    description = "Importer probe: Real/Integer/Boolean/String variables, parameters, discrete outputs"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # Parameters.
        self.gain = 2.0
        self.limit = 1.0
        self.increment = 1
        self.label = "probe"
        self.fail_at = -1.0
        self.fail_mode = 1
        # Inputs.
        self.u = 0.0
        self.enabled = True
        # Outputs.
        self.x = 0.0
        self.steps = 0
        self.above = False
        self.summary = "probe:0"

        fixed = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        tunable = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable)
        discrete_out = dict(causality=Fmi2Causality.output, variability=Fmi2Variability.discrete)
        self.register_variable(Real("gain", description="gain on u", **fixed))
        self.register_variable(Real("limit", description="threshold of `above`", **tunable))
        self.register_variable(Integer("increment", description="added to steps per step", **tunable))
        self.register_variable(String("label", description="prefix of summary", **tunable))
        self.register_variable(Real("fail_at", description="fail steps ending after this time (< 0: never)", **tunable))
        self.register_variable(Integer("fail_mode", description="1: do_step returns False, 2: raise", **tunable))
        self.register_variable(Real("u", causality=Fmi2Causality.input, variability=Fmi2Variability.continuous))
        self.register_variable(Boolean("enabled", causality=Fmi2Causality.input, variability=Fmi2Variability.discrete))
        self.register_variable(Real("x", causality=Fmi2Causality.output, variability=Fmi2Variability.continuous))
        self.register_variable(Integer("steps", **discrete_out))
        self.register_variable(Boolean("above", **discrete_out))
        self.register_variable(String("summary", **discrete_out))

    def do_step(self, current_time, step_size):
        if self.fail_at >= 0.0 and current_time + step_size > self.fail_at:
            if self.fail_mode == 2:
                raise RuntimeError(f"probe raised as asked at t={current_time}")
            self.log(f"probe fails as asked at t={current_time}", Fmi2Status.error)
            return False
        if self.enabled:
            self.x += self.gain * self.u * step_size
        self.steps += self.increment
        was_above = self.above
        self.above = self.x > self.limit
        if self.above and not was_above:
            self.log(f"x={self.x} crossed limit={self.limit} at t={current_time + step_size}", Fmi2Status.warning)
        self.summary = f"{self.label}:{self.steps}"
        return True
