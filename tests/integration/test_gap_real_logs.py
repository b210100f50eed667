"""Real-log plumbing on synthetic flights: the water surface estimated on logs shifted by random
offsets in z; a PX4 v1.8-layout ULog (PWM outputs, raw gyro, the tilt on a channel) diagnosed
end to end; the calibrated FMU it writes flies the held-out windows with the error the JSON's
``gap.after`` promises.
"""

from __future__ import annotations

import json
import math
import zipfile
import xml.etree.ElementTree as ET
from dataclasses import replace

import numpy as np
import pytest

from analysis.gap.errors import SurfaceError

from analysis.cli import main
from analysis.gap.log.synth import synth
from model.parameters import TABLE, Parameters
from px4_layouts import write_px4

#: (effect, seed) of the shifted logs; the offsets are drawn from OFFSET_SEED, in [-3, 3] m.
LOGS = (("none", 31), ("motor_lag", 32), ("partial_submersion", 33))
OFFSET_SEED = 11
#: The estimate must recover the offset within this (m), and within 4 of its standard errors.
TOL_SURFACE = 0.003


@pytest.fixture(scope="module")
def shifted():
    """name -> (the log shifted by its offset, the offset)."""
    offsets = np.random.default_rng(OFFSET_SEED).uniform(-3.0, 3.0, len(LOGS))
    out = {}
    for (effect, seed), off in zip(LOGS, offsets):
        log = synth(() if effect == "none" else (effect,), seed=seed).log
        y = log.y.copy()
        y[:, 2] += off
        out[effect] = (replace(log, y=y), float(off))
    return out


@pytest.mark.parametrize("effect", [e for e, _ in LOGS])
def test_the_surface_estimate_recovers_the_offset(shifted, effect):
    from analysis.gap.log.surface import estimate_surface

    log, off = shifted[effect]
    est = estimate_surface(log)
    err = est.z - off
    print(f"{effect}: offset {off:+.4f} m, estimate error {err * 1e3:+.2f} mm, se {est.se * 1e3:.2f} mm")
    assert est.medium == "crossings" and len(est.evidence["events"]) >= 2
    assert abs(err) < TOL_SURFACE and abs(err) < 4.0 * est.se
    assert est.se < TOL_SURFACE


def test_a_flight_in_one_medium_says_so(shifted):
    from analysis.gap.log.surface import resolve_surface

    log, off = shifted["none"]
    air = resolve_surface(log.slice(0, 1400), kind="ulog")  # hover and dash, before the plunge
    assert air.source == "air_only" and air.z is None and air.estimate.medium == "air"
    assert "never meets the water" in air.notes[0] and "diagnosed in air only" in air.notes[0]
    assert air.apply(log.slice(0, 1400)).y[:, 2].max() < -0.2  # z shifted: every sample well above the surface
    water = resolve_surface(log.slice(2000, 6000), kind="ulog")  # underwater manoeuvres
    assert water.source == "water_only" and "never leaves the water" in water.notes[0]
    assert water.apply(log.slice(2000, 6000)).y[:, 2].min() > Parameters()["z_delta"] + 0.2
    # a CSV is taken at its word (z = 0 is the surface) unless its dynamics contradict it beyond
    # 5 cm at high confidence: refused, the estimate and the option to use named
    with pytest.raises(SurfaceError, match=r"refused \(surface\): the dynamics put the water surface at z = "
                                           r"-?\d+\.\d+ \+- .*--surface-z auto") as refused:
        resolve_surface(log, kind="csv")
    assert abs(float(str(refused.value).split("at z = ")[1].split()[0]) - off) < TOL_SURFACE
    with pytest.raises(SurfaceError, match="from --surface-z"):
        resolve_surface(log, given=off + 0.5, kind="ulog")
    near = resolve_surface(log, given=off + 0.01, kind="ulog")  # within the law's bias: no note
    assert near.source == "given" and near.shift == off + 0.01 and not near.notes
    noted = resolve_surface(log, given=off + 0.03, kind="ulog")  # beyond it, below a refusal: a note
    assert noted.notes and "the dynamics put the surface at" in noted.notes[0]
    auto = resolve_surface(log, given="auto", kind="csv")  # --surface-z auto: the estimate for a CSV too
    assert auto.source == "estimated" and auto.shift == auto.estimate.z and not auto.notes
    with pytest.raises(ValueError, match="--surface-z must be a number"):
        resolve_surface(log, given="surface", kind="csv")


