# Two commands set everything up on a fresh machine: `make demo` and `make test`.
PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: venv demo test test-fast lint bench check schemas meshes figures figures-refined figures-optimize validate clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[test,plot,dask,mesh,sim,fast]'
	$(BIN)/python -c 'from robustness_cli.minimum import compiled; compiled.warm()'
	touch $(STAMP)

venv: $(STAMP)

## demo: build the environment, install, check every paper scenario against the paper's values,
## and bracket the corner's minimum over every direction (--certify)
demo: venv
	$(BIN)/robustness check scenarios/paper/*.yaml
	$(BIN)/robustness run scenarios/paper/corner.yaml --certify

## test: the whole test suite, on two processes (the expensive tests first, see tests/conftest.py)
XDIST := -n 2 --dist loadgroup --no-loadscope-reorder
test: venv
	$(BIN)/python -m pytest -q $(XDIST) --durations=15

## test-fast: everything but the tests marked slow, for the edit loop
test-fast: venv
	$(BIN)/python -m pytest -q $(XDIST) -m "not slow"

lint: venv
	$(BIN)/ruff check robustness_cli tests benchmarks

bench: venv
	$(BIN)/python benchmarks/bench.py

## check: the regression suite, every paper scenario's expect: block
check: venv
	$(BIN)/robustness check scenarios/paper/*.yaml

## schemas: the JSON Schemas of scenario files, run --json, check --json and simulate --json, into schemas/ (the
## scenario files name schemas/scenario.schema.json on their first line; a test checks they are current)
schemas: venv
	$(BIN)/robustness schema scenario -o schemas/scenario.schema.json
	$(BIN)/robustness schema result -o schemas/result.schema.json
	$(BIN)/robustness schema check -o schemas/check.schema.json
	$(BIN)/robustness schema simulate -o schemas/simulate.schema.json
	$(BIN)/robustness schema optimize -o schemas/optimize.schema.json

## meshes: the mesh files of scenarios/meshes/, from scenarios/meshes/make_meshes.py
meshes: venv
	$(BIN)/python scenarios/meshes/make_meshes.py

## figures: the paper's Fig. 6 and Fig. 9 curves, CSVs and PNGs in docs/ (JOBS processes), each
## point with the bracket of the minimum over every direction (--certify), drawn as a band; Fig. 6
## also with settings.non_penetration: true (--model-check), drawn where it differs from the paper's
JOBS ?= 2
figures: venv
	$(BIN)/robustness sweep scenarios/paper/corner.yaml --certify --model-check --jobs $(JOBS) -o docs/fig6-corner.csv
	$(BIN)/robustness plot docs/fig6-corner.csv -o docs/fig6-corner.png \
		--title "Fig. 6: cube on a corner, robustness against friction"
	$(BIN)/robustness sweep scenarios/paper/tumbling.yaml --certify --jobs $(JOBS) -o docs/fig9-tumbling.csv
	$(BIN)/robustness plot docs/fig9-tumbling.csv -o docs/fig9-tumbling.png \
		--title "Fig. 9: tumbling a cuboid, robustness against tilt angle"

## figures-refined: the corner and tumbling sweeps with settings.friction_model=refined, drawn
## beside the paper's model (the CSVs of make figures) on one figure each, in docs/
figures-refined: venv
	$(BIN)/robustness sweep scenarios/paper/corner.yaml --method paper --set friction=0:2:0.1 \
		--set settings.friction_model=refined --jobs $(JOBS) -o docs/fig6-corner-refined.csv
	$(BIN)/robustness plot docs/fig6-corner.csv docs/fig6-corner-refined.csv --label paper --label refined \
		-o docs/fig6-corner-models.png --title "Cube on a corner: the paper's friction model and the refined one"
	$(BIN)/robustness sweep scenarios/paper/tumbling.yaml --method paper --set object.pose.angle_deg=0:40:2 \
		--set settings.friction_model=refined --jobs $(JOBS) -o docs/fig9-tumbling-refined.csv
	$(BIN)/robustness plot docs/fig9-tumbling.csv docs/fig9-tumbling-refined.csv --label paper --label refined \
		-o docs/fig9-tumbling-models.png --title "Tumbling a cuboid: the paper's friction model and the refined one"

## validate: every paper scenario's predictions (geometry versions, both models, --certify) replayed in
## MuJoCo, predicted against simulated, into docs/validation.md (robustness simulate, the sim extra)
validate: venv
	$(BIN)/python -m robustness_cli.simulate.validate docs/validation.md

## figures-optimize: the README's worked example, robustness optimize on the tumbling's two finger heights:
## its history and its picture (convergence and sampled landscape) in docs/
figures-optimize: venv
	$(BIN)/robustness optimize scenarios/paper/tumbling.yaml --vary contacts.finger-force.position.2=-0.9:0.9 \
		--vary contacts.finger-position.position.2=-0.9:0.9 --jobs $(JOBS) --history docs/optimize-tumbling.csv
	$(BIN)/robustness plot docs/optimize-tumbling.csv -o docs/optimize-tumbling.png \
		--title "robustness optimize: tumbling at 20 degrees, the two finger heights"

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache
