# mikado: the two commands that do everything on a fresh machine are `make test` and
# `make figures`.
CARGO ?= cargo

.PHONY: test build figures quick bench fmt

build:
	$(CARGO) build --release

test:
	$(CARGO) test --release --all-targets

bench: build
	./target/release/mikado bench --out figures/bench.csv

fmt:
	$(CARGO) fmt
