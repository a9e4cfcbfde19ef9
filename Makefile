# A thin wrapper over CMake: deps, build, test, demo. The build itself is CMakeLists.txt.
BUILD ?= build
JOBS ?= $(shell nproc)
SUDO := $(shell [ "$$(id -u)" -eq 0 ] || echo sudo)

# Debian packages the build and the tests need.
PACKAGES = cmake make g++ pkg-config clang libclang-rt-14-dev \
  libeigen3-dev libsuitesparse-dev libopenblas0-pthread \
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev gnuplot-nox \
  liborocos-kdl-dev libboost-dev libopenmpi-dev openmpi-bin libmatio-dev libjemalloc-dev graphviz octave python3-scipy python3-numpy \
  python3-dev pybind11-dev python3-pytest python3-matplotlib python3-pandas neovim emacs-nox elpa-eglot

FUZZ_SECONDS ?= 600
PROPERTY_SECONDS ?= 600
PROPERTY_SEED ?= 1

.PHONY: deps build test demo clean fuzz fuzz-smoke fuzz-build test-sanitize sanitize-build property-cli benchmark bench-interrupt bench-stiff bench-sparse-implicit bench-python

# Installs only what is missing; does nothing when everything is present.
deps:
	@missing=""; for p in $(PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi

# The Python module is built for, and its tests run by, Debian's python3 (its numpy, pytest and
# matplotlib come from Debian), not whichever python3 is first on PATH.
PYTHON ?= /usr/bin/python3

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=$(PYTHON) >/dev/null
	cmake --build $(BUILD) -j$(JOBS)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

# The paper's figure-2 network (the terminal network for the inverse of A(t)), then
# sections 3 and 4 reproduced: figures and tables in results/part1/ and results/part2/;
# and the work-precision comparison of ode4, ode45 and radau5 in results/work_precision/.
demo: build
	$(BUILD)/terminus run diagrams/inverse_terminal.tdl
	$(BUILD)/reproduce_part1 diagrams results/part1
	$(BUILD)/reproduce_part2 diagrams results/part2
	$(BUILD)/work_precision diagrams results/work_precision

# The Google Benchmark suite (Release build), see BENCHMARKS.md: everything up to n = 10^5 in
# one process (a few minutes), then each n = 10^6 case in a process of its own, so that the
# peak memory it reports is its own (about a quarter of an hour more).
BENCHMARK_LARGE = BareFactorisation/spd_cholmod Network/spd_cholmod BareFactorisation/nonsymmetric_klu Network/nonsymmetric_klu \
  BareFactorisation/nonsymmetric_umfpack Network/nonsymmetric_umfpack Network/nonsymmetric_auto
benchmark: build
	$(BUILD)/tests/benchmarks/terminus_benchmarks --benchmark_filter='-/1000/'
	for f in $(BENCHMARK_LARGE); do $(BUILD)/tests/benchmarks/terminus_benchmarks --benchmark_filter="^$$f/1000/" || exit 1; done

# The stiff test problems of examples/stiff/ under radau5 and scipy's Radau (Debian's
# python3-scipy, so the system's python3), a table for BENCHMARKS.md (about 15 s).
bench-stiff: build
	/usr/bin/python3 tests/benchmarks/stiff_test_set.py $(BUILD)/terminus .

# radau5's sparse Newton matrices: reaction-diffusion to 10^5 states, sparse ZNNs (about 4 minutes).
bench-sparse-implicit: build
	/usr/bin/python3 tests/benchmarks/sparse_implicit.py $(BUILD)/terminus .

# What model.run costs in Python beyond the integration, against `terminus run` (about 30 s).
bench-python: build
	PYTHONPATH=$(BUILD)/python $(PYTHON) tests/benchmarks/python_overhead.py $(BUILD)/terminus .

# Seconds from SIGTERM to exit inside long steps and factorisations (about 4 minutes).
bench-interrupt: build
	python3 tests/benchmarks/interrupt_latency.py $(BUILD)/terminus .

# The whole test suite again, built with AddressSanitizer and UBSan in build-asan/.
SANITIZE_OPTIONS = ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
sanitize-build: deps
	cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" \
	  -DTERMINUS_SANITIZE=ON -DTERMINUS_BENCHMARKS=OFF -DPython3_EXECUTABLE=$(PYTHON) >/dev/null
	cmake --build build-asan -j$(JOBS)

test-sanitize: sanitize-build
	$(SANITIZE_OPTIONS) ctest --test-dir build-asan --output-on-failure -j$(JOBS)

# The command-line property test (tests/core/cli_property_test.cpp) for PROPERTY_SECONDS under
# ASan and UBSan: random command lines, each ending with exit 0, 1 or 2 and a message.
property-cli: sanitize-build
	$(SANITIZE_OPTIONS) TERMINUS_CLI_PROPERTY_SECONDS=$(PROPERTY_SECONDS) TERMINUS_CLI_PROPERTY_SEED=$(PROPERTY_SEED) \
	  build-asan/tests/terminus_tests --gtest_filter='CliProperty.*'

# The libFuzzer target, built with clang and ASan/UBSan in build-fuzz/.
fuzz-build: deps
	cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DTERMINUS_FUZZ=ON -DTERMINUS_BUILD_TESTS=OFF >/dev/null
	cmake --build build-fuzz -j$(JOBS) --target diagram_fuzz

fuzz: fuzz-build
	tests/fuzz/run $(FUZZ_SECONDS) $(FUZZ_SEED)

# A short fuzz run, as CI does after the tests, from a fixed seed: the same inputs each time.
fuzz-smoke:
	$(MAKE) fuzz FUZZ_SECONDS=30 FUZZ_SEED=1

clean:
	rm -rf $(BUILD) build-fuzz build-asan
