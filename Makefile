# Two commands do all set-up on a fresh clone: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
STAMP := $(VENV)/.installed
BIN := $(VENV)/bin

.PHONY: demo test test-fast validate bench fmu clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@

build/MirsAlioth.fmu: $(STAMP) $(shell find model fmu_build -name '*.py' -o -name '*.c' -o -name '*.h' 2>/dev/null)
	$(BIN)/alioth build-fmu -o $@

fmu: build/MirsAlioth.fmu

build/MirsAliothPilot.fmu: $(STAMP) $(shell find model fmu_build analysis/mission -name '*.py' -o -name '*.c' -o -name '*.h' 2>/dev/null)
	$(BIN)/alioth build-fmu --pilot -o $@

build/MirsAliothMission.ssp: build/MirsAlioth.fmu build/MirsAliothPilot.fmu
	$(BIN)/alioth build-fmu --mission -o $@ --plant-fmu build/MirsAlioth.fmu --pilot-fmu build/MirsAliothPilot.fmu

demo: build/MirsAlioth.fmu build/MirsAliothMission.ssp
	$(BIN)/alioth mission --fmu build/MirsAlioth.fmu --out out
	$(BIN)/alioth mission --container build/MirsAliothMission.fmu --out out
	$(BIN)/alioth report --out out
	$(BIN)/alioth synth --effect motor_lag --seed 1 --out out/flight.csv
	$(BIN)/alioth diagnose out/flight.csv --json out/diagnosis.json --report out/diagnosis.html

test: $(STAMP)
	$(BIN)/python -m pytest -n auto --dist loadfile -m "not validate"

# for iterating: everything but the slow tests, under 2 minutes on 2 cores
test-fast: $(STAMP)
	$(BIN)/python -m pytest -n auto --dist loadfile -m "not validate and not slow"

# what does not fit in make test: the whole foreign world and the own world at more draws,
# asserted; then the sealed world's table at a seed drawn afresh (it only measures)
validate: $(STAMP)
	$(BIN)/python -m pytest -n auto --dist loadfile -m validate
	mkdir -p out
	$(BIN)/python -m tests.foreign.table --seed fresh --markdown out/foreign_table.md --json out/foreign_table.json
	$(BIN)/python -m tests.sealed.table --seed fresh --markdown out/sealed_table.md --json out/sealed_table.json

bench: build/MirsAlioth.fmu
	$(BIN)/python -m bench.run

clean:
	rm -rf build out
