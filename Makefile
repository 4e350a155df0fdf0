# The two commands a new user needs: `make run` and `make test`.
.PHONY: deps build python run test validate bench bench-wide asan soak paper format clean
JOBS ?= 2
FULL ?= 0
deps:
	@./scripts/install-deps.sh
build: deps
	@cmake --preset release >/dev/null
	@cmake --build --preset release -j $(JOBS)
# The Python module: build/python/hardshock (`PYTHONPATH=build/python /usr/bin/python3`).
python: build
	@cmake --build --preset release --target hardshock_python -j $(JOBS)
# The headline ensemble: 50 realizations (the paper's) take about 5 minutes on 2 cores.
REALIZATIONS ?= 50
run: build
	./build/bin/hardshock run --jobs $(JOBS) --set run.realizations=$(REALIZATIONS) --out runs/main
	./build/bin/hardshock analyze runs/main >/dev/null
	/usr/bin/python3 python/make_figures.py paper/main_run.json
test: build python
	cd build && ctest -LE validate --output-on-failure -j $(JOBS) --timeout 900
validate: build
	cd build && ctest -L validate --output-on-failure -j $(JOBS) --timeout 3000
# BENCH_CPU=K pins the benchmark to processor K (this VM's two vCPUs run up to 1.35x apart).
BENCH_CPU ?=
bench: build
	$(if $(BENCH_CPU),taskset -c $(BENCH_CPU)) ./build/bin/bench_engine
# The wide channel against the headline, PAIRS interleaved pairs with the memory probe beside them
# (bench/wide_channel.sh; pinned to BENCH_CPU, default 1; 35-90 s a pair here).
PAIRS ?= 5
bench-wide: build
	./bench/wide_channel.sh '$(PAIRS)' '$(or $(BENCH_CPU),1)'
soak: build
	./build/bin/soak --collisions $(or $(COLLISIONS),1e9)
asan: deps
	@cmake --preset asan >/dev/null
	@cmake --build --preset asan -j $(JOBS)
	cd build-asan && ctest -LE validate --output-on-failure -j $(JOBS) --timeout 1800
paper: build
	FULL=$(FULL) JOBS=$(JOBS) ./paper/run_paper.sh
format:
	clang-format -i $$(git ls-files -co --exclude-standard '*.cpp' '*.hpp')
clean:
	rm -rf build build-asan
