# blastfield — every entry point installs what it needs that is missing (see README).
#   make demo    build the browser demo and serve it on 127.0.0.1 (prints the URL)
#   make test    lint, native tests (incl. lavapipe rendering), wasm tests in headless
#                Chromium, end-to-end page tests on WebGL2 and WebGPU
#   make bench   criterion benchmarks + browser benchmark → target/bench-summary.json
#   make soak    100 000 random parameter sets, 10 s of simulated time each; prints counts
#   make fuzz    cargo-fuzz on random user-action scripts and on the glTF loader
#   make docs    regenerates docs/parameters.md (from the table) and docs/fig3.png (the strip)

SHELL := /bin/bash
.DELETE_ON_ERROR:
CARGO ?= cargo
WASM_TARGET := wasm32-unknown-unknown
TARGET_DIR := $(or $(CARGO_TARGET_DIR),target)
WASM_PROFILE := wasm-release
WASM_FILE := $(TARGET_DIR)/$(WASM_TARGET)/$(WASM_PROFILE)/blastfield.wasm
PORT ?= 8080
# The CLI must equal the wasm-bindgen crate in Cargo.lock.
WASM_BINDGEN_VERSION := $(shell sed -n '/^name = "wasm-bindgen"$$/{n;s/version = "\(.*\)"/\1/p}' Cargo.lock)
export PATH := $(HOME)/.cargo/bin:$(PATH)

NPM_DIR := $(TARGET_DIR)/npm/blastfield

.PHONY: all deps rust-deps tools node-deps system-deps test test-native test-nogpu test-wasm test-e2e lint wasm-check web web-bench npm demo bench bench-gpu soak fuzz docs clean

all: test

rust-deps:
	@command -v $(CARGO) >/dev/null || { echo "cargo not found: install Rust with rustup"; exit 1; }
	@if command -v rustup >/dev/null; then \
	  rustup target list --installed | grep -qx $(WASM_TARGET) || rustup target add $(WASM_TARGET); \
	  rustup component list --installed | grep -q '^clippy' || rustup component add clippy; \
	  rustup component list --installed | grep -q '^rustfmt' || rustup component add rustfmt; \
	fi

# Chromium + driver for browser tests, lavapipe (software Vulkan) for native render tests.
system-deps:
	@need=""; \
	command -v chromium >/dev/null || need="$$need chromium"; \
	command -v chromedriver >/dev/null || need="$$need chromium-driver"; \
	ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 || need="$$need mesa-vulkan-drivers libvulkan1 libegl1 libgl1-mesa-dri libegl-mesa0"; \
	if [ -n "$$need" ]; then \
	  echo "installing:$$need"; \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$need; \
	  else sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$need; fi; \
	fi

# wasm-bindgen CLI pinned to Cargo.lock (no --locked: its lock file wants a crate the
# registry lacks); it brings wasm-bindgen-test-runner, cargo's runner for the wasm tests
# (.cargo/config.toml).
tools: rust-deps
	@if [ "$$(wasm-bindgen --version 2>/dev/null | cut -d' ' -f2)" != "$(WASM_BINDGEN_VERSION)" ] \
	  || [ "$$(wasm-bindgen-test-runner --version 2>/dev/null | cut -d' ' -f2)" != "$(WASM_BINDGEN_VERSION)" ]; then \
	  $(CARGO) install wasm-bindgen-cli --version $(WASM_BINDGEN_VERSION) --force; fi

node-deps:
	@[ -x node_modules/.bin/wasm-opt ] && [ -d node_modules/playwright-core ] && [ -d node_modules/gltf-validator ] && [ -x node_modules/.bin/tsc ] && [ -d node_modules/three ] && [ -d node_modules/draco3d ] && [ -d node_modules/gltfpack ] || npm install --no-audit --no-fund

deps: rust-deps system-deps tools node-deps

# ---- browser build ----------------------------------------------------------------------

# Two builds from one source: www/pkg-webgpu (WebGPU only, without wgpu's GL back end: about a
# quarter of the size; the widget takes it where WebGPU works) and www/pkg (WebGL2 only, feature
# `webgl2`: wgpu's GL back end without its WebGPU back end or naga's WGSL front end, the shaders
# going in as naga IR that build.rs makes). The first is remade only when a source changed, as
# `make npm` ships it too.
WEBGPU_PKG := www/pkg-webgpu/blastfield_bg.wasm
WEB_SOURCES := Cargo.toml Cargo.lock build.rs $(shell find src shaders -type f 2>/dev/null)

$(WEBGPU_PKG): $(WEB_SOURCES) | rust-deps tools node-deps
	$(CARGO) rustc --profile $(WASM_PROFILE) --lib --crate-type cdylib --target $(WASM_TARGET) --no-default-features --features web
	rm -rf www/pkg-webgpu
	wasm-bindgen --target web --out-dir www/pkg-webgpu $(WASM_FILE)
	node_modules/.bin/wasm-opt -Oz www/pkg-webgpu/blastfield_bg.wasm -o www/pkg-webgpu/blastfield_bg.wasm

