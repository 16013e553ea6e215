# Two commands set up a fresh machine: `make run` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
DEV_STAMP := $(VENV)/.installed-dev
PIP := $(PY) -m pip install --disable-pip-version-check -q

.PHONY: run test test-fast lint bench layout clean seeing-agent

# What the program needs (requirements.txt); the tests add Ray and the dev tools.
$(STAMP): requirements.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP) -r requirements.txt
	touch $(STAMP)

$(DEV_STAMP): $(STAMP) requirements-ray.txt requirements-dev.txt
	$(PIP) -r requirements.txt -r requirements-ray.txt -r requirements-dev.txt
	touch $(DEV_STAMP)

# Opens the app; with no display it runs the headless demo job instead (and says so).
run: $(STAMP)
	$(PY) main.py

# Lint first: a test run on code that does not pass ruff is not a green run. The whole suite
# (slow tests too) on every core, one torch thread per worker (tests/conftest.py); tests that
# share an expensive fixture carry an xdist_group and run in one worker.
test: $(DEV_STAMP)
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q -n auto --dist loadgroup

# A representative lane in under a minute on 2 cores: the step's rules and the env, maze files,
# A*, the generator, the learner's settings and update, evaluation, the sim commands, a tiny
# `train` through the real script, the app's scenes and words, the layers, the docs' links; no
# slow test. The whole suite stays `make test`.
FAST_TESTS := tests/test_smoke.py tests/test_env_rules.py tests/test_env_api.py tests/test_maze.py \
	tests/test_astar.py tests/test_generate.py tests/test_agents_config.py tests/test_agents_ddqn.py \
	tests/test_evaluate.py tests/test_cli_sim.py tests/test_app_scenes.py tests/test_app_words.py \
	tests/test_layers.py tests/test_docs.py tests/test_paths.py
test-fast: $(DEV_STAMP)
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q -n auto --dist loadgroup -m "not slow" $(FAST_TESTS)

lint: $(DEV_STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

bench: $(STAMP)
	$(PY) main.py bench

# Every module and the first sentence of its docstring: the layout, made from the code itself.
layout:
	@$(PYTHON) -c 'import ast, pathlib; [print(f"{p}: {(ast.get_docstring(ast.parse(p.read_text())) or chr(45)).split(chr(10))[0]}") for p in [pathlib.Path("main.py"), *sorted(q for d in ("sim", "agents", "app") for q in pathlib.Path(d).rglob("*.py"))]]'

# The shipped seeing agent (saves/agents/seeing-10x10, docs/results/README.md "The seeing agent"): 12 000 episodes
# on 5000 random 10x10 mazes (about 7 min on one core here; an interrupted training resumes, a finished one is kept),
# then only its settings and network are kept.
SEEING_RUN := saves/runs/seeing-agent
SEEING_SEED := 0
SEEING_MAZES := random:10x10:density=0.2:dynamic=1:count=5000:seed=0
seeing-agent: $(STAMP)
	if [ -f $(SEEING_RUN)/model.pt ]; then :; \
	elif [ -f $(SEEING_RUN)/checkpoint/checkpoint.pt ]; then \
		OMP_NUM_THREADS=1 $(PY) main.py train --resume $(SEEING_RUN); \
	else \
		OMP_NUM_THREADS=1 $(PY) main.py train --mazes $(SEEING_MAZES) --preset seeing \
			--seed $(SEEING_SEED) --out $(SEEING_RUN); \
	fi
	$(PY) -m agents.runs.shipped $(SEEING_RUN)

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis
