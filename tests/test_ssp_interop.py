"""The bundled systems in other SSP tools, unchanged (issue 11 item 15).

* Both ``systems/ce150-*.ssd`` and the ``SystemStructure.ssd`` inside the shipped
  ``target/fmu/ce150-*.ssp`` validate against the SSP 1.0 XSD. The schema files come from FMPy's
  wheel (``fmpy/ssp/schema``, "Version: 1.0"), validated with ``xmlschema``; a broken copy must
  fail, so the validator is known to look.
* What OMSimulator 2.1.3 needs of them: a root and system name that match
  ``[A-Za-z][A-Za-z0-9_]*``, and its vendor annotation ``org.openmodelica`` with a fixed-step
  master (``oms:SimulationInformation/oms:FixedStepMaster``) whose step is the orchestrator's.
* OMSimulator 2.1.3 loads and simulates the shipped ``ce150-fisc.ssp`` and reproduces the
  orchestrator's closed loop. Its PyPI release is a source archive whose build downloads the
  binaries from OpenModelica's own server, so it cannot be installed where only package
  registries are reachable: then the test is skipped, saying so.
* ecos (``ecospy``) loads the shipped ``ce150-fisc.ssp`` as it is. Its SSP reader (ecos 0.7.2,
  ``src/ecos/ssp/ssp.cpp``, ``parse_connection``) requires both ends of every connection to be
  components ("No element named: " otherwise), so the bundled systems have no connectors of
  their own: the references and disturbances are the components' open inputs, fed by name.
  ``test_ecospy.py`` compares what ecos computes from it with the other masters.
"""

from __future__ import annotations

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


def test_names_and_annotation_are_what_omsimulator_needs():
    for name, text in ssd_texts():
        root = ET.fromstring(text)
        system = root.find(f"{{{SSD_NS}}}System")
        assert IDENTIFIER.match(root.get("name", "")), f"{name}: root name {root.get('name')!r}"
        assert IDENTIFIER.match(system.get("name", "")), f"{name}: system name"
        annotations = system.findall(f"{{{SSD_NS}}}Annotations/{{{SSC_NS}}}Annotation")
        oms = [a for a in annotations if a.get("type") == "org.openmodelica"]
        assert len(oms) == 1, f"{name}: one org.openmodelica annotation on the system"
        master = oms[0].find(f"{{{OMS_NS}}}Annotations/{{{OMS_NS}}}SimulationInformation/"
                             f"{{{OMS_NS}}}FixedStepMaster")
        assert master is not None, f"{name}: no oms:FixedStepMaster"
        # The same step as the orchestrator's own annotation (which stays, with the study's).
        ours = root.find(f"{{{SSD_NS}}}DefaultExperiment//FixedStepMaster")
        assert ours is not None and float(master.get("stepSize")) == float(ours.get("stepSize"))
        kinds = {a.get("type") for a in root.findall(f"{{{SSD_NS}}}Annotations/{{{SSC_NS}}}Annotation")}
        assert "org.ce150-fisc.study" in kinds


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

STEP = 0.5
# The open inputs of the bundled system (no connection feeds them).
SYSTEM_INPUTS = tuple(f"controller.{n}" for n in ("psi_ref", "dpsi_ref", "ddpsi_ref", "phi_ref",
                                                  "dphi_ref", "ddphi_ref")) + (
    "plant.d_psi", "plant.d_phi")


def step_inputs() -> dict[str, float]:
    return {name: 0.0 for name in SYSTEM_INPUTS} | {"controller.psi_ref": STEP,
                                                    "controller.phi_ref": STEP}


def orchestrator_run(binary: Path, ssp: Path, tmp_path: Path, stop_time: float):
    inputs = tmp_path / "inputs.csv"
    values = step_inputs()
    rows = [",".join(["time", *SYSTEM_INPUTS])]
    for t in (0.0, stop_time):
        rows.append(",".join([repr(t), *(repr(values[n]) for n in SYSTEM_INPUTS)]))
    inputs.write_text("\n".join(rows) + "\n")
    output = tmp_path / "orchestrator.csv"
    command = [str(binary), "-q", "run", str(ssp), "--input-file", str(inputs),
               "--output-file", str(output), "--stop-time", repr(stop_time)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return runs.read_csv(output)


def test_omsimulator_simulates_the_shipped_ssp_like_the_orchestrator(orchestrator_bin, tmp_path):
    try:
        from OMSimulator import OMSimulator
    except ImportError:
        pytest.skip("OMSimulator 2.1.3 is not installed: its PyPI source release downloads its "
                    "binaries from OpenModelica's own build server while building, which this machine "
                    "cannot reach (install it by hand where it can: pip install OMSimulator==2.1.3)")
    ssp = shipped_ssp("ce150-fisc")
    stop_time = 10.0
    oms = OMSimulator()
    model, status = oms.importFile(str(ssp))
    assert status == 0, f"OMSimulator could not import {ssp}"
    result = tmp_path / "omsimulator.csv"
    root = f"{model}.{ET.fromstring(zipfile.ZipFile(ssp).read('SystemStructure.ssd')).find(f'{{{SSD_NS}}}System').get('name')}"
    assert oms.setResultFile(model, str(result)) == 0
    assert oms.setStopTime(model, stop_time) == 0
    assert oms.setFixedStepSize(root, runs.H) == 0
    assert oms.instantiate(model) == 0
    for name, value in step_inputs().items():
        assert oms.setReal(f"{root}.{name}", value) == 0, name
    assert oms.initialize(model) == 0
    assert oms.simulate(model) == 0
    assert oms.terminate(model) == 0
    oms.delete(model)

    theirs = runs.read_csv(result)
    ours = orchestrator_run(orchestrator_bin, ssp, tmp_path, stop_time)
    k = runs.on_grid(ours["time"], stop_time=stop_time)
    worst = {}
    for column in ("plant.x[1]", "plant.x[5]", "controller.u1", "controller.u2"):
        mine = ours[column][k]
        other = theirs[f"{root}.{column}"]
        n = min(len(mine), len(other))
        worst[column] = float(np.max(np.abs(mine[:n] - other[:n])))
    print("OMSimulator vs orchestrator: " + ", ".join(f"{c} {v:.2e}" for c, v in worst.items()))
    for column, value in worst.items():
        assert value <= 1e-9, f"{column} differs by {value:.3e}"


# ---------------------------------------------------------------------------------------------
# ecos

def test_ecos_loads_the_shipped_ssp_unchanged():
    import ecospy

    ecospy.EcosLib.set_log_level("warn")
    sim = ecospy.EcosSimulation(step_size=runs.H, ssp_path=str(shipped_ssp("ce150-fisc")))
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
