# The two commands of the README: `make demo` and `make test` (fresh Debian 12, as root).
JOBS  ?= $(shell nproc)
BUILD ?= build

.PHONY: all deps test-deps fuzz-deps build demo test test-asan fuzz bench format clean

all: build

deps:
	@scripts/install-deps.sh

test-deps:
	@scripts/install-deps.sh --test

fuzz-deps:
	@scripts/install-deps.sh --fuzz

build: deps
	@cmake -S . -B $(BUILD)/release -DCMAKE_BUILD_TYPE=Release -DGLOVEBAKE_TESTS=OFF -DGLOVEBAKE_BENCH=OFF >/dev/null
	@cmake --build $(BUILD)/release -j $(JOBS) --target glovebake glovebake_blender_draco

# The demo is rebuilt each time: --overwrite replaces the last one (glovebake demo refuses to
# overwrite a demo without it).

demo: build
	@$(BUILD)/release/cli/glovebake demo --output $(BUILD)/demo --overwrite

test: test-deps
	@cmake -S . -B $(BUILD)/test -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGLOVEBAKE_BENCH=OFF >/dev/null
	@cmake --build $(BUILD)/test -j $(JOBS)
	@cd $(BUILD)/test && ctest --output-on-failure -j $(JOBS)

# The same suite under AddressSanitizer + UndefinedBehaviorSanitizer. Debug keeps the asserts;
# -O1 (which ASan is designed for) keeps the leave-one-out evaluations inside ctest's timeout.
test-asan: test-deps
	@cmake -S . -B $(BUILD)/asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
	  -DGLOVEBAKE_SANITIZE=ON -DGLOVEBAKE_BENCH=OFF >/dev/null
	@cmake --build $(BUILD)/asan -j $(JOBS)
	@cd $(BUILD)/asan && LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 ctest --output-on-failure -j $(JOBS)

# libFuzzer targets for every reader (clang-14, build/fuzz), each run FUZZ_SECONDS on a scratch
# copy of its seeds in tests/fuzz/corpus (docs/fuzzing.md); fails on a crash, leak or timeout.
FUZZ_SECONDS ?= 60
fuzz: fuzz-deps
	@FUZZ_SECONDS=$(FUZZ_SECONDS) BUILD=$(BUILD) JOBS=$(JOBS) scripts/fuzz.sh

bench: deps
	@cmake -S . -B $(BUILD)/bench -DCMAKE_BUILD_TYPE=Release -DGLOVEBAKE_TESTS=OFF >/dev/null
	@cmake --build $(BUILD)/bench -j $(JOBS)

# Formats every C++ file with the repository's .clang-format (ctest Repository.Formatted checks it).
format:
	@git ls-files --cached --others --exclude-standard '*.cpp' '*.h' '*.inc' | xargs clang-format-14 -i

clean:
	rm -rf $(BUILD)
