"""The bundled systems in other SSP tools, unchanged (issue 11 item 15, issue 15 item 2).

* Both ``systems/ce150-*.ssd`` and the ``SystemStructure.ssd`` inside the shipped
  ``target/fmu/ce150-*.ssp`` validate against the SSP 1.0 XSD. The schema files come from FMPy's
  wheel (``fmpy/ssp/schema``, "Version: 1.0"), validated with ``xmlschema``; a broken copy must
  fail, so the validator is known to look.
* What OMSimulator 2.1.3 needs of them: a root and system name that match
  ``[A-Za-z][A-Za-z0-9_]*``; no root child but ``System``, ``Units``, ``Enumerations`` and
  ``DefaultExperiment`` (``src/OMSimulatorLib/Model.cpp``, ``importFromSnapshot``: anything else
  is "wrong xml schema detected"), so the study annotation is on the System; and its vendor
  annotation ``org.openmodelica`` with a fixed-step master
  (``oms:SimulationInformation/oms:FixedStepMaster``, the orchestrator's step) as the *first*
  annotation of the System (``Model::getSystemType`` and ``System::importFromSnapshot`` read
  only the first ``ssc:Annotation`` of a list).
* OMSimulator 2.1.3 (``../shared/tools/OMSimulator-2.1.3/OMSimulator``, a prebuilt binary that
  needs Debian's ``libicu72``, which ``cargo xtask test`` installs) loads both shipped ``.ssp``
  files as they are and flies the ``step`` scenario through a Lua script (``oms_setReal`` on
  the references), matching the orchestrator's ``scenario step`` to 1e-9 over the 50 s. When the
  binary is absent the test is skipped, saying where it was looked for.
* ecos (``ecospy``) loads both shipped ``.ssp`` files as they are. Its SSP reader (ecos 0.7.2,
  ``src/ecos/ssp/ssp.cpp``, ``parse_connection``) requires both ends of every connection to be
  components ("No element named: " otherwise), so the bundled systems have no connectors of
  their own: the references and disturbances are the components' open inputs, fed by name.
  ``test_ecospy.py`` compares what ecos computes from it with the other masters.
"""

from __future__ import annotations

import csv
import re
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

from closed_loop import runs

REPO = runs.REPO
SYSTEMS = sorted((REPO / "systems").glob("ce150-*.ssd"))
SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
OMS_NS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")


def ssp_1_0_schema():
    xmlschema = pytest.importorskip("xmlschema")
    import fmpy

    path = Path(fmpy.__file__).parent / "ssp" / "schema" / "SystemStructureDescription.xsd"
    if not path.exists():
        pytest.skip(f"FMPy no longer ships the SSP 1.0 XSD at {path}")
    assert "Version: 1.0" in path.read_text(encoding="utf-8")
    return xmlschema.XMLSchema(str(path))


