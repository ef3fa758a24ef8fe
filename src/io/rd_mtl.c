/* src/io/rd_mtl.c: Wavefront material libraries (.mtl, named by an OBJ's mtllib) mapped onto
 * utah's material model (docs/formats.md, ".mtl"): Kd -> colour, Ka -> ka, Ks -> ks, Ns ->
 * shine, d / Tr -> transmit, Ni -> ior, illum -> which terms are on, map_Kd -> the material's
 * texture.  A malformed number is an error at FILE:LINE; what is read but cannot be honoured
 * (spectral colours, map_d, an unreadable texture) is a scene warning. */
#include "io.h"
#include <math.h>
#include <string.h>

typedef struct mtl_entry {
    ut_material m;
    ut_vec3f ka, kd, ks;
    bool     have_ka, have_ks, have_illum;
    int      illum;
    char     map_kd[1024];
    bool     clamp;
} mtl_entry;

int ut__find_material(const ut_scene *sc, const char *name)
{
    size_t i;
    for (i = sc->n_materials; i-- > 0;)
        if (sc->material_names[i] && !strcmp(sc->material_names[i], name))
            return (int)i;
    return -2;
}

char *ut__path_join(ut_context *ctx, const char *dir, const char *file)
{
    size_t ld = dir ? strlen(dir) : 0, lf = strlen(file);
    char *p;
    if (file[0] == '/' || ld == 0)
        return ut__strdup(ctx, file);
    if (!(p = ut__alloc(ctx, ld + lf + 2)))
        return NULL;
    memcpy(p, dir, ld);
    p[ld] = '/';
    memcpy(p + ld + 1, file, lf + 1);
    return p;
}

static float mean3(ut_vec3f v) { return (v.x + v.y + v.z) / 3; }

static ut_status rgb(ut__lex *lx, const char *kw, ut_vec3f *out, bool *skip)
{
    char w[32];
    float v[3];
    int i;
    ut_status st;
    *skip = false;
    if (ut__lex_peek(lx, false, w, sizeof w) && (!strcmp(w, "spectral") || !strcmp(w, "xyz"))) {
        *skip = true;
        return UT_OK;
    }
    for (i = 0; i < 3; i++) {
        char what[64];
        snprintf(what, sizeof what, "a colour component after '%s'", kw);
        if (i > 0 && ut__lex_eol(lx)) {          /* "Kd r" means r r r */
            v[1] = v[2] = v[0];
            break;
        }
        if ((st = ut__lex_float(lx, false, &v[i], what)) != UT_OK)
            return st;
        if (v[i] < 0)
            return ut__lex_fail(lx, UT_ERR_RANGE, "expected %s >= 0, found %g", kw, v[i]);
    }
    out->x = v[0];
    out->y = v[1];
    out->z = v[2];
    return UT_OK;
}

/* "map_Kd [-opt args ...] FILE": the options utah honours (-clamp on|off) and the file;
 * other options are skipped with a warning. */
static ut_status texture_map(ut__lex *lx, ut_scene *sc, const char *kw, char *file, size_t cap,
                             bool *clamp)
{
    static const struct { const char *opt; int args; } opts[] = {
        { "-blendu", 1 }, { "-blendv", 1 }, { "-bm", 1 }, { "-boost", 1 }, { "-cc", 1 },
        { "-clamp", 1 }, { "-imfchan", 1 }, { "-mm", 2 }, { "-o", 3 }, { "-s", 3 }, { "-t", 3 },
        { "-texres", 1 }, { "-type", 1 }
    };
    char w[1024];
    ut_status st;
    file[0] = '\0';
    while (!ut__lex_eol(lx)) {
        size_t i;
        int k, n = -1;
        if ((st = ut__lex_word(lx, false, w, sizeof w, "an image file name")) != UT_OK)
            return st;
        for (i = 0; i < sizeof opts / sizeof opts[0]; i++)
            if (!strcmp(w, opts[i].opt))
                n = opts[i].args;
        if (n < 0) {                   /* the file name (it may not start with '-') */
            if (strlen(w) >= cap)
                return ut__lex_fail(lx, UT_ERR_RANGE, "expected a shorter file name");
            strcpy(file, w);
            continue;
        }
        if (!strcmp(w, "-clamp")) {
            char v[16];
            if ((st = ut__lex_word(lx, false, v, sizeof v, "on or off after -clamp")) != UT_OK)
                return st;
            *clamp = !strcmp(v, "on");
            continue;
        }
        ut__scene_warn(sc, "%s:%d: %s option %s is not applied", lx->name, lx->line, kw, w);
        for (k = 0; k < n; k++) {      /* "-o u [v [w]]": trailing numbers optional */
            char v[64];
            double d;
            if (ut__lex_eol(lx) || !ut__lex_peek(lx, false, v, sizeof v) ||
                !ut__parse_double(v, &d))
                break;
            ut__lex_word(lx, false, v, sizeof v, "an option value");
        }
    }
    if (!file[0])
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected an image file name after '%s'", kw);
    return UT_OK;
}

