# Two commands do all set-up on a fresh clone: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
STAMP := $(VENV)/.installed
BIN := $(VENV)/bin

.PHONY: demo test bench fmu clean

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
	$(BIN)/python -m pytest -n auto --dist loadfile

bench: build/MirsAlioth.fmu
	$(BIN)/python -m bench.run

clean:
	rm -rf build out
