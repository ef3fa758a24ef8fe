# examples/batch/Makefile: a batch of utah renders driven by make (docs/batch.md).
#   make -j4                   stills of a few scenes and a short animation, out/stats.csv
#                              (every render's --stats line), out/sheet.png (a contact sheet
#                              of the frames, laid out by utah stitch) and, where ffmpeg is
#                              installed, out/anim.mp4
#   make FRAMES=1-48 -j8       the whole turn
# Each render writes a make rule (--deps / -MD) naming every file it read, so a second make
# renders only what a changed scene, include or texture touches.
# Variables: UTAH (the binary), SCENES (the scene folder), OUT, EXT (png or ppm), FRAMES
# (A-B), W and H (the size of every image), COLS (contact-sheet columns), STILLS (scene names).
UTAH   ?= ../../build/utah
SCENES ?= ../../scenes
OUT    ?= out
EXT    ?= png
FRAMES ?= 1-8
W      ?= 160
H      ?= 120
COLS   ?= 4
STILLS ?= demo cube spot
ANIM   ?= teapot_turn

.SUFFIXES:
.DELETE_ON_ERROR:
.PHONY: all clean

first := $(firstword $(subst -, ,$(FRAMES)))
last  := $(lastword $(subst -, ,$(FRAMES)))
nums  := $(shell seq $(first) $(last))
frame_files := $(foreach n,$(nums),$(OUT)/anim/f$(shell printf %04d $(n)).$(EXT))
still_files := $(STILLS:%=$(OUT)/still/%.$(EXT))
MP4 := $(if $(shell command -v ffmpeg 2>/dev/null),$(OUT)/anim.mp4)

all: $(OUT)/stats.csv $(OUT)/sheet.$(EXT) $(MP4)

# The sequence and size the frames were made with: a change remakes every frame (the clock
# depends on FRAMES).  Rewritten only when it differs.
$(shell mkdir -p $(OUT)/anim && echo "$(FRAMES) $(W)x$(H) $(ANIM)" | cmp -s - $(OUT)/anim/.seq || \
        echo "$(FRAMES) $(W)x$(H) $(ANIM)" > $(OUT)/anim/.seq)

# One process per image, so make -j spreads them over the cores; --frames gives each frame
# the clock of the whole sequence, and the same bytes as one process rendering them all.
$(OUT)/anim/f%.$(EXT): $(OUT)/anim/.seq
	@mkdir -p $(@D)
	$(UTAH) render $(SCENES)/$(ANIM).utah -W $(W) -H $(H) --frames $(FRAMES) \
	  --frame $$(expr $* + 0) -o $@ --deps $(@:.$(EXT)=.d) --stats --quiet >$(@:.$(EXT)=.json)

$(OUT)/still/%.$(EXT): $(SCENES)/%.utah
	@mkdir -p $(@D)
	$(UTAH) render $< -W $(W) -H $(H) -o $@ -MD --stats --quiet >$(@:.$(EXT)=.json)

# The rules the renders wrote: each image depends on every file it read.
-include $(frame_files:.$(EXT)=.d) $(still_files:.$(EXT)=.d)

# Every render's --stats line as one CSV row.
KEYS := scene output frame width height mode parse_ms setup_ms render_ms write_ms \
        triangles_in pixels_shaded memory_peak_mib
$(OUT)/stats.csv: $(frame_files) $(still_files)
	@echo "$(KEYS)" | tr ' ' ',' >$@.tmp
	@for f in $(^:.$(EXT)=.json); do \
	  awk -v keys="$(KEYS)" 'BEGIN { n = split(keys, k, " ") } { \
	    for (i = 1; i <= n; i++) { v = ""; \
	      if (match($$0, "\"" k[i] "\":(\"[^\"]*\"|[^,}]*)")) { \
	        v = substr($$0, RSTART + length(k[i]) + 3, RLENGTH - length(k[i]) - 3); \
	        gsub(/"/, "", v) } \
	      printf "%s%s", v, i < n ? "," : "\n" } }' $$f >>$@.tmp; done
	@mv $@.tmp $@
	@echo "wrote $@ ($(words $^) renders)"

# The contact sheet: the frames as COLS columns, each placed by a region sidecar (the same
# three lines utah render --region writes) and assembled by utah stitch; cells past the
# last frame hold a blank image.
n_frames := $(words $(frame_files))
rows := $(shell echo $$(( ($(n_frames) + $(COLS) - 1) / $(COLS) )))
$(OUT)/blank.$(EXT): blank.utah
	$(UTAH) render blank.utah -W $(W) -H $(H) -o $@ --quiet
$(OUT)/sheet.$(EXT): $(frame_files) $(OUT)/blank.$(EXT)
	@rm -rf $(OUT)/sheet.d && mkdir -p $(OUT)/sheet.d
	@i=0; set -- $(frame_files); \
	while [ $$i -lt $$(( $(rows) * $(COLS) )) ]; do \
	  if [ $$# -gt 0 ]; then src=$$1; shift; else src=$(OUT)/blank.$(EXT); fi; \
	  x=$$(( i % $(COLS) * $(W) )); y=$$(( i / $(COLS) * $(H) )); \
	  cp $$src $(OUT)/sheet.d/c$$i.$(EXT); \
	  printf 'utah-region 1\nfull %d %d\nregion %d %d %d %d\n' $$(( $(COLS) * $(W) )) \
	    $$(( $(rows) * $(H) )) $$x $$y $$(( x + $(W) )) $$(( y + $(H) )) \
	    >$(OUT)/sheet.d/c$$i.$(EXT).region; \
	  i=$$((i + 1)); \
	done
	$(UTAH) stitch $@ $(OUT)/sheet.d/c*.$(EXT)

# The animated preview, where ffmpeg is installed (PNG frames).
$(OUT)/anim.mp4: $(frame_files)
	ffmpeg -loglevel error -y -framerate 12 -start_number $(first) \
	  -i $(OUT)/anim/f%04d.$(EXT) -pix_fmt yuv420p $@

clean:
	rm -rf $(OUT)
