"""FMPy drives our CE150 under Model Exchange and asks it for directional derivatives
(``FMU2Model.getDirectionalDerivative``): every column of the Jacobian of the state derivatives
with respect to the states and inputs equals central differences of FMPy's own
``getDerivatives`` calls, at an off-trim point."""
from __future__ import annotations

from ctypes import c_double

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model


def test_fmpy_gets_our_exact_directional_derivatives(ce150_fmu, tmp_path):
    md = read_model_description(ce150_fmu)
    assert md.modelExchange.providesDirectionalDerivative
    vr = {v.name: v.valueReference for v in md.modelVariables}
    states = [u.variable.derivative.valueReference for u in md.derivatives]
    derivatives = [u.variable.valueReference for u in md.derivatives]
    inputs = [vr[name] for name in ("u1", "u2", "d_psi", "d_phi")]
    fmu = FMU2Model(guid=md.guid, unzipDirectory=extract(ce150_fmu, str(tmp_path)),
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="ce150")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    x = np.array([0.4, -0.3, 0.35, 0.5, 0.2, 0.7, -0.2, 0.1, 0.003])
    u = [0.45, -0.1, 0.2, -0.3]
    fmu.setReal(inputs, u)

    def rates(x_now, u_now):
        n = len(x_now)
        fmu.setContinuousStates((c_double * n)(*x_now), n)
        fmu.setReal(inputs, list(u_now))
        dx = (c_double * n)()
        fmu.getDerivatives(dx, n)
        return np.array(dx)

    worst = 0.0
    for j, known in enumerate(states + inputs):
        rates(x, u)
        exact = np.array(fmu.getDirectionalDerivative(derivatives, [known], [1.0]))
        h = 1e-6
        xp, xm, up, um = x.copy(), x.copy(), list(u), list(u)
        if j < len(states):
            xp[j] += h
            xm[j] -= h
        else:
            up[j - len(states)] += h
            um[j - len(states)] -= h
        central = (rates(xp, up) - rates(xm, um)) / (2 * h)
        gap = np.abs(exact - central) / np.maximum(np.abs(exact), 1.0)
        worst = max(worst, float(gap.max()))
        assert gap.max() < 1e-6, (known, exact, central)
    print(f"CE150 through FMPy: worst relative gap to central differences {worst:.1e}")
    fmu.terminate()
    fmu.freeInstance()
