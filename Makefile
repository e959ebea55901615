# The two README commands:
#   make demo   install dependencies if missing, build release, run a full simulated search mission
#   make test   install dependencies if missing, build, run the whole test suite with ctest
# TEST_PRESET=ci turns warnings into errors (used by .ci/run).
TEST_PRESET ?= dev
JOBS ?= $(shell nproc)
DEMO_OUT ?= out/demo

.PHONY: demo test web-test ros-test slurm-test deps build-release build-test package bench asan fuzz valgrind soak format clean

deps:
	@scripts/install-deps.sh

build-release: deps
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS)

demo: build-release
	./build/release/apps/stem/stem run --out $(DEMO_OUT)
	@echo "demo outputs: $(DEMO_OUT)/ (summary.json, trajectory.csv, timings.csv, explored.csv, topdown.png)"

build-test: deps
	cmake --preset $(TEST_PRESET) >/dev/null
	cmake --build --preset $(TEST_PRESET) -j $(JOBS)

test: build-test
	ctest --test-dir build/$(TEST_PRESET) --output-on-failure -j $(JOBS) -LE '^ros$$'

# ROS 1 interface (docs/ros.md): the conversion unit tests and the tests with a real roscore on
# 127.0.0.1 (each on its own free port, started and stopped by the test by PID).
ros-test: build-test
	@test -x build/$(TEST_PRESET)/ros/stem_node || { echo "ros-test: ros/ was not built (ROS 1 packages missing? see the cmake output)"; exit 1; }
	ctest --test-dir build/$(TEST_PRESET) --output-on-failure -j $(JOBS) -L '^ros'

# Browser test of `stem view` (docs/viewer.md): records two short missions, serves them on
# 127.0.0.1 and drives Debian's chromium with puppeteer-core (web/test/).
WEB_TEST_OUT ?= build/$(TEST_PRESET)/web-test
web-test: build-test
	rm -rf $(WEB_TEST_OUT)
	./build/$(TEST_PRESET)/apps/stem/stem run --scene tests/data/mission/room.yaml --method stem \
	  --time-limit 30 --quiet --record --out $(WEB_TEST_OUT)/stem >/dev/null
	./build/$(TEST_PRESET)/apps/stem/stem run --scene tests/data/mission/room.yaml --method fuel-complete \
	  --time-limit 30 --quiet --record --out $(WEB_TEST_OUT)/fuel-complete >/dev/null
	@# --record must not change the episode: the same run without it flies the same frames.
	./build/$(TEST_PRESET)/apps/stem/stem run --scene tests/data/mission/room.yaml --method stem \
	  --time-limit 30 --quiet --out $(WEB_TEST_OUT)/stem-plain >/dev/null
	cmp $(WEB_TEST_OUT)/stem/trajectory.csv $(WEB_TEST_OUT)/stem-plain/trajectory.csv
	cmp $(WEB_TEST_OUT)/stem/explored.csv $(WEB_TEST_OUT)/stem-plain/explored.csv
	STEM_BIN=./build/$(TEST_PRESET)/apps/stem/stem STEM_WEB_DIR=build/$(TEST_PRESET)/web \
	  WEB_TEST_RECORDS=$(WEB_TEST_OUT)/stem,$(WEB_TEST_OUT)/fuel-complete WEB_TEST_OUT=$(WEB_TEST_OUT) \
	  node --test --test-concurrency=1 web/test/viewer.test.mjs

# `stem bench --shard i/n` as a Slurm array job on a private single-node cluster on 127.0.0.1
# (munged, slurmctld, slurmd started and stopped by the script, as root): the merge of the shards
# must equal a one-process run of the same episodes bit for bit (docs/bench.md).
# `make -o build-test slurm-test SLURM_TEST_STEM=path/to/stem` tests another binary without a build.
SLURM_TEST_STEM ?= ./build/$(TEST_PRESET)/apps/stem/stem
slurm-test: build-test
	scripts/slurm-test.sh $(SLURM_TEST_STEM)

# A Debian package of the release build installing under PACKAGE_PREFIX (docs/install.md).
PACKAGE_PREFIX ?= /usr
package: deps
	cmake --preset release -DCMAKE_INSTALL_PREFIX=$(PACKAGE_PREFIX) >/dev/null
	cmake --build --preset release -j $(JOBS)
	cd build/release && cpack -G DEB

bench: deps
	cmake --preset bench >/dev/null
	cmake --build --preset bench -j $(JOBS)

asan: deps
	cmake --preset asan >/dev/null
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)

# libFuzzer targets of every parser (clang; tests/fuzz, docs/robustness.md), FUZZ_SECONDS each.
FUZZ_SECONDS ?= 20
fuzz: deps
	cmake --preset fuzz >/dev/null
	cmake --build --preset fuzz -j $(JOBS) --target fuzz_targets
	scripts/run-fuzz.sh $(FUZZ_SECONDS)

# Valgrind memcheck of one short mission (3 s simulated, room scene; build of TEST_PRESET): any
# memcheck error or definite leak fails.
VALGRIND_OUT ?= out/valgrind
valgrind: deps
	cmake --preset $(TEST_PRESET) >/dev/null
	cmake --build --preset $(TEST_PRESET) -j $(JOBS) --target stem
	valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
	  --show-leak-kinds=definite --suppressions=tests/valgrind.supp \
	  ./build/$(TEST_PRESET)/apps/stem/stem run --scene tests/data/mission/room.yaml --method greedy \
	  --time-limit 3 --quiet --out $(VALGRIND_OUT)

# Soak: 50 consecutive episodes in one `stem bench --jobs 1` process with flat resident memory.
soak: build-release
	scripts/soak.sh ./build/release/apps/stem/stem 50 out/soak

format:
	find src apps tests bench -name '*.h' -o -name '*.cpp' | xargs clang-format -i

clean:
	rm -rf build
