# flexascent — top-level build.  Out-of-tree objects in $(BUILD); pkg-config for every library.
#   make            build the programs and benchmarks (installs the missing build packages of
#                   deps/build.txt first: make deps)
#   make run        build, then the daemon on 127.0.0.1:8080 with its SQLite store in ./var
#   make test       every test suite (alias: check); installs deps/test.txt too (make deps-test)
# On a machine without make, ./bootstrap.sh run|test installs make with the rest, then runs these.
#   make bench      benchmarks (figures, not assertions)
#   make SANITIZER=address|undefined|thread test-unit
#   make install PREFIX=/usr/local DESTDIR=

PREFIX ?= /usr/local
BINDIR ?= $(PREFIX)/bin
SANITIZER ?=

ifeq ($(SANITIZER),)
BUILD ?= build
SANFLAGS :=
else ifneq ($(filter $(SANITIZER),address undefined thread),)
BUILD ?= build/$(SANITIZER)
SANFLAGS := -fsanitize=$(SANITIZER) -fno-omit-frame-pointer
ifeq ($(SANITIZER),undefined)
SANFLAGS += -fno-sanitize-recover=undefined
endif
else
$(error SANITIZER must be one of: address undefined thread (got '$(SANITIZER)'))
endif

CC ?= cc
PKG_CONFIG ?= pkg-config
WARNINGS := -Wall -Wextra -Wshadow -Wpointer-arith -Wstrict-prototypes -Wmissing-prototypes \
            -Wformat=2 -Wvla -Wno-unused-parameter
OPT ?= -O2 -g
# The engine's objects (the equations of motion, integrators, loads: where a flight's time
# goes) are built with ENGINE_OPT after OPT.  -O3 and -fno-math-errno (sqrt inlined: the
# engine never reads errno) leave every result bit for bit as at -O2 (no fast-math: IEEE
# operations in the same order) and cut the instructions of a campaign member by ~6 %
# (callgrind; docs/campaign.md "Speed").  `make ENGINE_OPT=` builds it as the rest.
ENGINE_OPT ?= -O3 -fno-math-errno
BASE_CFLAGS := -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE $(OPT) $(WARNINGS) \
               $(SANFLAGS) -MMD -MP -I.
ALL_CFLAGS = $(BASE_CFLAGS) $(PKG_CFLAGS) $(CFLAGS)
ALL_LDFLAGS = $(SANFLAGS) $(LDFLAGS)

# Libraries (pkg-config where the package ships a .pc file)
LAPACK_LIBS := $(shell $(PKG_CONFIG) --libs lapacke lapack blas 2>/dev/null || echo -llapacke -llapack -lblas)
CJSON_LIBS := $(shell $(PKG_CONFIG) --libs libcjson 2>/dev/null || echo -lcjson)
MHD_LIBS := $(shell $(PKG_CONFIG) --libs libmicrohttpd 2>/dev/null)
SQLITE_LIBS := $(shell $(PKG_CONFIG) --libs sqlite3 2>/dev/null)
ZSTD_LIBS := $(shell $(PKG_CONFIG) --libs libzstd 2>/dev/null || echo -lzstd)
RENDER_LIBS := $(shell $(PKG_CONFIG) --libs osmesa libpng freetype2 2>/dev/null)
CMOCKA_LIBS := $(shell $(PKG_CONFIG) --libs cmocka 2>/dev/null)
# one query per package: a package that is not installed (cmocka before make deps-test) must not
# empty the flags of the others
PKG_CFLAGS := $(foreach p,lapacke libcjson libmicrohttpd sqlite3 libzstd osmesa libpng freetype2 cmocka,\
                $(shell $(PKG_CONFIG) --cflags $(p) 2>/dev/null))