/* The utah material of one entry (docs/formats.md, ".mtl", field by field). */
static ut_material finish(const mtl_entry *e)
{
    ut_material m = ut_material_default();
    float kd = mean3(e->kd), ka = e->have_ka ? mean3(e->ka) : 0.2f;
    int illum = e->have_illum ? e->illum : 2;
    m.color = e->kd;
    m.kd = 1;
    m.ka = kd > 0 ? fminf(1, ka / kd) : 0;
    m.ks = e->have_ks && illum >= 2 ? fminf(1, mean3(e->ks)) : 0;
    m.shine = e->m.shine;
    m.transmit = e->m.transmit;
    m.ior = e->m.ior;
    if (illum == 0) {                  /* colour on, lighting off: the constant Kd */
        m.ka = 1;
        m.kd = 0;
        m.ks = 0;
    }
    return m;
}

/* Add an entry's material (and texture) to the scene under its name. */
static ut_status commit(ut__lex *lx, ut__read_state *rs, const char *dir, const char *name,
                        const mtl_entry *e)
{
    ut_scene *sc = rs->sc;
    ut_material m = finish(e);
    ut_status st;
    int idx;
    if ((st = ut_scene_add_material(sc, &m, &idx)) != UT_OK)
        return st;
    if (!(sc->material_names[idx] = ut__strdup(lx->ctx, name)))
        return ut__nomem(lx->ctx, "a material name");
    if (e->map_kd[0]) {
        char *path = ut__path_join(lx->ctx, dir, e->map_kd);
        ut_image *img = NULL;
        ut_texture_opts o;
        int ti;
        if (!path)
            return ut__nomem(lx->ctx, "a path");
        memset(&o, 0, sizeof o);
        o.wrap = e->clamp ? UT_TEX_WRAP_CLAMP : UT_TEX_WRAP_REPEAT;
        st = ut_image_read(lx->ctx, path, &img);
        if (st == UT_OK)
            st = ut__scene_add_file(sc, path);
        if (st == UT_OK && (st = ut_scene_add_texture(sc, img, &o, &ti)) == UT_OK)
            st = ut_scene_set_material_texture(sc, idx, ti);
        ut_image_free(img);
        if (st == UT_ERR_NOMEM) {
            ut__free(lx->ctx, path);
            return st;
        }
        if (st != UT_OK) {
            char inner[UT__ERR_CAP];
            ut__error_take(lx->ctx, inner, sizeof inner);
            ut__scene_warn(sc, "material '%s': map_Kd '%s' not used (%s): the material uses its "
                           "Kd colour", name, e->map_kd, inner);
        }
        ut__free(lx->ctx, path);
    }
    return UT_OK;
}

