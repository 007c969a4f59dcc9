# blastfield — every entry point installs what it needs that is missing.
#   make test    native tests, lint, and the wasm32 build of the library
#   make bench   criterion benchmarks + target/bench-summary.json
#   make demo    the demonstration (see README)

SHELL := /bin/bash
CARGO ?= cargo
WASM_TARGET := wasm32-unknown-unknown
TARGET_DIR := $(or $(CARGO_TARGET_DIR),target)

.PHONY: all deps test test-native lint wasm-check bench demo clean

all: test

deps:
	@command -v $(CARGO) >/dev/null || { echo "cargo not found: install Rust with rustup"; exit 1; }
	@if command -v rustup >/dev/null; then \
	  rustup target list --installed | grep -qx $(WASM_TARGET) || rustup target add $(WASM_TARGET); \
	  rustup component list --installed | grep -q '^clippy' || rustup component add clippy; \
	  rustup component list --installed | grep -q '^rustfmt' || rustup component add rustfmt; \
	fi

test: deps lint test-native wasm-check

test-native:
	$(CARGO) test --release --all-targets
	$(CARGO) test --release --doc

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --release --all-targets -- -D warnings

# The library (simulation core, models, fracture) must build for the browser.
wasm-check: deps
	$(CARGO) build --release --lib --target $(WASM_TARGET)

bench: deps
	$(CARGO) bench --benches
	python3 scripts/bench_summary.py

demo: deps
	$(CARGO) run --release --bin blastfield -- demo

clean:
	$(CARGO) clean
