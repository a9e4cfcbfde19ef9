# A thin wrapper over CMake: deps, build, test, demo. The build itself is CMakeLists.txt.
BUILD ?= build
JOBS ?= $(shell nproc)
SUDO := $(shell [ "$$(id -u)" -eq 0 ] || echo sudo)

# Debian packages the build and the tests need.
PACKAGES = cmake make g++ pkg-config \
  libeigen3-dev libsuitesparse-dev libopenblas0-pthread \
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev

.PHONY: deps build test demo clean

# Installs only what is missing; does nothing when everything is present.
deps:
	@missing=""; for p in $(PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	cmake --build $(BUILD) -j$(JOBS)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

# The paper's figure-2 network: the terminal network for the inverse of A(t).
demo: build
	$(BUILD)/terminus run diagrams/inverse_terminal.tdl

clean:
	rm -rf $(BUILD)
