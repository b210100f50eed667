"""``alioth mission --fmu PATH --out DIR``: fly the standard mission through the FMU.

Co-simulation with fmpy's ``FMU2Slave``, 10 ms communication steps, the mission's controller in
the loop (it sees the FMU's outputs and medium, its commands are the FMU's inputs). Writes the
trajectory as a flight log (``mission.csv``: the columns of CONTRACTS plus ``medium``) and plots
(``mission_position.png`` with the media shaded, ``mission_attitude.png``,
``mission_motors.png``, ``mission_beta.png``).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["FmuFlight", "fly_fmu", "fly_container", "write_csv", "plot", "register", "OUTPUTS"]

OUTPUTS = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
COMMANDS = ("omega1", "omega2", "omega3", "omega4", "beta")
MEDIA = {0: "air", 1: "transition", 2: "water"}


@dataclass
class FmuFlight:
    """A flight through the FMU, sampled at the communication points.

    Attributes
    ----------
    t : ndarray (N + 1,)
    y : ndarray (N + 1, 12)
        Outputs ``x y z phi theta psi u v w p q r``.
    medium : ndarray (N + 1,) of int
    commands : ndarray (N + 1, 5)
        ``omega1..omega4, beta`` computed at each sample (applied until the next one; the last
        row is computed but not applied).
    n_rhs : float
        Right-hand side evaluations of the FMU's solver.
    n_switch : int
        Medium changes.
    """

    t: np.ndarray
    y: np.ndarray
    medium: np.ndarray
    commands: np.ndarray
    n_rhs: float = 0.0
    n_switch: int = 0
    switch_times: list = field(default_factory=list)


def fly_fmu(fmu, mission=None, controller=None, dt: float = 0.01, duration: float | None = None,
            start_values: dict | None = None, before_step=None, unzipped: str | None = None) -> FmuFlight:
    """Fly a mission through the FMU in co-simulation, the controller in the loop.

    Parameters
    ----------
    fmu : path
        The ``.fmu`` (or its unzipped folder).
    mission : Mission, optional
        Default :func:`analysis.mission.standard_mission`.
    controller : callable, optional
        ``controller(t, y, medium) -> [omega1..4, beta]``; default the mission's
        :class:`analysis.mission.Controller` with the nominal parameters.
    dt : float
        Communication step (s).
    duration : float, optional
        Default the mission's.
    start_values : dict, optional
        Further FMU start values by name (parameters, solver settings).
    before_step : callable, optional
        Called before the FMU calls of each step (benchmark hooks).
    unzipped : path, optional
        Use this unzipped copy of the FMU (e.g. a profiled one) instead of extracting ``fmu``.

    Returns
    -------
    FmuFlight

    Notes
    -----
    The first command is set during initialisation (before ``fmi2ExitInitializationMode``),
    so the FMU's motor and servo states start at it (``lags_start_at_inputs``).
    """
    import shutil

    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    from analysis.mission import Controller, standard_mission
    from model.parameters import Parameters

    mission = mission or standard_mission()
    if controller is None:
        controller = Controller(Parameters(), mission)
        controller.reset()
    duration = mission.duration if duration is None else duration
    n = int(round(duration / dt))
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    folder = unzipped or extract(str(fmu))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="mission")
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        start = {f"{name}_start": value for name, value in zip(OUTPUTS, mission.initial_state)}
        start.update(start_values or {})
        slave.setReal([vr[k] for k in start], [float(v) for v in start.values()])
        out = [vr[name] for name in OUTPUTS]
        inputs = [vr[f"omega[{i}]"] for i in range(1, 5)] + [vr["beta"]]
        med = [vr["medium"]]
        t = np.arange(n + 1) * dt
        y = np.empty((n + 1, len(OUTPUTS)))
        medium = np.empty(n + 1, dtype=int)
        commands = np.empty((n + 1, len(COMMANDS)))
        switches = []
        # the first command is an input of the initialisation (the FMU's motor and servo
        # states start at it unless lags_start_at_inputs = 0)
        slave.enterInitializationMode()
        y[0] = slave.getReal(out)
        medium[0] = slave.getInteger(med)[0]
        commands[0] = controller(t[0], y[0], int(medium[0]))
        slave.setReal(inputs, list(commands[0]))
        slave.exitInitializationMode()
        for k in range(n):
            if k > 0:
                commands[k] = controller(t[k], y[k], int(medium[k]))
            if before_step is not None:
                before_step()
            slave.setReal(inputs, list(commands[k]))
            slave.doStep(currentCommunicationPoint=t[k], communicationStepSize=dt)
            y[k + 1] = slave.getReal(out)
            medium[k + 1] = slave.getInteger(med)[0]
            if medium[k + 1] != medium[k]:
                switches.append(slave.getReal([vr["t_switch"]])[0])
        commands[n] = controller(t[n], y[n], int(medium[n]))
        n_rhs = slave.getReal([vr["solver.n_rhs"]])[0]
        n_switch = slave.getInteger([vr["n_switch"]])[0]
        slave.terminate()
    finally:
        slave.freeInstance()
        if unzipped is None:
            shutil.rmtree(folder, ignore_errors=True)
    return FmuFlight(t, y, medium, commands, n_rhs, n_switch, switches)


def fly_container(fmu, dt: float = 0.01, duration: float | None = None) -> FmuFlight:
    """Fly the closed-loop container FMU (``alioth build-fmu --mission``: plant and pilot in
    one FMU) with ``fmpy.simulate_fmu``, sampled at every communication step ``dt``.

    Its outputs are the plant's outputs and medium and the pilot's commands (``n_rhs`` is not
    one of them: 0 here).
    """
    from fmpy import read_model_description, simulate_fmu

    md = read_model_description(str(fmu))
    duration = float(md.defaultExperiment.stopTime) if duration is None else duration
    r = simulate_fmu(str(fmu), stop_time=duration, step_size=dt, output_interval=dt)
    medium = np.asarray(r["medium"], dtype=int)
    switches = [float(r["time"][k]) for k in range(1, len(r)) if medium[k] != medium[k - 1]]
    return FmuFlight(np.asarray(r["time"]), np.stack([r[n] for n in OUTPUTS], axis=1), medium,
                     np.stack([r[n] for n in ("omega[1]", "omega[2]", "omega[3]", "omega[4]", "beta")], axis=1),
                     0.0, len(switches), switches)


def write_csv(flight: FmuFlight, path: str | Path) -> Path:
    """The flight as a flight log (CONTRACTS columns and ``medium``)."""
    path = Path(path)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["t", *OUTPUTS, *COMMANDS, "medium"])
        for k in range(len(flight.t)):
            w.writerow([repr(float(flight.t[k])), *map(repr, map(float, flight.y[k])),
                        *map(repr, map(float, flight.commands[k])), int(flight.medium[k])])
    return path


def _shade(ax, flight):
    colors = {1: "#f3d9a4", 2: "#a9cbe8"}
    m, t = flight.medium, flight.t
    start = 0
    for k in range(1, len(m) + 1):
        if k == len(m) or m[k] != m[start]:
            if m[start] in colors:
                ax.axvspan(t[start], t[min(k, len(t) - 1)], color=colors[m[start]], alpha=0.6, lw=0)
            start = k


def plot(flight: FmuFlight, out: str | Path) -> list[Path]:
    """Four PNGs under ``out``: position and depth (media shaded), attitude, motors, tilt."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    out = Path(out)
    paths = []

    def save(fig, name):
        fig.tight_layout()
        path = out / name
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)

    fig, (ax, bx) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, height_ratios=(1, 1.3))
    for a in (ax, bx):
        _shade(a, flight)
    ax.plot(flight.t, flight.y[:, 0], label="x (north)")
    ax.plot(flight.t, flight.y[:, 1], label="y (east)")
    ax.set(ylabel="position (m)", title="Standard mission through the FMU")
    ax.legend(fontsize=8)
    bx.plot(flight.t, flight.y[:, 2], color="C2", label="z (depth of the CoB)")
    bx.axhline(0.0, color="k", lw=0.6)
    bx.invert_yaxis()  # depth: down is down
    handles, _ = bx.get_legend_handles_labels()
    handles += [Patch(color="#f3d9a4", label="transition"), Patch(color="#a9cbe8", label="water")]
    bx.legend(handles=handles, loc="best", fontsize=8)
    bx.set(xlabel="t (s)", ylabel="depth z (m), surface at 0")
    save(fig, "mission_position.png")

    fig, ax = plt.subplots(figsize=(9, 4))
    _shade(ax, flight)
    for i, name in enumerate(("phi", "theta", "psi")):
        ax.plot(flight.t, np.degrees(flight.y[:, 3 + i]), label=name)
    ax.legend(fontsize=8)
    ax.set(xlabel="t (s)", ylabel="attitude (deg)")
    save(fig, "mission_attitude.png")

    fig, ax = plt.subplots(figsize=(9, 4))
    _shade(ax, flight)
    for i in range(4):
        ax.plot(flight.t, flight.commands[:, i], label=f"omega{i + 1}", lw=0.8)
    ax.set_yscale("symlog", linthresh=10.0)
    ax.legend(fontsize=8)
    ax.set(xlabel="t (s)", ylabel="motor speed command (rad/s)")
    save(fig, "mission_motors.png")

    fig, ax = plt.subplots(figsize=(9, 3.5))
    _shade(ax, flight)
    ax.plot(flight.t, np.degrees(flight.commands[:, 4]), color="C3")
    ax.set(xlabel="t (s)", ylabel="tilt beta (deg)")
    save(fig, "mission_beta.png")
    return paths


