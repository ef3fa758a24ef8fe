# utah: GNU Makefile.  Targets: all (default), demo, check, bench, report, regress, install
# PREFIX=DIR, fuzz, fuzz-long, mc-config, clean.  Options: SAN=1 (AddressSanitizer + UndefinedBehaviorSanitizer, in
# build/san), FEATURES="png exr cl assimp" (default: whatever pkg-config finds), VARIANT (a plain C
# twin, in build/VARIANT: nosimd, nowide, noint128), CC, PREFIX, FUZZ_SECONDS.
.SUFFIXES:
.DELETE_ON_ERROR:
.SECONDARY:
SHELL      := /bin/sh
CC         ?= cc
PKG_CONFIG ?= pkg-config
PREFIX     ?= /usr/local
FUZZ_SECONDS ?= 60

# The plain C twins of the run-time-chosen paths: nosimd (-DUT_NO_SIMD: no SSE2, AVX2 or
# AVX-512 code at all), nowide (-DUT_NO_WIDE: no AVX-512 or AVX2 rows), noint128 (-DUT_NO_INT128: the fixed
# path's 128-bit products and divisions in 64-bit pieces, as the kernels do them).
VARIANT_nosimd   := -DUT_NO_SIMD
VARIANT_nowide   := -DUT_NO_WIDE
VARIANT_noint128 := -DUT_NO_INT128
ifneq ($(VARIANT),)
ifeq ($(VARIANT_$(VARIANT)),)
$(error VARIANT may be nosimd, nowide or noint128, not '$(VARIANT)')
endif
BUILD      ?= build/$(VARIANT)$(if $(filter 1,$(SAN)),-san)
endif

ifeq ($(SAN),1)
BUILD      ?= build/san
SANFLAGS   := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
OPT        ?= -O1 -g
else
BUILD      ?= build
SANFLAGS   :=
OPT        ?= -O2 -g
endif

# ---- optional features, found by pkg-config -------------------------------------------
have = $(shell $(PKG_CONFIG) --exists $(1) 2>/dev/null && echo yes)
AUTO_FEATURES := $(if $(call have,libpng),png) $(if $(call have,OpenEXR),exr) \
                 $(if $(call have,OpenCL),cl) $(if $(call have,assimp),assimp)
