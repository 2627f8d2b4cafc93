# suffusion: set-up, build and test.
# Every target installs the Debian packages it needs if they are missing (apt-get; sudo when not
# root), configures build/ in Release once, and builds. Re-running does no redundant work.

BUILD_DIR  ?= build
BUILD_TYPE ?= Release
JOBS       ?= $(shell nproc)
PYTHON     ?= /usr/bin/python3

# Debian 12 packages the project builds and runs with. libopenblas0-serial replaces the reference
# BLAS under MUMPS (the FE application's direct solver) without starting threads of its own.
# libceres-dev is the optimizer of suffusion-calibrate (bounds and covariance).
PACKAGES := cmake make g++ pkg-config libeigen3-dev nlohmann-json3-dev libcli11-dev libdeal.ii-dev \
            libgtest-dev googletest libomp-dev python3-matplotlib python3-numpy libopenblas0-serial \
            libceres-dev

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all packages configure build test run figures bench clean

all: build

# Installs only what dpkg does not already report as installed.
packages:
	@missing=$$(for p in $(PACKAGES); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "Installing missing Debian packages: $$missing"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi

$(BUILD_DIR)/CMakeCache.txt: | packages
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)

configure: packages $(BUILD_DIR)/CMakeCache.txt

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The main job: the default dike scene (a suffusion zone at the downstream toe grows until the
# dike fails), then its verdict table. It runs on RANKS MPI ranks (Open MPI refuses root without
# --allow-run-as-root), each with the cores over the ranks as threads: one rank's threads take
# the cells as they come and so balance the law's updates, which a partition between ranks
# cannot (fe_app/docs/validation.md, 1 against 2 ranks). RANKS=2 runs two ranks. Open MPI binds
# a rank to one core by default, where its threads would take turns: --bind-to none.
RANKS  ?= 1
MPIRUN := OMP_NUM_THREADS=1 mpirun $(if $(SUDO),,--allow-run-as-root) --bind-to none -np $(RANKS)
run: build
	$(MPIRUN) $(BUILD_DIR)/bin/suffusion-fe fe_app/scenes/default.prm --output results/default
	$(PYTHON) fe_app/scripts/verdict.py results/default

# The material-point showcase (the seed card's triaxials and the seven erosion paths, a table of
# verdicts and the figures in material/figures).
figures: build
	$(PYTHON) material/scripts/showcase.py --bin $(BUILD_DIR)/bin --out results/material --figures material/figures

bench: build
	$(BUILD_DIR)/bin/suffusion-material-bench

clean:
	rm -rf $(BUILD_DIR)
