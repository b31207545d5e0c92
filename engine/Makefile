# engine/Makefile -- builds bin/hdmd (and, on request, its float and long double twins).
#
#   make                      optimised double-precision engine: bin/hdmd
#   make OPTFLAGS=-O0         the same source, slow (for checks of the benchmark gate)
#   make all-precisions       bin/hdmd, bin/hdmd-float, bin/hdmd-longdouble
#   make lib                  build/libhdmd.a (for C unit tests)
#   make debug                bin/hdmd-debug: checks sim.h's invariants at every event
#   make sanitize             bin/hdmd-sanitize: ASan + UBSan, any finding aborts
#                             (-fno-sanitize-recover=all); objects in build/sanitize
#
# Every engine/<room>/*.c is compiled; rooms are the folders: geometry (cells),
# registry (who is registered where), queue (event calendar), dynamics (the
# event loop), hgrid (the hierarchical grid's levels), io (files), check (independent overlap grid), populations,
# observe (observables beyond pressure), cli.
# No flag here may change results (no -ffast-math and friends).

ifeq ($(origin CC),default)
CC       := gcc
endif
OPTFLAGS ?= -O2 -march=x86-64-v2
# ISO C forbids contracting a*b+c into an FMA unless asked; say so anyway,
# because the same bits in every method depend on it.
FPFLAGS  := -ffp-contract=off
CSTD     := -std=c11 -D_POSIX_C_SOURCE=200809L
WARN     := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes
CFLAGS_ALL = $(CSTD) $(WARN) $(OPTFLAGS) $(FPFLAGS) -Iinclude -I. $(EXTRA_CFLAGS)
LDLIBS   := -lm

ROOMS    := memory geometry registry queue dynamics hgrid io check populations observe
LIBSRC   := $(foreach r,$(ROOMS),$(wildcard $(r)/*.c))
CLISRC   := $(wildcard cli/*.c)
HEADERS  := $(wildcard include/*.h */*.h)

GIT_REV  := $(shell git -C .. rev-parse --short=12 HEAD 2>/dev/null || echo unknown)$(shell git -C .. diff --quiet HEAD -- engine 2>/dev/null || echo -dirty)
CC_VER   := $(shell $(CC) --version 2>/dev/null | head -n1)

# The flags and the revision are written into build/<precision>/buildinfo.h,
# rewritten only when they change, so that changing OPTFLAGS rebuilds
# everything and a new commit rebuilds only io/buildinfo.c.

.PHONY: all lib all-precisions debug sanitize clean FORCE
all: bin/hdmd
FORCE:

# One object directory per precision so that the three builds never mix.
# $(1) directory, $(2) extra compiler flags, $(3) binary, $(4) flags recorded
# in the build info besides OPTFLAGS (the sanitizer's).
define PRECISION_RULES
build/$(1)/flags.stamp: FORCE
	@mkdir -p build/$(1)
	@echo '$$(CC) $$(CFLAGS_ALL) $(2)' > $$@.new
	@cmp -s $$@.new $$@ || mv $$@.new $$@; rm -f $$@.new
build/$(1)/buildinfo.h: FORCE
	@mkdir -p build/$(1)
	@printf '#define HDMD_BUILD_COMPILER "%s"\n#define HDMD_BUILD_FLAGS "%s"\n#define HDMD_BUILD_REVISION "%s"\n' \
	  '$$(CC_VER)' '$$(OPTFLAGS) $$(EXTRA_CFLAGS)$(4)' '$$(GIT_REV)' > $$@.new
	@cmp -s $$@.new $$@ || mv $$@.new $$@; rm -f $$@.new
build/$(1)/io/buildinfo.o: build/$(1)/buildinfo.h
build/$(1)/%.o: %.c $(HEADERS) build/$(1)/flags.stamp
	@mkdir -p $$(dir $$@)
	$$(CC) $$(CFLAGS_ALL) $(2) -Ibuild/$(1) -c $$< -o $$@
build/$(1)/libhdmd.a: $$(LIBSRC:%.c=build/$(1)/%.o)
	@rm -f $$@
	ar rcs $$@ $$^
bin/$(3): $$(CLISRC:%.c=build/$(1)/%.o) build/$(1)/libhdmd.a
	@mkdir -p bin
	$$(CC) $$(CFLAGS_ALL) $(2) -o $$@.tmp $$^ $$(LDLIBS) && mv $$@.tmp $$@
endef
$(eval $(call PRECISION_RULES,double,,hdmd))
$(eval $(call PRECISION_RULES,float,-DHDMD_PRECISION_FLOAT,hdmd-float))
$(eval $(call PRECISION_RULES,longdouble,-DHDMD_PRECISION_LONGDOUBLE,hdmd-longdouble))
# the debug build: sim.h's invariants checked at every event (dynamics/invariants.c)
$(eval $(call PRECISION_RULES,debug,-O1 -g -DHDMD_DEBUG,hdmd-debug))

# The sanitizer build: the double engine with AddressSanitizer and
# UndefinedBehaviorSanitizer; the first finding aborts the process (exit
# status non-zero, a report on stderr).  -O1 keeps it usable for the tests;
# float-cast-overflow is added because a hostile state file is exactly what
# reaches it (float-divide-by-zero is not: the event loop divides by zero on
# purpose, to get infinite times).  Its own object directory, so it never
# mixes with the normal build.
SANFLAGS := -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined \
  -fsanitize=float-cast-overflow -fno-sanitize-recover=all
$(eval $(call PRECISION_RULES,sanitize,$(SANFLAGS),hdmd-sanitize, $(SANFLAGS)))
sanitize: bin/hdmd-sanitize

lib: build/double/libhdmd.a
all-precisions: bin/hdmd bin/hdmd-float bin/hdmd-longdouble
debug: bin/hdmd-debug

clean:
	rm -rf build bin