ENGINE_SRC := $(wildcard engine/*.c)
API_SRC := $(wildcard api/*.c)
RENDER_SRC := $(wildcard render/*.c)
SERVER_SRC := $(wildcard server/*.c)
# The flexascent binary links no renderer: `plot` runs flexascent-plot (cli/plot_exec.c), so
# the commands that draw nothing do not map OSMesa/LLVM at start-up.
PLOT_SRC := cli/cmd_plot.c cli/plot_main.c cli/io.c
CLI_SRC := $(filter-out cli/cmd_plot.c cli/plot_main.c,$(wildcard cli/*.c))
CAMPAIGN_SRC := $(wildcard campaign/*.c)
UNIT_SRC := $(wildcard tests/unit/test_*.c)
BENCH_SRC := $(wildcard bench/*.c)

obj = $(patsubst %.c,$(BUILD)/obj/%.o,$(1))

LIB_ENGINE := $(BUILD)/libfaengine.a
LIB_API := $(BUILD)/libfaapi.a
LIB_RENDER := $(BUILD)/libfarender.a
LIB_CAMPAIGN := $(BUILD)/libfacampaign.a
CLI_BIN := $(BUILD)/flexascent
PLOT_BIN := $(BUILD)/flexascent-plot
SERVER_BIN := $(BUILD)/flexascentd
UNIT_BINS := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(UNIT_SRC))
BENCH_BINS := $(patsubst bench/%.c,$(BUILD)/bench/%,$(BENCH_SRC))

# Link order: server/cli -> campaign, render -> api -> engine -> system libraries
LINK_ALL = $(LIB_CAMPAIGN) $(LIB_RENDER) $(LIB_API) $(LIB_ENGINE) $(RENDER_LIBS) $(CJSON_LIBS) $(LAPACK_LIBS) -lpthread -lm
LINK_NORENDER = $(LIB_CAMPAIGN) $(LIB_API) $(LIB_ENGINE) $(CJSON_LIBS) $(LAPACK_LIBS) -lpthread -lm

# A plain `make` builds everything (the first rule below would otherwise be the goal).
.DEFAULT_GOAL := all

# Wind library (issue 11, wind/wind.h): pure C11 on libc/libm, linked into every program.
WIND_SRC := $(wildcard wind/*.c)
LIB_WIND := $(BUILD)/libfawind.a
LINK_ALL += $(LIB_WIND) -lm
LINK_NORENDER += $(LIB_WIND) -lm
$(LIB_WIND): $(call obj,$(WIND_SRC))
	@mkdir -p $(dir $@)
	$(AR) rcs $@ $^
$(CLI_BIN) $(PLOT_BIN) $(SERVER_BIN) $(UNIT_BINS) $(BENCH_BINS): $(LIB_WIND)

# keep the object files of the test and bench programs (pattern-rule intermediates)
.SECONDARY:

.PHONY: all deps deps-test run test check test-unit test-cli test-campaign test-slurm \
        test-server test-openapi test-render test-ui bench \
        install uninstall clean golden asan ubsan fuzz

# Sub-makes build in parallel on every CPU unless the command line gave -j.
JOBS = $(if $(filter -j%,$(MAKEFLAGS)),,-j$(shell nproc 2>/dev/null || echo 1))

all: deps
	@$(MAKE) --no-print-directory $(JOBS) binaries

# programs and benchmarks need deps/build.txt; the unit tests need cmocka from deps/test.txt
.PHONY: binaries test-binaries
binaries: $(CLI_BIN) $(PLOT_BIN) $(SERVER_BIN) $(BENCH_BINS)
test-binaries: binaries $(UNIT_BINS)

deps:
	@sh scripts/deps.sh build
deps-test:
	@sh scripts/deps.sh test

$(BUILD)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -c $< -o $@

$(call obj,$(ENGINE_SRC)): ALL_CFLAGS += $(ENGINE_OPT)
$(LIB_ENGINE): $(call obj,$(ENGINE_SRC))
	@mkdir -p $(dir $@)
	$(AR) rcs $@ $^
$(LIB_API): $(call obj,$(API_SRC))
	@mkdir -p $(dir $@)
	$(AR) rcs $@ $^
$(LIB_RENDER): $(call obj,$(RENDER_SRC))
	@mkdir -p $(dir $@)
	$(AR) rcs $@ $^
$(LIB_CAMPAIGN): $(call obj,$(CAMPAIGN_SRC))
	@mkdir -p $(dir $@)
	$(AR) rcs $@ $^

# Browser UI (issue 6): ui/* embedded as byte arrays by scripts/embed.sh into a generated
# header that server/ui_assets.c includes; editing a file under ui/ rebuilds that one object.
UI_FILES := $(sort $(wildcard ui/*.html ui/*.js ui/*.css))
$(BUILD)/gen/ui_assets.gen.h: scripts/embed.sh $(UI_FILES)
	sh scripts/embed.sh $@ $(UI_FILES)
$(BUILD)/obj/server/ui_assets.o: $(BUILD)/gen/ui_assets.gen.h
$(BUILD)/obj/server/ui_assets.o: PKG_CFLAGS += -I$(BUILD)/gen
# The OpenAPI document (GET /api): its one home is server/openapi.json, embedded the same way.
$(BUILD)/gen/openapi.gen.h: scripts/embed.sh server/openapi.json
	sh scripts/embed.sh -m OPENAPI_ASSET_TABLE -p /api/ $@ server/openapi.json
$(BUILD)/obj/server/openapi.o: $(BUILD)/gen/openapi.gen.h
$(BUILD)/obj/server/openapi.o: PKG_CFLAGS += -I$(BUILD)/gen

$(CLI_BIN): $(call obj,$(CLI_SRC)) $(LIB_CAMPAIGN) $(LIB_API) $(LIB_ENGINE)
	$(CC) $(ALL_LDFLAGS) -o $@ $(call obj,$(CLI_SRC)) $(LINK_NORENDER)

$(PLOT_BIN): $(call obj,$(PLOT_SRC)) $(LIB_CAMPAIGN) $(LIB_RENDER) $(LIB_API) $(LIB_ENGINE)
	$(CC) $(ALL_LDFLAGS) -o $@ $(call obj,$(PLOT_SRC)) $(LINK_ALL)

$(SERVER_BIN): $(call obj,$(SERVER_SRC)) $(LIB_CAMPAIGN) $(LIB_RENDER) $(LIB_API) $(LIB_ENGINE)
	$(CC) $(ALL_LDFLAGS) -o $@ $(call obj,$(SERVER_SRC)) $(LINK_ALL) $(MHD_LIBS) $(SQLITE_LIBS) $(ZSTD_LIBS)

# Unit tests may reach internal headers of any layer; each links everything it might need.
# A test of a server file names its object here (the daemon itself is not a library).
$(BUILD)/tests/test_cpus: UNIT_SERVER_OBJS := $(BUILD)/obj/server/cpus.o
$(BUILD)/tests/test_cpus: $(BUILD)/obj/server/cpus.o
$(BUILD)/tests/test_negotiate: UNIT_SERVER_OBJS := $(BUILD)/obj/server/negotiate.o
$(BUILD)/tests/test_negotiate: $(BUILD)/obj/server/negotiate.o
$(BUILD)/tests/%: $(BUILD)/obj/tests/unit/%.o $(LIB_CAMPAIGN) $(LIB_RENDER) $(LIB_API) $(LIB_ENGINE)
	@mkdir -p $(dir $@)
	$(CC) $(ALL_LDFLAGS) -o $@ $< $(UNIT_SERVER_OBJS) $(LINK_ALL) $(CMOCKA_LIBS)

$(BUILD)/bench/%: $(BUILD)/obj/bench/%.o $(LIB_CAMPAIGN) $(LIB_RENDER) $(LIB_API) $(LIB_ENGINE)
	@mkdir -p $(dir $@)
	$(CC) $(ALL_LDFLAGS) -o $@ $< $(LINK_ALL)

# libFuzzer on the spec parser (tests/fuzz): api and engine rebuilt with clang, AddressSanitizer
# and UndefinedBehaviorSanitizer; a FUZZ_SECONDS smoke run from the seeds in the tree (copied:
# the tree's corpus is not changed).  make fuzz FUZZ_SECONDS=3600 for a long run.
FUZZ_CC ?= clang-14
FUZZ_SECONDS ?= 25
FUZZ_DIR := $(BUILD)/fuzz
FUZZ_FLAGS := -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
              -fno-omit-frame-pointer -O1 -g
FUZZ_OBJ := $(patsubst %.c,$(FUZZ_DIR)/obj/%.o,$(API_SRC) $(ENGINE_SRC) $(WIND_SRC))
$(FUZZ_DIR)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	$(FUZZ_CC) -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -I. $(PKG_CFLAGS) \
	  $(subst fuzzer$(comma),fuzzer-no-link$(comma),$(FUZZ_FLAGS)) -c $< -o $@
comma := ,
$(FUZZ_DIR)/fuzz_spec: tests/fuzz/fuzz_spec.c $(FUZZ_OBJ)
	$(FUZZ_CC) -std=c11 -I. $(PKG_CFLAGS) $(FUZZ_FLAGS) -o $@ $^ $(CJSON_LIBS) $(LAPACK_LIBS) -lm
fuzz: deps $(FUZZ_DIR)/fuzz_spec
	@rm -rf $(FUZZ_DIR)/corpus && mkdir -p $(FUZZ_DIR)/corpus && cp tests/fuzz/seeds/* $(FUZZ_DIR)/corpus/
	$(FUZZ_DIR)/fuzz_spec -max_total_time=$(FUZZ_SECONDS) -max_len=65536 -timeout=10 \
	  -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix=$(FUZZ_DIR)/ $(FUZZ_DIR)/corpus

run: all
	$(SERVER_BIN) --listen 127.0.0.1:8080 --data ./var

# Every suite; each runner ends with "N passed, N failed"; tests/run.sh sums them.
test: deps-test
	@$(MAKE) --no-print-directory $(JOBS) test-binaries
	@BUILD=$(BUILD) bash tests/run.sh all
check: test

test-unit: deps-test
	@$(MAKE) --no-print-directory $(JOBS) $(UNIT_BINS)
	@BUILD=$(BUILD) bash tests/run.sh unit

test-cli test-campaign test-slurm test-server test-openapi test-render test-ui: deps-test
	@$(MAKE) --no-print-directory $(JOBS) binaries
	@BUILD=$(BUILD) bash tests/run.sh $(patsubst test-%,%,$@)

bench: all
	@BUILD=$(BUILD) bash bench/run.sh

golden: all
	@BUILD=$(BUILD) bash tests/render/regen-golden.sh

install: all
	install -d $(DESTDIR)$(BINDIR)
	install -m 755 $(CLI_BIN) $(PLOT_BIN) $(SERVER_BIN) $(DESTDIR)$(BINDIR)/

uninstall:
	rm -f $(DESTDIR)$(BINDIR)/flexascent $(DESTDIR)$(BINDIR)/flexascent-plot $(DESTDIR)$(BINDIR)/flexascentd

clean:
	rm -rf build

-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
