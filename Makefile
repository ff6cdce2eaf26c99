# Two commands do all the set-up on a fresh machine (see README):
#   make demo   install into .venv, solve the paper's case (driver.m: P = (-1.8, 0.5, 1.5), guess
#               [-30 0 -30 60] deg) as printed and corrected, and write its 3-D view
#   make test   install into .venv (with the test tools and headless Chromium) and run the tests
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= out

.PHONY: demo test bench reproduce browser clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(BIN)/.installed-test: $(BIN)/.installed pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

demo: $(BIN)/.installed
	mkdir -p $(OUT)
	@echo "== the paper's InvKin_Newton.m, as printed (Table 2, Test 2, Simulation 3) =="
	$(BIN)/rrrr-pin solve -1.8 0.5 1.5 --method paper
	@echo "== the same case, corrected Newton =="
	$(BIN)/rrrr-pin solve -1.8 0.5 1.5
	@echo "== the paper's InvKin_Geometric.m (Table 3, Test 4) =="
	$(BIN)/rrrr-pin solve -1.8 0.5 1.5 --method geometric
	$(BIN)/rrrr-pin view -1.8 0.5 1.5 --all-branches --animate --html $(OUT)/rrrr_view.html
	@echo "open $(OUT)/rrrr_view.html in a browser: the arm, the target, the Newton iterates and the other branches"

# Headless Chromium for the viewer tests (Debian's package; needs root or sudo).
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium fonts-dejavu-core >/dev/null; }

test: $(BIN)/.installed-test browser
	$(BIN)/ruff check rrrr_pin tests scripts
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q

bench: $(BIN)/.installed-test
	$(BIN)/python -m pip install --quiet -e '.[bench]'
	$(BIN)/rrrr-pin bench --json $(OUT)/bench.json

reproduce: $(BIN)/.installed-test
	$(BIN)/rrrr-pin reproduce --out docs/reproduction --markdown docs/REPRODUCTION.md \
	    --json docs/reproduction/results.json

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache .hypothesis build *.egg-info
