# Entry points for users and CI. `make demo` and `make test` install what is
# missing from Debian, configure, build (Release) and run.
BUILD_DIR  ?= build/release
ASAN_DIR   ?= build/asan
JOBS       ?= $(shell nproc)
CMAKE_ARGS ?=

# Debian packages the build, the tests and the plots need (paraview, xvfb and xauth: the
# test that runs ParaView's pvbatch on compact frames, in an X server of its own).
DEB_PACKAGES := cmake make g++ pkg-config libbullet-dev libeigen3-dev \
  libassimp-dev libvtk9-dev libgtest-dev libbenchmark-dev \
  libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev python3-matplotlib \
  paraview xvfb xauth
# One run over several processes (mpirun, srun; tests/mpi): Open MPI.
DEB_PACKAGES += libopenmpi-dev openmpi-bin
# The Python module (app/python) and its tests: pybind11 for the bindings, Python's headers,
# and numpy for the particle arrays.
DEB_PACKAGES += pybind11-dev python3-dev python3-numpy
# pvbatch's Python modules, Debian's python3-paraview, conflict with python3-vtk9, which
# libvtk9-dev needs: they are unpacked here (tests/CMakeLists.txt looks here) instead.
PARAVIEW_PYTHON_DIR := build/paraview-python

FUZZ_DIR     ?= build/fuzz
FUZZ_SECONDS ?= 60
# A fixed seed: the smoke run in `make test` mutates the corpus the same way on every
# machine, so it cannot fail by chance. Give another seed (or FUZZ_SEED=0, random) to explore.
FUZZ_SEED    ?= 1
# and a fixed number of inputs per fuzzer (about 20 s each here); FUZZ_SECONDS only caps
# a slow machine, which then runs a prefix of the same sequence.
# `make fuzz FUZZ_RUNS_MESH=40000 FUZZ_SEED=0` explores.
FUZZ_RUNS_SCENE ?= 200000
FUZZ_RUNS_MESH  ?= 2000

.PHONY: deps configure build demo test asan fuzz clean

# Installs only what dpkg does not report as installed.
deps:
	@missing=""; \
	for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'install ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "Installing missing Debian packages:$$missing"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing; \
	else echo "All Debian packages present."; fi
	@if [ ! -d $(PARAVIEW_PYTHON_DIR)/usr ]; then \
	  v=$$(dpkg-query -W -f='$${Version}' paraview 2>/dev/null); tmp=$$(mktemp -d); \
	  get() { (cd $$tmp && apt-get download -qq python3-paraview=$$v 2>/dev/null); }; \
	  if get || { apt-get update -qq && get; }; then \
	    mkdir -p $(PARAVIEW_PYTHON_DIR) && dpkg-deb -x $$tmp/python3-paraview_*.deb $(PARAVIEW_PYTHON_DIR) && \
	    echo "Unpacked python3-paraview $$v into $(PARAVIEW_PYTHON_DIR)"; \
	  else echo "python3-paraview could not be downloaded: the ParaView test will be skipped"; fi; \
	  rm -rf $$tmp; \
	fi

configure: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release -DCDEM_WERROR=ON $(CMAKE_ARGS)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	$(BUILD_DIR)/app/cdem run data/scenes/demo.toml --out out/demo --overwrite

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)
	@$(MAKE) --no-print-directory fuzz

# A bounded fuzz run of the scene parser and the mesh loader (libFuzzer, ASan, UBSan), from
# the committed corpus in tests/fuzz/corpus; new inputs go to the build folder (cleared
# first, so that every run starts from the committed corpus alone). Needs clang
# and libomp-dev (Debian); without them it says so and passes.
fuzz:
	@if command -v clang++ >/dev/null 2>&1 && dpkg-query -W -f='$${Status}' libomp-dev 2>/dev/null | grep -q 'install ok installed'; then \
	  CC=clang CXX=clang++ cmake -S . -B $(FUZZ_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCDEM_WERROR=ON \
	    -DCDEM_FUZZ=ON -DCDEM_BUILD_TESTS=OFF -DCDEM_BUILD_BENCH=OFF -DCDEM_BUILD_APP=OFF >/dev/null && \
	  cmake --build $(FUZZ_DIR) -j $(JOBS) --target scene_fuzzer mesh_fuzzer && \
	  for f in scene mesh; do \
	    if [ $$f = scene ]; then runs=$(FUZZ_RUNS_SCENE); else runs=$(FUZZ_RUNS_MESH); fi; \
	    rm -rf $(FUZZ_DIR)/found/$$f && mkdir -p $(FUZZ_DIR)/found/$$f && \
	    LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp $(FUZZ_DIR)/tests/fuzz/$${f}_fuzzer -seed=$(FUZZ_SEED) -runs=$$runs -max_total_time=$(FUZZ_SECONDS) -timeout=25 -max_len=65536 -print_final_stats=1 \
	      -artifact_prefix=$(FUZZ_DIR)/ $(FUZZ_DIR)/found/$$f tests/fuzz/corpus/$$f 2>$(FUZZ_DIR)/$$f.log || { tail -40 $(FUZZ_DIR)/$$f.log; exit 1; }; \
	    echo "fuzz $$f: $$(grep -o 'stat::number_of_executed_units: *[0-9]*' $(FUZZ_DIR)/$$f.log | grep -o '[0-9]*$$') inputs (seed $(FUZZ_SEED)), no failure"; \
	  done; \
	else echo "fuzz: skipped (needs clang++ and libomp-dev)"; fi

# The whole suite under AddressSanitizer and UndefinedBehaviorSanitizer.
asan: deps
	cmake -S . -B $(ASAN_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCDEM_WERROR=ON -DCDEM_SANITIZE=ON $(CMAKE_ARGS)
	cmake --build $(ASAN_DIR) -j $(JOBS)
	cd $(ASAN_DIR) && ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ctest --output-on-failure -j $(JOBS)

clean:
	rm -rf build
