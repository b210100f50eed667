"""The FMI 2.0 FMU of the model (model exchange and co-simulation in one FMU).

Data flows one way: ``spec`` (the variable table of :mod:`model.variables` and the model's
CasADi Functions) -> ``codegen`` (CasADi -> C) and ``describe`` (modelDescription.xml, the C
value-reference headers; ``structure``: the ModelStructure) -> ``package`` (compile, zip).
``c/`` holds the hand-written C: the FMI wrapper, the model adapter, the co-simulation
integrator. ``cli`` is ``alioth build-fmu``; ``docs`` renders the variable table of
``docs/fmu.md``; ``reference`` and ``profile`` are the tools the tests and benchmarks check
the FMU with; ``harness/`` and ``examples/`` hold the C programs they compile.
"""
