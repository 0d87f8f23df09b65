"""The packaged FMUs as other tools see them: FMPy's validator (XSD and semantic rules) finds
no problem, the archive has the standard layout, and the documentation generated from the
declarations is there and names every variable."""
from __future__ import annotations

import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

FMUS = ["ce150_fmu", "fisc_fmu", "pid_fmu"]


@pytest.mark.parametrize("fixture", FMUS)
def test_fmpy_validate_reports_no_problems(fixture, request):
    path = request.getfixturevalue(fixture)
    problems = validate_fmu(path)
    assert problems == [], "\n".join(problems)


@pytest.mark.parametrize("fixture, identifier",
                         [("ce150_fmu", "CE150"), ("fisc_fmu", "FISC"), ("pid_fmu", "PID")])
def test_archive_layout_and_documentation(fixture, identifier, request):
    path = request.getfixturevalue(fixture)
    with zipfile.ZipFile(path) as archive:
        names = set(archive.namelist())
        assert "modelDescription.xml" in names
        assert f"binaries/linux64/{identifier}.so" in names
        assert "documentation/index.html" in names
        html = archive.read("documentation/index.html").decode("utf-8")
    md = read_model_description(path)
    assert md.coSimulation.modelIdentifier == identifier
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    # Exact directional derivatives, for every interface of the three.
    assert md.coSimulation.providesDirectionalDerivative
    if md.modelExchange is not None:
        assert md.modelExchange.providesDirectionalDerivative
    assert float(md.defaultExperiment.stopTime) == 50
    assert float(md.defaultExperiment.stepSize) == 0.001
    for variable in md.modelVariables:
        assert f"<code>{variable.name}</code>" in html, variable.name
    assert md.guid in html


def test_controller_ships_its_presets_and_enumeration(fisc_fmu):
    with zipfile.ZipFile(fisc_fmu) as archive:
        names = set(archive.namelist())
        robust = archive.read("resources/robust.ssv").decode("utf-8")
    assert {"resources/paper.ssv", "resources/robust.ssv"} <= names
    assert 'name="W_h"' in robust and 'name="u2_min"' in robust
    md = read_model_description(fisc_fmu)
    switching = next(v for v in md.modelVariables if v.name == "switching")
    assert switching.type == "Enumeration"
    items = {item.name: int(item.value) for item in switching.declaredType.items}
    assert items == {"takagi_sugeno": 1, "mamdani": 2, "sign": 3}
    # Direct feedthrough declared: u1 depends on the elevation states and references.
    u1 = next(v for v in md.outputs if v.variable.name == "u1")
    depends = {d.name for d in u1.dependencies}
    assert {"x[1]", "x[2]", "x[3]", "x[4]", "psi_ref"} <= depends
    assert not depends & {"x[5]", "phi_ref"}


def test_pid_ships_its_presets_and_declares_its_feedthrough(pid_fmu, fisc_fmu):
    with zipfile.ZipFile(pid_fmu) as archive:
        names = set(archive.namelist())
        robust = archive.read("resources/robust.ssv").decode("utf-8")
    assert {"resources/paper.ssv", "resources/robust.ssv"} <= names
    assert 'name="u2_min"' in robust and 'value="-0.4455"' in robust
    md = read_model_description(pid_fmu)
    fisc = read_model_description(fisc_fmu)
    # The FISC's variable contract: its inputs, and its main outputs u1, u2.
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    assert inputs == [v.name for v in fisc.modelVariables if v.causality == "input"]
    outputs = {v.variable.name: {d.name for d in v.dependencies} for v in md.outputs}
    assert outputs["u1"] == {"x[1]", "x[2]", "psi_ref"}
    assert outputs["u2"] == {"x[5]", "x[6]", "phi_ref"}
    assert outputs["int_e_psi"] == set() and outputs["int_e_phi"] == set()
    fixed = {v.name for v in md.modelVariables if v.causality == "parameter"
             and v.variability == "fixed"}
    assert fixed == {"Kp_psi", "Ti_psi", "Td_psi", "Kp_phi", "Ti_phi", "Td_phi"}


def test_plant_outputs_have_no_feedthrough(ce150_fmu):
    md = read_model_description(ce150_fmu)
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    # Each output depends on one state (itself, or x[1] for psi and x[5] for phi), on no input.
    for output in md.outputs:
        assert len(output.dependencies) == 1 and not {d.name for d in output.dependencies} & inputs
        assert output.dependenciesKind == ["constant"]
    states = {u.variable.derivative.name for u in md.derivatives}
    depends = {o.variable.name: o.dependencies[0].name for o in md.outputs}
    assert depends["psi"] == "x[1]" and depends["phi"] == "x[5]"
    assert all(depends[s] == s for s in states)