def _fly_windows(fmu_path, diagnosis, overrides=None):
    """Mean square body-velocity errors (n, 6) of the focus windows flown through the FMU with
    fmpy, each from the smoothed logged state (lag states from the fitted model's inputs) with
    the logged commands held over each sample interval."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu_path)), modelIdentifier="MirsAlioth",
                      instanceName="windows")
    prep, sr = diagnosis.evidence.prep, diagnosis.attribution.shrink
    P = diagnosis.params.replace(**diagnosis.fitted_parameters()) if overrides is None else Parameters()
    omega, beta = prep.actual_inputs(P)
    names = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
    inputs = [vr[f"omega[{m}]"] for m in range(1, 5)] + [vr["beta"]]
    out_vr = [vr[n] for n in names[6:]]
    rows = []
    slave.instantiate()
    try:
        for i, w in enumerate(sr.windows):
            if not sr.focus[i]:
                continue
            k0 = w.start
            slave.reset()
            slave.setupExperiment(startTime=0.0)
            start = {f"{n}_start": float(v) for n, v in zip(names, prep.y_smooth[k0])}
            start.update({f"Omega_start[{m + 1}]": float(omega[k0, m]) for m in range(4)})
            start.update({"beta_a_start": float(beta[k0]), "lags_start_at_inputs": 0.0, **(overrides or {})})
            slave.setReal([vr[k] for k in start], list(start.values()))
            slave.setReal(inputs, [float(c) for c in prep.cmd[k0]])
            slave.enterInitializationMode()
            slave.exitInitializationMode()
            t, v = 0.0, np.empty((w.n, 6))
            for j in range(w.n):
                slave.setReal(inputs, [float(c) for c in prep.cmd[k0 + j]])
                slave.doStep(t, float(prep.h[k0 + j]))
                t += float(prep.h[k0 + j])
                v[j] = slave.getReal(out_vr)
            rows.append(np.mean((v - prep.y_smooth[k0 + 1:k0 + 1 + w.n, 6:12]) ** 2, axis=0))
    finally:
        slave.terminate()
        slave.freeInstance()
    return np.array(rows)


def test_an_old_px4_log_is_diagnosed_and_its_calibrated_fmu_keeps_the_promise(shifted, tmp_path, monkeypatch,
                                                                              capsys):
    import analysis.gap.diagnose as dg

    log, off = shifted["motor_lag"]
    ulg = tmp_path / "flight_v18.ulg"
    write_px4(log, ulg, "v1.8")
    seen = {}
    real = dg.diagnose
    monkeypatch.setattr(dg, "diagnose", lambda *a, **k: seen.setdefault("d", real(*a, **k)))
    out, fmu, rep = tmp_path / "d.json", tmp_path / "calibrated.fmu", tmp_path / "d.html"
    code = main(["diagnose", str(ulg), "--tilt-channel", "5", "--no-ceiling", "--json", str(out),
                 "--fmu-out", str(fmu), "--report", str(rep)])
    err = capsys.readouterr().err
    assert code == 0, err
    j = json.loads(out.read_text())
    # the surface estimated from the log, the mapping recorded, the effect found
    assert j["surface"]["source"] == "estimated" and abs(j["surface"]["z"] - off) < TOL_SURFACE
    assert j["surface"]["shift"] == j["surface"]["z"]
    mapping = {m["columns"]: m["source"] for m in j["mapping"]}
    assert mapping["p q r"] == "sensor_combined.gyro_rad[0..2]"
    assert mapping["omega1..4"] == "actuator_outputs.output[0,1,2,3]"
    assert mapping["beta"].startswith("actuator_outputs.output[4]")
    assert "sensor_combined.gyro_rad[0..2]" in err and "surface: z = " in err
    assert j["verdict"] == "explained" and j["cause"] == "motor_lag"
    html = rep.read_text()
    assert "Water surface: z = " in html and "sensor_combined.gyro_rad[0..2]" in html
    # the FMU: defaults = nominal + fitted, provenance in modelDescription.xml
    fitted = j["model"]["params"]
    assert j["fmu"]["params"] == pytest.approx(fitted, rel=1e-12)
    with zipfile.ZipFile(fmu) as zf:
        root = ET.fromstring(zf.read("modelDescription.xml"))
    import hashlib

    digest = hashlib.sha256(ulg.read_bytes()).hexdigest()
    desc = root.get("description")
    assert "flight_v18.ulg" in desc and digest in desc and "causes motor_lag" in desc
    starts = {v.get("name"): v for v in root.iter("ScalarVariable")}
    for name, value in fitted.items():
        assert float(starts[name][0].get("start")) == pytest.approx(value, rel=1e-15)
        assert digest in starts[name].get("description")
    # flown through the FMU (fmpy), the held-out windows show the promised error; with the
    # effect's defaults set back to Table I, the error before
    d = seen["d"]
    lever = np.array([1, 1, 1] + [d.params["l"] ** 2] * 3)
    floor = j["gap"]["floor"]
    raw_after = math.sqrt(np.mean(_fly_windows(fmu, d) @ lever))
    after = math.sqrt(max(raw_after**2 - floor**2, 0.0))
    table = {p.name: p.value for p in TABLE}
    raw_before = math.sqrt(np.mean(_fly_windows(fmu, d, {k: table[k] for k in fitted}) @ lever))
    print(f"FMU: raw after {raw_after:.6f} (JSON {j['gap']['raw_after']:.6f}), after {after:.6f} "
          f"(JSON {j['gap']['after']:.6f}), raw before {raw_before:.6f} (JSON {j['gap']['raw_before']:.6f}) m/s")
    assert raw_after == pytest.approx(j["gap"]["raw_after"], rel=0.02)
    assert abs(after - j["gap"]["after"]) <= 0.1 * j["gap"]["after"] + 5e-4
    assert raw_before == pytest.approx(j["gap"]["raw_before"], rel=0.02)