FEATURES   ?= $(strip $(AUTO_FEATURES))
override FEATURES := $(sort $(FEATURES))
ifneq ($(filter-out png exr cl assimp,$(FEATURES)),)
$(error FEATURES may hold png, exr, cl and assimp only, not '$(filter-out png exr cl assimp,$(FEATURES))')
endif
FEAT_CFLAGS :=
FEAT_LIBS   :=
PC_REQUIRES :=
PC_LIBS     :=
ifneq ($(filter png,$(FEATURES)),)
ifneq ($(call have,libpng),yes)
$(error FEATURES names png but pkg-config finds no libpng: apt-get install libpng-dev)
endif
# zlib comes with libpng: gzip NRRD and compressed MetaImage volumes inflate through it
FEAT_CFLAGS += -DUT_HAVE_PNG -DUT_HAVE_ZLIB $(shell $(PKG_CONFIG) --cflags libpng)
FEAT_LIBS   += $(shell $(PKG_CONFIG) --libs libpng) -lz
PC_REQUIRES += libpng
PC_LIBS     += -lz
else
$(info utah: feature png is OFF (libpng not found or not in FEATURES): PNG output disabled; apt-get install libpng-dev)
endif
ifneq ($(filter exr,$(FEATURES)),)
ifneq ($(call have,OpenEXR),yes)
$(error FEATURES names exr but pkg-config finds no OpenEXR: apt-get install libopenexr-dev)
endif
# Only the C library (OpenEXRCore) is linked: keep -L and the OpenEXRCore entry of --libs.
EXR_LIBS    := $(shell $(PKG_CONFIG) --libs OpenEXR | tr ' ' '\n' | grep -E '^-L|OpenEXRCore') -lz
# -isystem: OpenEXR's headers use anonymous unions, which -pedantic C99 would warn about.
FEAT_CFLAGS += -DUT_HAVE_EXR $(patsubst -I%,-isystem %,$(shell $(PKG_CONFIG) --cflags-only-I OpenEXR))
FEAT_LIBS   += $(EXR_LIBS)
PC_REQUIRES += OpenEXR
else
$(info utah: feature exr is OFF (OpenEXR not found or not in FEATURES): EXR output disabled; apt-get install libopenexr-dev)
endif
ifneq ($(filter cl,$(FEATURES)),)
ifneq ($(call have,OpenCL),yes)
$(error FEATURES names cl but pkg-config finds no OpenCL: apt-get install ocl-icd-opencl-dev opencl-headers pocl-opencl-icd)
endif
FEAT_CFLAGS += -DUT_HAVE_CL -DCL_TARGET_OPENCL_VERSION=120 $(shell $(PKG_CONFIG) --cflags OpenCL)
FEAT_LIBS   += $(shell $(PKG_CONFIG) --libs OpenCL)
PC_REQUIRES += OpenCL
else
$(info utah: feature cl is OFF (OpenCL not found or not in FEATURES): --engine cl disabled; apt-get install ocl-icd-opencl-dev opencl-headers pocl-opencl-icd)
endif
ifneq ($(filter assimp,$(FEATURES)),)
ifneq ($(call have,assimp),yes)
$(error FEATURES names assimp but pkg-config finds no assimp: apt-get install libassimp-dev)
endif
# assimp is compiled against its headers and loaded at run time (dlopen) by the first file
# that needs it: a process that reads no such file never maps it or the C++ runtime it pulls
# in.  Its soname, read from the library pkg-config names, is what the loader asks for.
ASSIMP_LIBDIR := $(shell $(PKG_CONFIG) --variable=libdir assimp)
ASSIMP_SONAME := $(or $(shell objdump -p $(ASSIMP_LIBDIR)/libassimp.so 2>/dev/null | \
                          sed -n 's/^ *SONAME *//p'),libassimp.so)
FEAT_CFLAGS += -DUT_HAVE_ASSIMP $(patsubst -I%,-isystem %,$(shell $(PKG_CONFIG) --cflags assimp)) \
               -DUT_ASSIMP_SONAME='"$(ASSIMP_SONAME)"' -DUT_ASSIMP_LIBDIR='"$(ASSIMP_LIBDIR)"'
FEAT_LIBS   += -ldl
PC_LIBS     += -ldl
else
$(info utah: feature assimp is OFF (assimp not found or not in FEATURES): glTF, Collada, 3DS, FBX ... not read; apt-get install libassimp-dev)
endif

WARN     := -std=c99 -Wall -Wextra -pedantic -Wshadow -Wstrict-prototypes -Wmissing-prototypes
CFLAGS   ?= $(OPT)
# -fPIC: the same objects make the static and the shared library.
ALL_CFLAGS := $(WARN) $(CFLAGS) $(VARIANT_$(VARIANT)) $(SANFLAGS) -fPIC -Iinclude -Isrc \
              $(FEAT_CFLAGS) -MMD -MP
LDLIBS   := $(FEAT_LIBS) -lpthread -lm
ALL_LDFLAGS := $(SANFLAGS) $(LDFLAGS)