static ut_status read_entry_line(ut__lex *lx, ut_scene *sc, const char *kw, mtl_entry *e)
{
    ut_status st;
    bool skip = false;
    double d;
    if (!strcmp(kw, "Kd") || !strcmp(kw, "Ka") || !strcmp(kw, "Ks")) {
        ut_vec3f *c = kw[1] == 'd' ? &e->kd : kw[1] == 'a' ? &e->ka : &e->ks;
        if ((st = rgb(lx, kw, c, &skip)) != UT_OK)
            return st;
        if (skip) {
            ut__scene_warn(sc, "%s:%d: %s spectral/xyz colours are not read", lx->name, lx->line,
                           kw);
            return UT_OK;
        }
        e->have_ka |= kw[1] == 'a';
        e->have_ks |= kw[1] == 's';
    } else if (!strcmp(kw, "Ns")) {
        if ((st = ut__lex_double(lx, false, &d, "the specular exponent after 'Ns'")) != UT_OK)
            return st;
        if (d < 0 || d > 10000)
            return ut__lex_fail(lx, UT_ERR_RANGE, "expected Ns in 0..10000, found %g", d);
        e->m.shine = (float)d;
    } else if (!strcmp(kw, "d") || !strcmp(kw, "Tr")) {
        char w[16];
        if (ut__lex_peek(lx, false, w, sizeof w) && !strcmp(w, "-halo"))
            ut__lex_word(lx, false, w, sizeof w, "-halo");
        if ((st = ut__lex_double(lx, false, &d, kw[0] == 'd' ? "the dissolve after 'd'" :
                                 "the transparency after 'Tr'")) != UT_OK)
            return st;
        if (d < 0 || d > 1)
            return ut__lex_fail(lx, UT_ERR_RANGE, "expected %s in 0..1, found %g", kw, d);
        e->m.transmit = (float)(kw[0] == 'd' ? 1 - d : d);
    } else if (!strcmp(kw, "Ni")) {
        if ((st = ut__lex_double(lx, false, &d, "the index of refraction after 'Ni'")) != UT_OK)
            return st;
        if (d < 0 || d > 10)
            return ut__lex_fail(lx, UT_ERR_RANGE, "expected Ni in 0..10, found %g", d);
        e->m.ior = d < 1e-3 ? 1.0f : (float)d;       /* exporters write 0 for "none" */
    } else if (!strcmp(kw, "illum")) {
        long v;
        if ((st = ut__lex_long(lx, false, 0, 10, &v, "an illumination model 0..10")) != UT_OK)
            return st;
        e->illum = (int)v;
        e->have_illum = true;
    } else if (!strcmp(kw, "map_Kd")) {
        return texture_map(lx, sc, kw, e->map_kd, sizeof e->map_kd, &e->clamp);
    } else if (!strcmp(kw, "map_d")) {
        char file[1024];
        bool clamp = false;
        if ((st = texture_map(lx, sc, kw, file, sizeof file, &clamp)) != UT_OK)
            return st;
        ut__scene_warn(sc, "%s:%d: map_d '%s' (a dissolve texture) is not applied: the material "
                       "is drawn with its d", lx->name, lx->line, file);
        return UT_OK;
    } else {
        return UT_OK;               /* map_Ks, bump, refl, Ke, Tf, sharpness, PBR ...: skipped */
    }
    return ut__lex_need_eol(lx, kw);
}

ut_status ut__read_mtl(ut_context *ctx, const char *path, ut__read_state *rs)
{
    char *data = NULL, *dir = NULL, *slash, name[256];
    size_t n;
    ut__lex lx;
    mtl_entry e;
    bool open = false;
    ut_status st;
#ifdef UT_FUZZ
    /* the fuzz build reads no side files: an OBJ's libraries are missing (a warning) */
    return ut__fail(ctx, UT_ERR_IO, "%s: side files are not read in the fuzz build", path);
#endif
    if ((st = ut__read_file(ctx, path, &data, &n)) != UT_OK)
        return st;
    if ((st = ut__scene_add_file(rs->sc, path)) != UT_OK || !(dir = ut__strdup(ctx, path))) {
        ut__free(ctx, data);
        return ut__nomem(ctx, "a path");
    }
    slash = strrchr(dir, '/');
    if (slash)
        *slash = '\0';
    else
        dir[0] = '\0';
    ut__lex_init(&lx, ctx, path, data, n, '#');
    while (st == UT_OK && !ut__lex_eof(&lx)) {
        char kw[32];
        if ((st = ut__lex_word(&lx, true, kw, sizeof kw, "a statement")) != UT_OK)
            break;
        if (!strcmp(kw, "newmtl")) {
            if (open && (st = commit(&lx, rs, dir, name, &e)) != UT_OK)
                break;
            if ((st = ut__lex_rest(&lx, name, sizeof name, "a material name")) != UT_OK)
                break;
            memset(&e, 0, sizeof e);
            e.m.shine = 32;
            e.m.ior = 1;
            e.kd = (ut_vec3f){ 0.8f, 0.8f, 0.8f };
            open = true;
            ut__lex_next_line(&lx);
            continue;
        }
        if (!open) {
            st = ut__lex_fail(&lx, UT_ERR_PARSE, "expected 'newmtl' before '%s'", kw);
            break;
        }
        if ((st = read_entry_line(&lx, rs->sc, kw, &e)) != UT_OK)
            break;
        ut__lex_next_line(&lx);
    }
    if (st == UT_OK && open)
        st = commit(&lx, rs, dir, name, &e);
    ut__free(ctx, dir);
    ut__free(ctx, data);
    return st;
}