def _run(args) -> int:
    from ..cli import CliError

    fmu = Path(args.fmu)
    if not (args.dt > 0.0):
        raise CliError(f"--dt must be > 0 but was {args.dt}")
    out = Path(args.out)
    if args.container:
        out.mkdir(parents=True, exist_ok=True)
        return _check_container(Path(args.container), args, out)
    if not fmu.exists():
        raise CliError(f"--fmu {fmu}: no such file (build it with: alioth build-fmu -o {fmu})")
    out.mkdir(parents=True, exist_ok=True)
    flight = fly_fmu(fmu, dt=args.dt, duration=args.duration)
    csv_path = write_csv(flight, out / "mission.csv")
    pngs = plot(flight, out)
    media = " -> ".join(_media(flight))
    print(f"flew {flight.t[-1]:.1f} s through {fmu} in {len(flight.t) - 1} steps of {args.dt} s: {media}")
    print(f"FMU right-hand side evaluations: {flight.n_rhs:.0f}; wrote {csv_path} and {len(pngs)} plots in {out}")
    return 0


def _media(flight) -> list[str]:
    return [MEDIA[int(m)] for k, m in enumerate(flight.medium) if k == 0 or m != flight.medium[k - 1]]


def _check_container(path: Path, args, out: Path) -> int:
    """``--container``: fly the closed-loop container FMU once with fmpy, as a check: exit 1
    unless the flight crosses the media down and up and comes home (within 0.3 m)."""
    from ..cli import CliError

    if not path.exists():
        raise CliError(f"--container {path}: no such file (build it with: alioth build-fmu --mission)")
    flight = fly_container(path, dt=args.dt, duration=args.duration)
    csv_path = write_csv(flight, out / "mission_container.csv")
    media = _media(flight)
    home = float(np.linalg.norm(flight.y[-1, :3] - flight.y[0, :3]))
    print(f"flew {flight.t[-1]:.1f} s through {path} (plant and pilot in one FMU) in {len(flight.t) - 1} steps of "
          f"{args.dt} s: {' -> '.join(media)}; {home:.3f} m from the start at the end; wrote {csv_path}")
    ok = media == ["air", "transition", "water", "transition", "air"] and home < 0.3
    if not ok:
        print(f"alioth mission: check failed: expected air -> transition -> water -> transition -> air and the end "
              f"within 0.3 m of the start")
    return 0 if ok else 1


def register(sub, name: str) -> None:
    """Add the ``mission`` subcommand."""
    p = sub.add_parser(name, help="fly the standard mission through the FMU and plot it")
    p.add_argument("--fmu", default="build/MirsAlioth.fmu", help="the FMU (default build/MirsAlioth.fmu)")
    p.add_argument("--out", default="out", help="output folder (default out)")
    p.add_argument("--dt", type=float, default=0.01, help="communication step, s (default 0.01)")
    p.add_argument("--duration", type=float, default=None, help="flight time, s (default: the whole mission)")
    p.add_argument("--container", default=None, metavar="FMU",
                   help="instead, fly the closed-loop container FMU (alioth build-fmu --mission) once, as a check")
    p.set_defaults(func=_run)