# The loading worker's core build (www/cut-worker.js): the loader and the cut, no wgpu.
CORE_PKG := www/pkg-core/blastfield_bg.wasm

$(CORE_PKG): $(WEB_SOURCES) | rust-deps tools node-deps
	$(CARGO) rustc --profile $(WASM_PROFILE) --lib --crate-type cdylib --target $(WASM_TARGET) --no-default-features --features worker
	rm -rf www/pkg-core
	wasm-bindgen --target web --out-dir www/pkg-core $(WASM_FILE)
	node_modules/.bin/wasm-opt -Oz www/pkg-core/blastfield_bg.wasm -o www/pkg-core/blastfield_bg.wasm

# Google's Draco decoder (the draco3d package) for www/draco.js, which the widget imports only
# for files that use KHR_draco_mesh_compression. draco3d ships one decoder: a universal
# Emscripten build (browser, worker, Node: draco_decoder_nodejs.js, renamed here) and its wasm.
# Copied once; recopied only when the package changes.
DRACO_FILES := www/draco/draco_decoder.js www/draco/draco_decoder.wasm

node_modules/draco3d/draco_decoder_nodejs.js node_modules/draco3d/draco_decoder.wasm: | node-deps

www/draco/draco_decoder.js: node_modules/draco3d/draco_decoder_nodejs.js
	@mkdir -p $(@D)
	cp $< $@

www/draco/draco_decoder.wasm: node_modules/draco3d/draco_decoder.wasm
	@mkdir -p $(@D)
	cp $< $@

# The WebGL2 build (www/pkg), the page's fallback and the npm package's main module.
WEBGL_PKG := www/pkg/blastfield_bg.wasm

$(WEBGL_PKG): $(WEB_SOURCES) | rust-deps tools node-deps
	$(CARGO) rustc --profile $(WASM_PROFILE) --lib --crate-type cdylib --target $(WASM_TARGET) --no-default-features --features webgl2
	rm -rf www/pkg
	wasm-bindgen --target web --out-dir www/pkg $(WASM_FILE)
	node_modules/.bin/wasm-opt -Oz www/pkg/blastfield_bg.wasm -o www/pkg/blastfield_bg.wasm

# Each build is remade only when a source changed (a failed recipe deletes its half-made file).
web: rust-deps tools node-deps $(WEBGL_PKG) $(WEBGPU_PKG) $(CORE_PKG) $(DRACO_FILES)
	@ls -l $(WEBGL_PKG) $(WEBGPU_PKG) $(CORE_PKG) | awk '{printf "%s: %d bytes\n", $$9, $$5}'

# The npm package, from `make web`'s builds (scripts/npm_package.mjs says what goes in), packed.
npm: web
	rm -rf $(NPM_DIR)
	node scripts/npm_package.mjs $(NPM_DIR)
	cd $(NPM_DIR) && npm pack --pack-destination ..

# The same build with the benchmark entry points (`--features bench-exports`), for `make bench`
# only: the shipped www/pkg leaves them out.
web-bench: rust-deps tools node-deps
	$(CARGO) rustc --profile $(WASM_PROFILE) --lib --crate-type cdylib --target $(WASM_TARGET) --features bench-exports
	rm -rf www/pkg-bench
	wasm-bindgen --target web --out-dir www/pkg-bench $(WASM_FILE)
	node_modules/.bin/wasm-opt -Oz www/pkg-bench/blastfield_bg.wasm -o www/pkg-bench/blastfield_bg.wasm

demo: web
	@echo "blastfield demo: http://127.0.0.1:$(PORT)/   (Ctrl-C stops the server)"
	python3 -m http.server $(PORT) --bind 127.0.0.1 --directory www

# ---- tests ------------------------------------------------------------------------------

# Each phase in turn, timed; the durations are printed at the end (and kept in
# target/test-phases.txt), also when a phase fails.
# (No wasm-check: test-wasm builds the same library for wasm32; lint's clippy checks it.)
TEST_PHASES := deps lint test-native test-nogpu web npm test-wasm test-e2e
test:
	@mkdir -p $(TARGET_DIR); : > $(TARGET_DIR)/test-phases.txt; start=$$(date +%s); rc=0; \
	for phase in $(TEST_PHASES); do \
	  t0=$$(date +%s); $(MAKE) --no-print-directory $$phase || rc=$$?; \
	  printf '%-12s %5d s\n' $$phase $$(( $$(date +%s) - t0 )) >> $(TARGET_DIR)/test-phases.txt; \
	  [ $$rc -eq 0 ] || break; \
	done; \
	printf '%-12s %5d s\n' total $$(( $$(date +%s) - start )) >> $(TARGET_DIR)/test-phases.txt; \
	echo "make test: time per phase"; cat $(TARGET_DIR)/test-phases.txt; \
	[ $$rc -eq 0 ] && echo "make test: every phase passed" || echo "make test: failed in $$phase"; exit $$rc