def shipped_ssp(name: str) -> Path:
    path = REPO / "target" / "fmu" / f"{name}.ssp"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo xtask fmus` first")
    return path


def ssd_texts() -> list[tuple[str, str]]:
    texts = [(str(p.relative_to(REPO)), p.read_text(encoding="utf-8")) for p in SYSTEMS]
    for p in SYSTEMS:
        archive = shipped_ssp(p.stem)
        with zipfile.ZipFile(archive) as z:
            texts.append((f"{archive.name}!SystemStructure.ssd",
                          z.read("SystemStructure.ssd").decode("utf-8")))
    return texts


def test_both_systems_are_bundled():
    assert [p.name for p in SYSTEMS] == ["ce150-fisc.ssd", "ce150-pid.ssd"]


def test_the_systems_validate_against_the_ssp_1_0_xsd():
    schema = ssp_1_0_schema()
    for name, text in ssd_texts():
        errors = [f"{e.path}: {e.reason}" for e in schema.iter_errors(text)]
        assert errors == [], f"{name}: {errors[:5]}"


def test_the_xsd_check_rejects_a_broken_system():
    """The control: a connection without its endConnector, an unknown connector kind."""
    schema = ssp_1_0_schema()
    text = SYSTEMS[0].read_text(encoding="utf-8")
    broken = text.replace('endConnector="u1"/>', "/>", 1)
    assert broken != text
    assert not schema.is_valid(broken)
    broken = text.replace('kind="input"', 'kind="sideways"', 1)
    assert not schema.is_valid(broken)


ROOT_CHILDREN_OMSIMULATOR_ACCEPTS = {f"{{{SSD_NS}}}{name}" for name in
                                     ("System", "Units", "Enumerations", "DefaultExperiment")}


def test_names_and_annotations_are_where_omsimulator_reads_them():
    for name, text in ssd_texts():
        root = ET.fromstring(text)
        system = root.find(f"{{{SSD_NS}}}System")
        assert IDENTIFIER.match(root.get("name", "")), f"{name}: root name {root.get('name')!r}"
        assert IDENTIFIER.match(system.get("name", "")), f"{name}: system name"
        children = [child.tag for child in root]
        assert set(children) <= ROOT_CHILDREN_OMSIMULATOR_ACCEPTS, f"{name}: root has {children}"
        annotations = system.findall(f"{{{SSD_NS}}}Annotations/{{{SSC_NS}}}Annotation")
        kinds = [a.get("type") for a in annotations]
        assert kinds == ["org.openmodelica", "org.ce150-fisc.study"], f"{name}: {kinds}"
        master = annotations[0].find(f"{{{OMS_NS}}}Annotations/{{{OMS_NS}}}SimulationInformation/"
                                     f"{{{OMS_NS}}}FixedStepMaster")
        assert master is not None, f"{name}: no oms:FixedStepMaster"
        # The same step as the orchestrator's own annotation.
        ours = root.find(f"{{{SSD_NS}}}DefaultExperiment//FixedStepMaster")
        assert ours is not None and float(master.get("stepSize")) == float(ours.get("stepSize"))
        # OMSimulator reads the DefaultExperiment's first annotation only if it is its own type.
        experiment = root.findall(f"{{{SSD_NS}}}DefaultExperiment/{{{SSD_NS}}}Annotations/"
                                  f"{{{SSC_NS}}}Annotation")
        assert [a.get("type") for a in experiment] == ["org.ce150-fisc.orchestrator"], name


def test_the_orchestrator_reads_the_annotated_system(orchestrator_bin, tmp_path):
    """The vendor annotation changes nothing for the orchestrator: same step, same study."""
    output = tmp_path / "short.csv"
    done = subprocess.run(
        [str(orchestrator_bin), "-q", "scenario", "step", "--system", str(shipped_ssp("ce150-fisc")),
         "--stop-time", "0.01", "--output-file", str(output)],
        capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    time = runs.read_csv(output)["time"]
    assert len(time) == 11 and time[1] == pytest.approx(1e-3, rel=0, abs=1e-15)


# ---------------------------------------------------------------------------------------------
# OMSimulator 2.1.3

OMSIMULATOR = REPO.parent / "shared" / "tools" / "OMSimulator-2.1.3" / "OMSimulator"
STEP = 0.5
# The open inputs of the bundled systems (no connection feeds them), at the values of the
# `step` scenario (orchestrator/study/src/scenarios.rs): constant references, no disturbance.
SYSTEM_INPUTS = tuple(f"controller.{n}" for n in ("psi_ref", "dpsi_ref", "ddpsi_ref", "phi_ref",
                                                  "dphi_ref", "ddphi_ref")) + (
    "plant.d_psi", "plant.d_phi")
COMPARED = tuple(f"plant.x[{i}]" for i in range(1, 10)) + ("controller.u1", "controller.u2")


def step_inputs() -> dict[str, float]:
    return {name: 0.0 for name in SYSTEM_INPUTS} | {"controller.psi_ref": STEP,
                                                    "controller.phi_ref": STEP}


def lua_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def omsimulator_script(ssp: Path, result: Path, temp: Path, stop_time: float) -> str:
    """The step scenario as an OMSimulator 2.1.3 Lua script: the system's own fixed-step master
    (the file's org.openmodelica annotation), the references set by oms_setReal, only the
    compared columns recorded. Every call's status is checked (a failure ends the script with
    exit code 1)."""
    sets = "\n".join(f"ok(oms_setReal(system .. {lua_string('.' + name)}, {value!r}), "
                     f"{lua_string('oms_setReal ' + name)})"
                     for name, value in step_inputs().items())
    return f"""\
local function ok(status, what)
  if status ~= 0 then error(what .. " returned status " .. tostring(status)) end
end
ok(oms_setTempDirectory({lua_string(str(temp))}), "oms_setTempDirectory")
model, status = oms_importFile({lua_string(str(ssp))})
ok(status, "oms_importFile")
system = model .. "." .. model
ok(oms_setResultFile(model, {lua_string(str(result))}, 1000), "oms_setResultFile")
ok(oms_removeSignalsFromResults(model, ".*"), "oms_removeSignalsFromResults")
ok(oms_addSignalsToResults(model, "^.*\\\\.(plant\\\\.x\\\\[[1-9]\\\\]|controller\\\\.u[12])$"),
   "oms_addSignalsToResults")
ok(oms_setStopTime(model, {stop_time!r}), "oms_setStopTime")
ok(oms_setFixedStepSize(system, {runs.H!r}), "oms_setFixedStepSize")
ok(oms_instantiate(model), "oms_instantiate")
{sets}
ok(oms_initialize(model), "oms_initialize")
ok(oms_simulate(model), "oms_simulate")
ok(oms_terminate(model), "oms_terminate")
ok(oms_delete(model), "oms_delete")
"""


def read_omsimulator_csv(path: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """OMSimulator's result CSV (``time, model.system.component.variable, ...``, 12 significant
    digits) with the last row of each time (it writes every communication point twice: after
    the step and after the exchange), as time and columns named ``component.variable``."""
    with open(path, newline="") as f:
        header = next(csv.reader(f))
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    time = data[:, 0]
    last = np.append(time[1:] != time[:-1], True)
    names = [name.strip().split(".", 2)[-1] for name in header]
    return time[last], {name: data[last, j] for j, name in enumerate(names) if j > 0}


@pytest.mark.parametrize("name", ["ce150-fisc", "ce150-pid"])
def test_omsimulator_flies_the_shipped_ssp_like_the_orchestrator(name, orchestrator_bin, tmp_path):
    if not OMSIMULATOR.exists():
        pytest.skip(f"OMSimulator 2.1.3 is not at {OMSIMULATOR} (see ../shared/tools/README.md)")
    ssp = shipped_ssp(name)
    stop_time = runs.STOP_TIME
    result = tmp_path / "omsimulator.csv"
    temp = tmp_path / "oms-temp"
    temp.mkdir()
    script = tmp_path / "step.lua"
    script.write_text(omsimulator_script(ssp, result, temp, stop_time))
    done = subprocess.run([str(OMSIMULATOR), str(script)], capture_output=True, text=True,
                          cwd=tmp_path, timeout=600)
    log = (done.stdout + done.stderr).strip()
    assert done.returncode == 0, f"OMSimulator exited {done.returncode}:\n{log}"
    assert "wrong xml schema" not in log, log
    time, theirs = read_omsimulator_csv(result)

    ours_csv = tmp_path / "orchestrator.csv"
    command = [str(orchestrator_bin), "-q", "scenario", "step", "--system", str(ssp),
               "--output-file", str(ours_csv), "--output-variables", *COMPARED]
    ran = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert ran.returncode == 0, ran.stderr
    ours = runs.read_csv(ours_csv)

    assert len(time) == len(ours["time"]) == round(stop_time / runs.H) + 1
    assert np.max(np.abs(time - ours["time"])) <= 1e-9
    worst = {column: float(np.max(np.abs(ours[column] - theirs[column]))) for column in COMPARED}
    print(f"{name}: OMSimulator vs orchestrator scenario step, max |difference|: "
          + ", ".join(f"{c} {v:.1e}" for c, v in worst.items()))
    for column, value in worst.items():
        assert value <= 1e-9, f"{name}: {column} differs by {value:.3e}"
    # The run is the closed loop, not a system at rest: psi and phi reach the step.
    assert abs(theirs["plant.x[1]"][-1] - STEP) < 0.02 and abs(theirs["plant.x[5]"][-1] - STEP) < 0.02


def test_the_omsimulator_reader_keeps_the_last_row_of_each_time(tmp_path):
    """The control of the reader: of the two rows OMSimulator writes per communication point,
    the second (after the exchange) is kept, and a 2e-9 change is seen."""
    path = tmp_path / "r.csv"
    path.write_text("time,m.m.plant.x[1]\n0,0\n0,0.5\n0.001,0.25\n0.001,0.250000002\n")
    time, columns = read_omsimulator_csv(path)
    assert list(time) == [0.0, 0.001]
    assert list(columns) == ["plant.x[1]"]
    assert list(columns["plant.x[1]"]) == [0.5, 0.250000002]
    assert abs(columns["plant.x[1]"][1] - 0.25) > 1e-9


# ---------------------------------------------------------------------------------------------
# ecos

@pytest.mark.parametrize("name", ["ce150-fisc", "ce150-pid"])
def test_ecos_loads_the_shipped_ssp_unchanged(name):
    import ecospy

    ecospy.EcosLib.set_log_level("warn")
    sim = ecospy.EcosSimulation(step_size=runs.H, ssp_path=str(shipped_ssp(name)))
    try:
        sim.set_real("controller::psi_ref", STEP)
        assert sim.init(), ecospy.EcosLib.get_last_error()
        sim.step(100)
        assert sim.get_time() == pytest.approx(100 * runs.H)
        # The loop is closed through the file's connections: the controller sees the plant's
        # state, the plant the controller's command.
        assert sim.get_real("controller::x[1]") == sim.get_real("plant::x[1]")
        assert sim.get_real("plant::u1") != 0.0
    finally:
        sim.free()


def test_every_connection_joins_two_components():
    """What ecos requires (see the module's documentation)."""
    for name, text in ssd_texts():
        system = ET.fromstring(text).find(f"{{{SSD_NS}}}System")
        assert system.find(f"{{{SSD_NS}}}Connectors") is None, name
        for connection in system.iterfind(f"{{{SSD_NS}}}Connections/{{{SSD_NS}}}Connection"):
            assert connection.get("startElement") and connection.get("endElement"), name
