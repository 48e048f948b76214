# The two set-up commands of the README: `make run` and `make test`.
CARGO ?= cargo
# Optimized test profile with debug assertions (see Cargo.toml).
PROFILE ?= test-opt
# One profile and one feature set for every target: the dependencies (OpenCV's generated
# bindings above all) are then built once, and clippy / rustdoc reuse their build scripts.
FEATURES ?= --all-features

.PHONY: deps build run test lint bench

deps:
	@bash .ci/install-deps.sh

build: deps
	$(CARGO) build --profile $(PROFILE) $(FEATURES) --all-targets

run: deps
	$(CARGO) run --profile $(PROFILE) $(FEATURES) -- run examples/scenarios/paper.toml --out results

test: deps
	$(CARGO) test --profile $(PROFILE) $(FEATURES) --all-targets
	$(CARGO) test --profile $(PROFILE) $(FEATURES) --doc

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --profile $(PROFILE) $(FEATURES) --all-targets -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --profile $(PROFILE) $(FEATURES) --no-deps

bench: deps
	$(CARGO) bench $(FEATURES)
