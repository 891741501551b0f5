# mikado: the two commands that do everything on a fresh machine are `make test` and
# `make figures`.
CARGO ?= cargo
# The binary cargo builds, wherever CARGO_TARGET_DIR puts it.
MIKADO = $(or $(CARGO_TARGET_DIR),target)/release/mikado

.PHONY: test build figures verify quick verify-quick status bench fmt

build:
	$(CARGO) build --release

test:
	$(CARGO) test --release --all-targets

# The paper's figures (profile `paper` of pipeline.toml) into figures/paper/, with their
# CSV data, captions and audit manifest. Cached artifacts (cache/) are reused.
figures: build
	$(MIKADO) run --profile paper

# The paper's claims judged on the paper profile's data: figures/paper/claims.md (with
# claims.csv and mirror.csv); computes what is missing. A failed claim is a result (exit
# 0); `mikado verify --strict` exits 1 when a registered reading fails.
verify: build
	$(MIKADO) verify --profile paper

# The reduced profile (CI size) into figures/quick/.
quick: build
	$(MIKADO) run --profile quick

verify-quick: build
	$(MIKADO) verify --profile quick

status: build
	$(MIKADO) status --profile paper

bench: build
	$(MIKADO) bench --out figures/bench.csv

fmt:
	$(CARGO) fmt
