# Two commands do all the set-up on a fresh machine (see README):
#   make demo   install into .venv, solve the paper's case with every method, write its 3-D view
#   make test   install into .venv (with the test tools and headless Chromium) and run the tests
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= out

.PHONY: demo test bench reproduce browser clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

demo: $(BIN)/.installed
	mkdir -p $(OUT)
	$(BIN)/rrrr-pin solve 1.5 -1 2.5
	$(BIN)/rrrr-pin view 1.5 -1 2.5 --all-branches --html $(OUT)/rrrr_view.html
	@echo "open $(OUT)/rrrr_view.html in a browser to see the arm, the target and the four branches"

# Headless Chromium for the viewer tests (Debian's package; needs root or sudo).
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium fonts-dejavu-core >/dev/null; }

test: $(BIN)/.installed browser
	$(BIN)/python -m pytest -q

bench: $(BIN)/.installed
	$(BIN)/rrrr-pin bench

reproduce: $(BIN)/.installed
	$(BIN)/rrrr-pin reproduce --out docs/reproduction

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache .hypothesis build *.egg-info