# No function over 100 lines (clippy.toml), in every build: default, browser, no GPU.
CLIPPY_DENY := -D warnings -D clippy::too_many_lines
lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --release --all-targets -- $(CLIPPY_DENY)
	$(CARGO) clippy --release --lib --target $(WASM_TARGET) -- $(CLIPPY_DENY)
	$(CARGO) clippy --release --lib --target $(WASM_TARGET) --no-default-features --features web -- $(CLIPPY_DENY)
	$(CARGO) clippy --release --lib --target $(WASM_TARGET) --no-default-features --features webgl2 -- $(CLIPPY_DENY)
	$(CARGO) clippy --release --lib --target $(WASM_TARGET) --no-default-features --features worker -- $(CLIPPY_DENY)
	$(CARGO) clippy --release --all-targets --no-default-features -- $(CLIPPY_DENY)

test-native:
	$(CARGO) test --release --all-targets
	$(CARGO) test --release --doc

# The layers below the renderer build and pass their tests without the GPU and web features,
# and that build's dependency tree holds no wgpu.
test-nogpu:
	$(CARGO) test --release --no-default-features
	@if $(CARGO) tree --no-default-features -e normal --prefix none | grep -q '^wgpu'; then \
	  echo "wgpu is in the --no-default-features build"; exit 1; fi
	@echo "no-default-features: no wgpu in the dependency tree"

wasm-check: rust-deps
	$(CARGO) build --release --lib --target $(WASM_TARGET)

# The core's tests and the renderer in headless Chromium: wasm-bindgen-test-runner is cargo's
# runner for wasm32 (.cargo/config.toml); webdriver.json has Chromium's flags.
test-wasm: deps
	CHROMEDRIVER="$$(command -v chromedriver)" WASM_BINDGEN_TEST_TIMEOUT=300 $(CARGO) test --release --target $(WASM_TARGET) --test wasm

test-e2e: node-deps system-deps
	BLASTFIELD_NPM_DIR=$(abspath $(TARGET_DIR)/npm) node --test tests/e2e/

# ---- benchmarks -------------------------------------------------------------------------

bench: deps web web-bench
	$(CARGO) bench --benches
	node tests/e2e/bench.mjs
	python3 scripts/bench_summary.py

# Only the GPU's figures (compute shaders), on whatever adapter this machine has: a machine
# with a real GPU takes them in one command. Merged into target/bench-summary.json.
bench-gpu: rust-deps system-deps
	$(CARGO) bench --bench gpu
	python3 scripts/bench_summary.py

# The parameter property of `make test` at full size: every accepted set must stay finite.
SOAK_SETS ?= 100000
SOAK_SECONDS ?= 10
soak: rust-deps
	BLASTFIELD_SOAK_SETS=$(SOAK_SETS) BLASTFIELD_SOAK_SECONDS=$(SOAK_SECONDS) \
	  $(CARGO) test --release --test sim_params_property -- --nocapture

# cargo-fuzz (nightly) on the session's action scripts (safe Rust: no sanitizer, and no
# comparison tracing, which cost two thirds of the rate on this numeric code) and on
# the glTF loader, FUZZ_SECONDS each.
FUZZ_SECONDS ?= 600
fuzz: rust-deps
	@command -v cargo-fuzz >/dev/null || $(CARGO) install cargo-fuzz --locked
	@rustup toolchain list | grep -q '^nightly' || rustup toolchain install nightly --profile minimal
	cd fuzz && $(CARGO) +nightly fuzz run --sanitizer none --no-trace-compares session_actions -- -max_total_time=$(FUZZ_SECONDS)
	cd fuzz && $(CARGO) +nightly fuzz run load_gltf -- -max_total_time=$(FUZZ_SECONDS)

# docs/parameters.md from the parameter table; docs/fig3.png and docs/fig3-side.png: the
# teapot at the paper's t = 0.14, 0.28, 0.45 s from the start view and level with its
# mid-height (lavapipe draws them without a GPU).
docs: rust-deps system-deps
	$(CARGO) run --release --bin blastfield -- params > docs/parameters.md
	$(CARGO) run --release --bin blastfield -- figure teapot --size 480x270 --out docs/fig3.png
	$(CARGO) run --release --bin blastfield -- figure teapot --size 480x270 --view side --out docs/fig3-side.png

clean:
	$(CARGO) clean
	rm -rf www/pkg www/pkg-webgpu www/pkg-bench www/draco
