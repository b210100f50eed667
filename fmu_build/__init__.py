"""The FMU of the model: FMI 2.0 and FMI 3.0, model exchange and co-simulation in one FMU,
binaries for linux64 and win64.

Data flows one way: ``spec`` (the variable table of :mod:`model.variables`, its FMI 3.0 view
:mod:`model.variables3`, and the model's CasADi Functions) -> ``codegen`` (CasADi -> C) and
``describe`` / ``describe3`` (the FMI 2.0 / 3.0 modelDescription.xml, the C value-reference
headers; ``structure``: the ModelStructure) -> ``package`` (compile for each of ``platforms``,
zip). ``c/`` holds the hand-written C: the generic FMI machinery (``fmu.h``), one thin wrapper
per FMI version, the model adapter, the co-simulation integrator. ``cli`` is ``alioth
build-fmu``; ``docs`` renders the variable tables of ``docs/fmu.md``; ``reference`` and
``profile`` are the tools the tests and benchmarks check the FMU with; ``harness/`` and
``examples/`` hold the C programs they compile.

A sampled model (a discrete-time controller: the pilot, ``pilot``) takes a parallel path
through the same machinery: ``sampled`` (its spec, generated C and headers) ->
``sampled_package`` (its FMI 2.0 / 3.0 modelDescription.xml, compile, zip), with
``c/sampled_adapter.c`` and ``c/sampled_step.c`` in place of the adapter and the integrator.
``system`` puts the plant and the pilot together: the SSP 1.0 archive and the container FMU of
the closed-loop mission.
"""
