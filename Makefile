# Two entry points for a fresh machine (only Python >= 3.11, gcc and git needed):
#   make serve   set up .venv and serve the dashboard on http://127.0.0.1:5006/app
#                (the first start runs the paper's 3/7 mm case at 675 m/s, coarse quarter
#                model, into runs/ in the background: about two minutes)
#   make test    set up .venv (and, as root without a browser, Debian's chromium for the
#                end-to-end browser test) and run the whole test suite
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
PORT ?= 5006

.PHONY: serve test venv browser analytic notebooks clean

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

venv: $(VENV)/.installed

serve: $(VENV)/.installed
	$(PY) -m explorer --runs runs --port $(PORT)

# The browser test drives Debian's chromium; without it (and without root to install it)
# that one test is skipped with its reason.
browser:
	@if [ -x /usr/bin/chromium ]; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	  echo "installing Debian's chromium for the browser test"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; \
	else echo "note: no /usr/bin/chromium; the browser test will be skipped"; fi

analytic: $(VENV)/.installed
	$(PY) -m solver analytic --ceramic-mm 3 --backing-mm 7 --compare-paper

# Execute notebooks/*.py (the jupytext sources) in full mode and write the paired .ipynb with
# their outputs (figures as PNG): what a reader of the repository sees. A few minutes (notebook 2
# runs an SPH impact).
notebooks: $(VENV)/.installed
	$(PY) tools/execute_notebooks.py

test: $(VENV)/.installed browser
	$(PY) -m pytest

clean:
	rm -rf $(VENV) build *.egg-info
