# The two set-up commands of the README: `make run` and `make test`.
CARGO ?= cargo
# Optimized test profile with debug assertions (see Cargo.toml).
PROFILE ?= test-opt

.PHONY: deps build run test lint bench

deps:
	@bash .ci/install-deps.sh

build: deps
	$(CARGO) build --profile $(PROFILE) --all-targets

run: deps
	$(CARGO) run --profile $(PROFILE) -- run examples/scenarios/paper.toml --out results

test: deps
	$(CARGO) test --profile $(PROFILE) --all-targets
	$(CARGO) test --profile $(PROFILE) --doc

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --all-targets --all-features -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --no-deps --all-features

bench: deps
	$(CARGO) bench
