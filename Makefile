# Two commands set up a fresh machine: `make run` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test lint bench clean seeing-agent

$(STAMP): requirements.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --disable-pip-version-check -q -r requirements.txt
	touch $(STAMP)

# Opens the app; with no display it runs the headless demo job instead (and says so).
run: $(STAMP)
	$(PY) main.py

# Lint first: a test run on code that does not pass ruff is not a green run. The whole suite
# (slow tests too) on every core, one torch thread per worker (tests/conftest.py); tests that
# share an expensive fixture carry an xdist_group and run in one worker.
test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q -n auto --dist loadgroup

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

bench: $(STAMP)
	$(PY) main.py bench

# The shipped seeing agent (saves/agents/seeing-10x10, README "Generalisation"): 12 000 episodes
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
