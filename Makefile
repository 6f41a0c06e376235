# Thin wrapper over CMake. `make run` installs what is missing, builds and writes the default r-table;
# `make test` builds and runs the whole suite through ctest.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all build deps run test tables bench accuracy sanitize mpi test-mpi clean

all: build

deps:
	@scripts/install-deps.sh

# Configure every time: cheap, and it keeps the git commit in the provenance current.
build:
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > /tmp/roadbrdf-configure.$$$$.log 2>&1 || (cat /tmp/roadbrdf-configure.$$$$.log; exit 1)
	@cmake --build $(BUILD) -j $(JOBS)

run: deps build
	$(BUILD)/roadbrdf rtable -o default-rtable.h5

test: deps build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

tables: build
	scripts/make-tables.sh $(BUILD)/roadbrdf
	$(BUILD)/roadbrdf plan --write-size-table tables/second-order-size.csv

bench: build
	@cmake --build $(BUILD) -j $(JOBS) --target benchmarks
	scripts/bench.sh $(BUILD) $(BENCH_ARGS)

# Accuracy versus time (README): CSV and PNG for the default and the very rough surface in docs/accuracy/.
accuracy: build
	$(BUILD)/roadbrdf accuracy --csv docs/accuracy/default.csv --png docs/accuracy/default.png --quiet
	$(BUILD)/roadbrdf accuracy docs/accuracy/very-rough.json --csv docs/accuracy/very-rough.csv --png docs/accuracy/very-rough.png --quiet

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer (halt on the first error). -O1 and line
# tables only (-g1): the build is the cost here (CI budget), and a stack trace needs no more.
sanitize:
	$(MAKE) test BUILD=build-sanitize CMAKE_FLAGS="-DROADBRDF_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO='-O1 -g1' -DCMAKE_C_FLAGS_RELWITHDEBINFO='-O1 -g1'"

# The MPI build beside the serial one (docs/scaling.md): build-mpi/roadbrdf against OpenMPI and parallel HDF5,
# whose packages the install script adds when asked (without the fit companion: fits run in the serial build). The
# serial build, `make run` and `make test` need none of it.
mpi:
	@scripts/install-deps.sh --mpi
	@cmake -S . -B build-mpi -DCMAKE_BUILD_TYPE=Release -DROADBRDF_MPI=ON -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON $(CMAKE_FLAGS) > /tmp/roadbrdf-configure-mpi.$$$$.log 2>&1 || (cat /tmp/roadbrdf-configure-mpi.$$$$.log; exit 1)
	@cmake --build build-mpi -j $(JOBS) --target roadbrdf

# The MPI tests: every distributed run against the serial one, with 1, 2 and 3 ranks (tests/mpi/run.sh).
test-mpi: mpi build
	tests/mpi/run.sh build-mpi/roadbrdf $(BUILD)/roadbrdf

clean:
	rm -rf $(BUILD) build-sanitize build-fuzz build-mpi