LIB_SRC  := $(sort $(wildcard src/*/*.c))
LIB_OBJ  := $(LIB_SRC:%.c=$(BUILD)/obj/%.o)
# The OpenCL kernels, embedded as byte arrays (tools/embed.sh): a static link needs no files.
CL_KERNELS := kernels/zbuf.cl kernels/ray.cl kernels/volume.cl
ifneq ($(filter cl,$(FEATURES)),)
LIB_OBJ  += $(BUILD)/obj/gen/cl_sources.o
endif
LIB      := $(BUILD)/libutah.a
# The shared library: libutah.so.VERSION with the soname libutah.so.SOVERSION (raised whenever
# a release breaks the binary interface).
VERSION   := 0.1.0
SOVERSION := 0
LIB_SO   := $(BUILD)/libutah.so.$(VERSION)
CLI      := $(BUILD)/utah

# Rebuild everything when the feature set or flags change.
STAMP    := $(BUILD)/.config
CONFIG_LINE := $(CC) $(ALL_CFLAGS) | $(FEATURES)
$(shell mkdir -p $(BUILD) && (test -f $(STAMP) && [ "`cat $(STAMP)`" = "$(CONFIG_LINE)" ] || echo "$(CONFIG_LINE)" > $(STAMP)))

.PHONY: all demo check test bench bench-report report install fuzz fuzz-long clean features contact-sheet spd-sheet regress mc-config
all: $(LIB) $(LIB_SO) $(CLI)

ifeq ($(V),1)
Q :=
else
Q := @
endif
$(BUILD)/obj/%.o: %.c $(STAMP)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(ALL_CFLAGS) -c $< -o $@

$(BUILD)/gen/cl_sources.c: $(CL_KERNELS) tools/embed.sh
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  EMBED   $(CL_KERNELS)")
	$(Q)sh tools/embed.sh $@ zbuf=kernels/zbuf.cl ray=kernels/ray.cl \
	    volume=kernels/volume.cl
# (cl_sources.c.d: the shared headers the kernels include, written by embed.sh)
-include $(BUILD)/gen/cl_sources.c.d
$(BUILD)/obj/gen/cl_sources.o: $(BUILD)/gen/cl_sources.c $(STAMP)
	@mkdir -p $(dir $@)
	$(Q)$(CC) $(ALL_CFLAGS) -c $< -o $@

$(LIB): $(LIB_OBJ)
	@rm -f $@
	@$(if $(Q),echo "  AR      $@")
	$(Q)ar rcs $@ $^

$(LIB_SO): $(LIB_OBJ) tools/libutah.map
	@$(if $(Q),echo "  LINK    $@")
	$(Q)$(CC) -shared $(ALL_LDFLAGS) -Wl,-soname,libutah.so.$(SOVERSION) \
	  -Wl,--version-script,tools/libutah.map -o $@ $(LIB_OBJ) $(LDLIBS)

CLI_OBJ  := $(BUILD)/obj/tools/utah.o $(BUILD)/obj/tools/cli_scene.o $(BUILD)/obj/tools/cli_tools.o \
            $(BUILD)/obj/tools/cli_batch.o $(BUILD)/obj/tools/cli_stats.o $(BUILD)/obj/tools/json.o \
            $(BUILD)/obj/tools/cli_signal.o $(BUILD)/obj/tools/cli_radiosity.o \
            $(BUILD)/obj/tools/cli_parse.o
$(CLI): $(CLI_OBJ) $(LIB)
	@$(if $(Q),echo "  LINK    $@")
	$(Q)$(CC) $(ALL_LDFLAGS) -o $@ $^ $(LDLIBS)

features:
	@echo "features: $(if $(FEATURES),$(FEATURES),none)"

# ---- demo -------------------------------------------------------------------------------
DEMO_SCENE := scenes/demo.utah
DEMO_OUT   := out/demo.$(if $(filter png,$(FEATURES)),png,ppm)
demo: $(CLI)
	@mkdir -p out
	$(CLI) render $(DEMO_SCENE) -o $(DEMO_OUT) --progress
	@echo "demo: wrote $(DEMO_OUT)$(if $(filter png,$(FEATURES)),, (PPM: libpng not built in; apt-get install libpng-dev for PNG))"

# The README's contact sheet: every sample scene in every raster mode.
CONTACT_SCENES := scenes/demo.utah scenes/cube.utah scenes/spot.utah scenes/tube.utah \
                  scenes/vase.utah scenes/building.utah scenes/quadric.utah
$(BUILD)/contact_sheet: examples/contact_sheet.c $(LIB)
	$(Q)$(CC) $(WARN) $(CFLAGS) $(SANFLAGS) -Iinclude $< $(LIB) -o $@ $(LDLIBS)
contact-sheet: $(BUILD)/contact_sheet
	$(BUILD)/contact_sheet docs/contact-sheet.$(if $(filter png,$(FEATURES)),png,ppm) 200 150 $(CONTACT_SCENES)

# src/volume/mc_config.c, marching cubes' configuration table, printed by tools/mc_config.c.
$(BUILD)/mc_config: tools/mc_config.c $(LIB)
	$(Q)$(CC) $(WARN) $(CFLAGS) -Iinclude -Isrc $< $(LIB) -o $@ $(LDLIBS)
mc-config: $(BUILD)/mc_config
	$(BUILD)/mc_config > $(BUILD)/mc_config.c && mv $(BUILD)/mc_config.c src/volume/mc_config.c

# The README's SPD sheet: the seven SPD benchmark scenes ray traced with --spd (512^2, shown
# at 256^2 per tile), from ../shared/data/nff/bench (SPD_DIR=... to point elsewhere).
SPD_DIR    ?= ../shared/data/nff/bench
SPD_SCENES := $(sort $(wildcard $(SPD_DIR)/*.nff))
$(BUILD)/spd_sheet: examples/spd_sheet.c $(LIB)
	$(Q)$(CC) $(WARN) $(CFLAGS) $(SANFLAGS) -Iinclude $< $(LIB) -o $@ $(LDLIBS)
spd-sheet: $(BUILD)/spd_sheet
	$(BUILD)/spd_sheet docs/spd-sheet.$(if $(filter png,$(FEATURES)),png,ppm) 256 4 $(SPD_SCENES)

# ---- tests ------------------------------------------------------------------------------
HAVE_CMOCKA := $(call have,cmocka)
CMOCKA_CFLAGS := $(if $(HAVE_CMOCKA),$(shell $(PKG_CONFIG) --cflags cmocka))
CMOCKA_LIBS   := $(if $(HAVE_CMOCKA),$(shell $(PKG_CONFIG) --libs cmocka))
ifeq ($(HAVE_CMOCKA),)
# without pkg-config (or its cmocka.pc): the header and -lcmocka where the compiler looks
HAVE_CMOCKA := $(shell printf '\043include <stdarg.h>\n\043include <stddef.h>\n\043include <stdint.h>\n\043include <setjmp.h>\n\043include <cmocka.h>\nint main(void) { return 0; }\n' | \
                 $(CC) -x c - -lcmocka -o /dev/null >/dev/null 2>&1 && echo yes)
CMOCKA_LIBS := $(if $(HAVE_CMOCKA),-lcmocka)
endif
UNIT_SRC  := $(sort $(wildcard test/unit/*.c test/hard/*.c))
UNIT_BIN  := $(if $(HAVE_CMOCKA),$(UNIT_SRC:test/%.c=$(BUILD)/test/%))
TEST_HELPER_OBJ := $(BUILD)/obj/test/helpers.o

$(BUILD)/obj/test/%.o: test/%.c $(STAMP)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(ALL_CFLAGS) $(CMOCKA_CFLAGS) -Itest -c $< -o $@

$(BUILD)/test/%: $(BUILD)/obj/test/%.o $(TEST_HELPER_OBJ) $(LIB)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LINK    $@")
	$(Q)$(CC) $(ALL_LDFLAGS) -o $@ $^ $(CMOCKA_LIBS) $(LDLIBS)

STAGE := $(BUILD)/stage
check: all $(UNIT_BIN)
	@rm -rf $(STAGE)
	@$(MAKE) --no-print-directory install PREFIX=$(abspath $(STAGE)) >/dev/null
	@BUILD=$(BUILD) CC="$(CC)" SANFLAGS="$(SANFLAGS)" HAVE_CMOCKA=$(HAVE_CMOCKA) \
	  FEATURES="$(FEATURES)" STAGE=$(abspath $(STAGE)) PKG_CONFIG=$(PKG_CONFIG) MAKE="$(MAKE)" \
	  sh test/run.sh $(UNIT_BIN)
test: check

# ---- image regression ------------------------------------------------------------------
# make regress: the cases of tools/regress.sh rendered by REGRESS_BASE (a git revision,
# default HEAD, built from `git archive` under build/regress) and by this tree's CLI, byte
# for byte.  REGRESS_CLI=PATH compares with a CLI built elsewhere instead (a build variant).
REGRESS_BASE ?= HEAD
REGRESS_DIR  := build/regress
regress: $(CLI)
ifeq ($(REGRESS_CLI),)
	@rm -rf $(REGRESS_DIR)/src && mkdir -p $(REGRESS_DIR)/src
	git archive $(REGRESS_BASE) | tar -x -C $(REGRESS_DIR)/src
	$(MAKE) --no-print-directory -C $(REGRESS_DIR)/src FEATURES="$(FEATURES)" build/utah >/dev/null
	sh tools/regress.sh $(REGRESS_ARGS) $(REGRESS_DIR) $(REGRESS_DIR)/src/build/utah $(CLI)
else
	sh tools/regress.sh $(REGRESS_ARGS) $(REGRESS_DIR) $(REGRESS_CLI) $(CLI)
endif

# ---- bench ------------------------------------------------------------------------------
BENCH_SRC := $(sort $(wildcard bench/*.c))
BENCH_BIN := $(BENCH_SRC:bench/%.c=$(BUILD)/bench/%)
# The llvmpipe peer row of bench_raster needs OSMesa (Debian libosmesa6-dev); without it the
# row is skipped with a printed reason.
HAVE_OSMESA := $(call have,osmesa)
BENCH_CFLAGS := $(if $(HAVE_OSMESA),-DUT_BENCH_OSMESA $(shell $(PKG_CONFIG) --cflags osmesa))
BENCH_LIBS   := $(if $(HAVE_OSMESA),$(shell $(PKG_CONFIG) --libs osmesa))
# The Embree 3 peer rows of bench_ray need its header and library (Debian libembree-dev, no
# pkg-config file: a header check); without them the rows are skipped with a printed reason.
# POV-Ray (Debian povray) is looked for at run time.
HAVE_EMBREE  := $(shell printf '\043include <embree3/rtcore.h>\n' | \
                  $(CC) -E -x c - >/dev/null 2>&1 && echo yes)
BENCH_CFLAGS += $(if $(HAVE_EMBREE),-DUT_BENCH_EMBREE)
BENCH_LIBS   += $(if $(HAVE_EMBREE),-lembree3)
$(BUILD)/obj/bench/%.o: bench/%.c $(STAMP)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(ALL_CFLAGS) $(BENCH_CFLAGS) -Ibench -c $< -o $@
$(BUILD)/bench/%: $(BUILD)/obj/bench/%.o $(LIB)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LINK    $@")
	$(Q)$(CC) $(ALL_LDFLAGS) -o $@ $^ $(BENCH_LIBS) $(LDLIBS)
bench: $(BENCH_BIN) $(CLI)
	@for b in $(BENCH_BIN); do $$b $(BENCH_ARGS) || exit 1; done
# make bench-report: the same tables into docs/bench/YYYY-MM-DD.md, headed by the machine,
# compiler, commit and features, and docs/bench/README.md (the index the README links).
BENCH_REPORT ?= docs/bench/$(shell date +%Y-%m-%d).md
bench-report: $(BENCH_BIN) $(CLI)
	@BENCH_ARGS="$(BENCH_ARGS)" CC="$(CC)" sh tools/bench_report.sh $(BENCH_REPORT) $(CLI) $(BENCH_BIN)

# make report: make bench's rows as CSV ($(BUILD)/bench.csv, made afresh unless REPORT_CSV
# names one), drawn by tools/report.sh (gnuplot) into docs/bench/YYYY-MM-DD-plots.md and its
# PNG plots beside it.
REPORT     ?= docs/bench/$(shell date +%Y-%m-%d)-plots.md
REPORT_CSV ?=
report: $(if $(REPORT_CSV),,$(BENCH_BIN) $(CLI))
ifeq ($(REPORT_CSV),)
	@rm -f $(BUILD)/bench.csv
	@for b in $(BENCH_BIN); do $$b --csv $(BUILD)/bench.csv $(BENCH_ARGS) || exit 1; done
	@sh tools/report.sh $(BUILD)/bench.csv $(REPORT)
else
	@sh tools/report.sh $(REPORT_CSV) $(REPORT)
endif
	@case $(REPORT) in docs/bench/*) sh tools/bench_report.sh --index docs/bench ;; esac

# ---- install ----------------------------------------------------------------------------
install: $(LIB) $(LIB_SO) $(CLI)
	mkdir -p $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/include/utah $(DESTDIR)$(PREFIX)/bin
	cp $(LIB) $(DESTDIR)$(PREFIX)/lib/libutah.a
	cp $(LIB_SO) $(DESTDIR)$(PREFIX)/lib/libutah.so.$(VERSION)
	ln -sf libutah.so.$(VERSION) $(DESTDIR)$(PREFIX)/lib/libutah.so.$(SOVERSION)
	ln -sf libutah.so.$(SOVERSION) $(DESTDIR)$(PREFIX)/lib/libutah.so
	cp include/utah.h $(DESTDIR)$(PREFIX)/include/utah.h
	cp include/utah/*.h $(DESTDIR)$(PREFIX)/include/utah/
	cp $(CLI) $(DESTDIR)$(PREFIX)/bin/utah
	printf '%s\n' 'prefix=$(PREFIX)' 'libdir=$${prefix}/lib' 'includedir=$${prefix}/include' '' \
	  'Name: utah' 'Description: plain C99 rendering library (raster, ray tracing, old hardware)' \
	  'Version: $(VERSION)' 'Cflags: -I$${includedir}' 'Libs: -L$${libdir} -lutah' \
	  'Libs.private: $(strip $(PC_LIBS)) -lpthread -lm' 'Requires.private: $(strip $(PC_REQUIRES))' \
	  > $(DESTDIR)$(PREFIX)/lib/pkgconfig/utah.pc

# ---- fuzz (clang libFuzzer) -------------------------------------------------------------
FUZZ_SRC := $(sort $(wildcard test/fuzz/fuzz_*.c))
FUZZ_BUILD := build/fuzz
FUZZ_CC  ?= clang
# PNG (and EXR) readers are fuzzed through the real libraries when they are built in.
FUZZ_FEAT_CFLAGS := $(if $(filter png,$(FEATURES)),-DUT_HAVE_PNG -DUT_HAVE_ZLIB $(shell $(PKG_CONFIG) --cflags libpng)) \
                    $(if $(filter exr,$(FEATURES)),-DUT_HAVE_EXR $(patsubst -I%,-isystem %,$(shell $(PKG_CONFIG) --cflags-only-I OpenEXR)))
FUZZ_FEAT_LIBS   := $(if $(filter png,$(FEATURES)),$(shell $(PKG_CONFIG) --libs libpng) -lz) \
                    $(if $(filter exr,$(FEATURES)),$(EXR_LIBS))
FUZZ_FLAGS := -std=c99 -g -O1 -fno-omit-frame-pointer -Iinclude -Isrc -DUT_FUZZ $(FUZZ_FEAT_CFLAGS)
FUZZ_OBJ   := $(LIB_SRC:%.c=$(FUZZ_BUILD)/obj/%.o)
FUZZ_BIN   := $(FUZZ_SRC:test/fuzz/%.c=$(FUZZ_BUILD)/%)
# The library is compiled once with fuzzer instrumentation (fuzzer-no-link), then linked into
# each target.
$(FUZZ_BUILD)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	@echo "  FUZZCC  $<"
	@$(FUZZ_CC) $(FUZZ_FLAGS) -fsanitize=fuzzer-no-link,address,undefined -MMD -MP -c $< -o $@
$(FUZZ_BUILD)/libutah-fuzz.a: $(FUZZ_OBJ)
	@rm -f $@
	@ar rcs $@ $^
$(FUZZ_BUILD)/fuzz_%: test/fuzz/fuzz_%.c test/fuzz/fuzz_reader.h $(FUZZ_BUILD)/libutah-fuzz.a
	@echo "  FUZZLD  $@"
	@$(FUZZ_CC) $(FUZZ_FLAGS) -fsanitize=fuzzer,address,undefined $< \
	  $(FUZZ_BUILD)/libutah-fuzz.a -o $@ $(FUZZ_FEAT_LIBS) -lpthread -lm
# Every target for $(1) seconds from its seeds (test/fuzz/seeds/FMT) and its corpus (kept in
# build/fuzz/corpus-NAME across runs); a failing input is saved as build/fuzz/NAME-crash-*.
# $(2) = 1: go on past a failing target and fail at the end (fuzz-long), else stop there.
define fuzz_run
	@fails=""; for f in $(FUZZ_BIN); do n=$$(basename $$f); \
	  mkdir -p $(FUZZ_BUILD)/corpus-$$n; \
	  echo "fuzz: $$n for $(1) s"; \
	  if $$f -max_total_time=$(1) -max_len=65536 -artifact_prefix=$(FUZZ_BUILD)/$$n- \
	    $(FUZZ_BUILD)/corpus-$$n test/fuzz/seeds/$${n#fuzz_} > $(FUZZ_BUILD)/$$n.log 2>&1; then \
	    grep -E '^Done|stat::number_of_executed_units' $(FUZZ_BUILD)/$$n.log | tail -1; \
	  else tail -40 $(FUZZ_BUILD)/$$n.log; \
	    echo "fuzz: $$n FAILED (input saved as $(FUZZ_BUILD)/$$n-crash-*; log $(FUZZ_BUILD)/$$n.log)"; \
	    fails="$$fails $$n"; [ "$(2)" = 1 ] || exit 1; fi; done; \
	[ -z "$$fails" ] || { echo "fuzz: failed:$$fails"; exit 1; }
endef
# make fuzz: FUZZ_SECONDS (default 60) per target, stopping at the first failure (CI runs it
# with 3 s, so that the targets keep building and the seeds keep passing).
fuzz: $(FUZZ_BIN)
	$(call fuzz_run,$(FUZZ_SECONDS))
# make fuzz-long: every target for FUZZ_SECONDS each, 600 unless given (two hours and more
# for the thirteen targets), reporting every failing target at the end.
FUZZ_LONG_SECONDS := $(if $(filter command line environment,$(origin FUZZ_SECONDS)),$(FUZZ_SECONDS),600)
fuzz-long: $(FUZZ_BIN)
	$(call fuzz_run,$(FUZZ_LONG_SECONDS),1)

clean:
	rm -rf build out

-include $(wildcard $(FUZZ_BUILD)/obj/src/*/*.d)
-include $(LIB_OBJ:.o=.d) $(wildcard $(BUILD)/obj/test/*.d $(BUILD)/obj/test/*/*.d $(BUILD)/obj/tools/*.d $(BUILD)/obj/bench/*.d)
