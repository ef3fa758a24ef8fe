/* src/io/rd_utah.c: utah's own line-based scene format (docs/formats.md, ".utah").
 * One statement a line, '#' comments, unknown keywords are errors.  Transform statements
 * compose in reading order (each applies after the ones before it); push/pop save and
 * restore the transform and current material; include reads any scene format with them.
 * Textures: "texture NAME FILE ...", "material ... texture NAME" and "map KIND [axis A]"
 * (docs/formats.md, ".utah texture statements"). */
#include "io.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define MAX_STACK 64

typedef struct utah_reader {
    ut__lex        *lx;
    ut__read_state *rs;
    ut_mat4d        stack_xf[MAX_STACK];
    int             stack_mat[MAX_STACK];
    ut__uv_map      stack_map[MAX_STACK];
    int             stack_axis[MAX_STACK];
    int             sp;
    ut__uv_map      map;           /* "map": applies to the objects that follow */
    int             map_axis;
} utah_reader;

/* A number of a statement: finite and within float range (positions, colours and the
 * material fields become floats; the rest is held to the same rule, so that no statement
 * takes a number the others refuse). */
static ut_status num(ut__lex *lx, double *out, const char *what)
{
    ut_status st = ut__lex_double(lx, false, out, what);
    if (st == UT_OK && fabs(*out) > 3.0e38)        /* as ut__lex_float */
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected %s, found %g (beyond float range)",
                            what, *out);
    return st;
}

static ut_status vec3(ut__lex *lx, ut_vec3d *v, const char *what)
{
    ut_status st;
    if ((st = num(lx, &v->x, what)) != UT_OK || (st = num(lx, &v->y, what)) != UT_OK ||
        (st = num(lx, &v->z, what)) != UT_OK)
        return st;
    return UT_OK;
}

static ut_status colour(ut__lex *lx, ut_vec3f *c, const char *what)
{
    ut_vec3d v;
    ut_status st = vec3(lx, &v, what);
    if (st != UT_OK)
        return st;
    if (v.x < 0 || v.y < 0 || v.z < 0)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected %s >= 0, found %g %g %g", what, v.x, v.y,
                            v.z);
    *c = ut_v3f_from_d(v);
    return UT_OK;
}

/* A statement ends at the end of its line. */
static ut_status end_of_statement(ut__lex *lx, const char *kw)
{
    char after[48];
    if (ut__lex_eol(lx))
        return UT_OK;
    snprintf(after, sizeof after, "'%s'", kw);
    return ut__lex_need_eol(lx, after);
}

static int find_texture(const ut_scene *sc, const char *name)
{
    size_t i;
    for (i = sc->n_textures; i-- > 0;)
        if (sc->texture_names[i] && !strcmp(sc->texture_names[i], name))
            return (int)i;
    return -1;
}

/* texture NAME FILE [filter nearest|bilinear|trilinear|area] [wrap repeat|clamp] [srgb] */
static ut_status st_texture(utah_reader *r)
{
    ut__lex *lx = r->lx;
    ut_scene *sc = r->rs->sc;
    ut_texture_opts o;
    ut_image *img = NULL;
    char name[64], file[1024], kw[32], val[32], *full = NULL;
    const char *use = file;
    ut_status st;
    int idx;
    memset(&o, 0, sizeof o);
    if ((st = ut__lex_word(lx, false, name, sizeof name, "a texture name")) != UT_OK ||
        (st = ut__lex_word(lx, false, file, sizeof file, "an image file name")) != UT_OK)
        return st;
    while (!ut__lex_eol(lx)) {
        if ((st = ut__lex_word(lx, false, kw, sizeof kw, "filter, wrap or srgb")) != UT_OK)
            return st;
        if (!strcmp(kw, "srgb")) {
            o.srgb = true;
            continue;
        }
        if (strcmp(kw, "filter") && strcmp(kw, "wrap"))
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected filter, wrap or srgb in 'texture', "
                                "found '%s'", kw);
        if ((st = ut__lex_word(lx, false, val, sizeof val, kw[0] == 'f' ? "a filter name" :
                               "a wrap mode")) != UT_OK)
            return st;
        if (kw[0] == 'f') {
            if (!strcmp(val, "nearest")) o.filter = UT_TEX_FILTER_NEAREST;
            else if (!strcmp(val, "bilinear")) o.filter = UT_TEX_FILTER_BILINEAR;
            else if (!strcmp(val, "trilinear")) o.filter = UT_TEX_FILTER_TRILINEAR;
            else if (!strcmp(val, "area")) o.filter = UT_TEX_FILTER_AREA;
            else
                return ut__lex_fail(lx, UT_ERR_PARSE, "expected nearest, bilinear, trilinear or "
                                    "area after 'filter', found '%s'", val);
        } else {
            if (!strcmp(val, "repeat")) o.wrap = UT_TEX_WRAP_REPEAT;
            else if (!strcmp(val, "clamp")) o.wrap = UT_TEX_WRAP_CLAMP;
            else
                return ut__lex_fail(lx, UT_ERR_PARSE, "expected repeat or clamp after 'wrap', "
                                    "found '%s'", val);
        }
    }
    /* FILE is relative to the directory of the .utah file that names it */
    if (file[0] != '/' && r->rs->dir && r->rs->dir[0]) {
        size_t ld = strlen(r->rs->dir), lf = strlen(file);
        if (!(full = ut__alloc(lx->ctx, ld + lf + 2)))
            return ut__nomem(lx->ctx, "a path");
        memcpy(full, r->rs->dir, ld);
        full[ld] = '/';
        memcpy(full + ld + 1, file, lf + 1);
        use = full;
    }
    st = ut_image_read(lx->ctx, use, &img);
    if (st == UT_OK)
        st = ut__scene_add_file(sc, use);
    if (st == UT_OK)
        st = ut_scene_add_texture(sc, img, &o, &idx);
    ut_image_free(img);
    ut__free(lx->ctx, full);
    if (st != UT_OK) {
        char inner[UT__ERR_CAP];
        ut__error_take(lx->ctx, inner, sizeof inner);
        /* a file name the image reader does not take is bad input here, not bad usage */
        return ut__lex_fail(lx, st == UT_ERR_ARG ? UT_ERR_PARSE : st, "expected a readable "
                            "texture image for '%s', found: %s", name, inner);
    }
    if (!(sc->texture_names[idx] = ut__strdup(lx->ctx, name)))
        return ut__nomem(lx->ctx, "a texture name");
    return UT_OK;
}

/* map none|planar|spherical|cylindrical [axis x|y|z] */
static ut_status st_map(utah_reader *r)
{
    ut__lex *lx = r->lx;
    char kind[32], ax[16];
    ut_status st;
    ut__uv_map m;
    int axis;
    if ((st = ut__lex_word(lx, false, kind, sizeof kind, "a mapping kind")) != UT_OK)
        return st;
    if (!strcmp(kind, "none")) m = UT__MAP_NONE;
    else if (!strcmp(kind, "planar")) m = UT__MAP_PLANAR;
    else if (!strcmp(kind, "spherical")) m = UT__MAP_SPHERICAL;
    else if (!strcmp(kind, "cylindrical")) m = UT__MAP_CYLINDRICAL;
    else
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected none, planar, spherical or cylindrical "
                            "after 'map', found '%s'", kind);
    axis = m == UT__MAP_PLANAR ? 2 : 1;        /* planar: along z; the others: about y */
    if (!ut__lex_eol(lx)) {
        if ((st = ut__lex_word(lx, false, ax, sizeof ax, "'axis'")) != UT_OK)
            return st;
        if (strcmp(ax, "axis"))
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'axis' or end of line in 'map', "
                                "found '%s'", ax);
        if ((st = ut__lex_word(lx, false, ax, sizeof ax, "x, y or z after 'axis'")) != UT_OK)
            return st;
        if (strcmp(ax, "x") && strcmp(ax, "y") && strcmp(ax, "z"))
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected x, y or z after 'axis', found '%s'",
                                ax);
        axis = ax[0] - 'x';
    }
    r->map = m;
    r->map_axis = axis;
    return UT_OK;
}

static ut_status st_camera(utah_reader *r)
{
    ut__lex *lx = r->lx;
    ut_camera cam;
    char kw[32];
    ut_status st;
    bool have_from = false, have_at = false;
    memset(&cam, 0, sizeof cam);
    cam.up = ut_v3d(0, 1, 0);
    cam.fov_deg = 45;
    cam.hither = 0;
    cam.yon = 0;
    while (!ut__lex_eol(lx)) {
        if ((st = ut__lex_word(lx, false, kw, sizeof kw, "a camera field")) != UT_OK)
            return st;
        if (!strcmp(kw, "from")) {
            st = vec3(lx, &cam.from, "3 numbers after 'from'");
            have_from = true;
        } else if (!strcmp(kw, "at")) {
            st = vec3(lx, &cam.at, "3 numbers after 'at'");
            have_at = true;
        } else if (!strcmp(kw, "up")) {
            st = vec3(lx, &cam.up, "3 numbers after 'up'");
        } else if (!strcmp(kw, "angle")) {
            st = num(lx, &cam.fov_deg, "the angle in degrees");
        } else if (!strcmp(kw, "hither")) {
            st = num(lx, &cam.hither, "the hither distance");
        } else if (!strcmp(kw, "yon")) {
            st = num(lx, &cam.yon, "the yon distance");
        } else if (!strcmp(kw, "ortho")) {
            cam.projection = UT_PROJECTION_ORTHO;
            st = num(lx, &cam.ortho_height, "the ortho view height");
        } else {
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected from, at, up, angle, hither, yon or "
                                "ortho in 'camera', found '%s'", kw);
        }
        if (st != UT_OK)
            return st;
    }
    if (!have_from || !have_at)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'from X Y Z' and 'at X Y Z' in 'camera'");
    {
        double d = ut_v3d_length(ut_v3d_sub(cam.at, cam.from));
        if (cam.hither == 0)
            cam.hither = d * 1e-3;
        if (cam.yon == 0)
            cam.yon = d * 1e3 > cam.hither * 10 ? d * 1e3 : cam.hither * 1e6;
    }
    if ((st = ut_scene_set_camera(r->rs->sc, &cam)) != UT_OK)
        return ut__lex_rewrap(lx, st);
    return UT_OK;
}

static ut_status st_light(utah_reader *r)
{
    ut__lex *lx = r->lx;
    ut_light l;
    char kw[32];
    ut_status st;
    memset(&l, 0, sizeof l);
    l.color.x = l.color.y = l.color.z = 1;
    if ((st = ut__lex_word(lx, false, kw, sizeof kw, "'point' or 'directional'")) != UT_OK)
        return st;
    if (!strcmp(kw, "point")) {
        l.kind = UT_LIGHT_KIND_POINT;
        st = vec3(lx, &l.position, "the light position (3 numbers)");
        l.position = ut_m4d_apply_point(&r->rs->xf, l.position);
    } else if (!strcmp(kw, "directional")) {
        l.kind = UT_LIGHT_KIND_DIRECTIONAL;
        st = vec3(lx, &l.direction, "the light direction (3 numbers)");
        l.direction = ut_m4d_apply_vector(&r->rs->xf, l.direction);
    } else {
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'point' or 'directional' after 'light', "
                            "found '%s'", kw);
    }
    if (st != UT_OK)
        return st;
    while (!ut__lex_eol(lx)) {
        if ((st = ut__lex_word(lx, false, kw, sizeof kw, "'color' or 'atten'")) != UT_OK)
            return st;
        if (!strcmp(kw, "color")) {
            st = colour(lx, &l.color, "the light colour (3 numbers)");
        } else if (!strcmp(kw, "atten")) {
            if ((st = num(lx, &l.c1, "c1")) == UT_OK &&
                (st = num(lx, &l.c2, "c2")) == UT_OK)
                st = num(lx, &l.c3, "c3");
        } else {
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'color' or 'atten' in 'light', "
                                "found '%s'", kw);
        }
        if (st != UT_OK)
            return st;
    }
    if ((st = ut_scene_add_light(r->rs->sc, &l)) != UT_OK)
        return ut__lex_rewrap(lx, st);
    return UT_OK;
}

/* "emit R G B" (each >= 0: radiant exitance) or "reflectance R G B" (each in [0, 1): the
 * diffuse albedo, set as color with kd 1 so the raster modes show the same albedo). */
static ut_status radiometry(ut__lex *lx, const char *kw, ut_material *m)
{
    bool refl = !strcmp(kw, "reflectance");
    float v[3];
    ut_status st;
    for (int c = 0; c < 3; c++)
        if ((st = ut__lex_float(lx, false, &v[c], kw)) != UT_OK)
            return st;
    for (int c = 0; c < 3; c++)
        if (v[c] < 0 || (refl && v[c] >= 1))
            return ut__lex_fail(lx, UT_ERR_PARSE, refl ? "expected a reflectance in [0, 1), "
                                "found %g %g %g" : "expected emit (3 numbers) >= 0, found %g %g %g",
                                v[0], v[1], v[2]);
    if (refl) {
        m->color.x = v[0], m->color.y = v[1], m->color.z = v[2];
        m->kd = 1;
    } else {
        m->emit.x = v[0], m->emit.y = v[1], m->emit.z = v[2];
    }
    return UT_OK;
}

static ut_status st_material(utah_reader *r)
{
    ut__lex *lx = r->lx;
    ut_scene *sc = r->rs->sc;
    ut_material m = ut_material_default();
    char name[64], kw[32];
    ut_status st;
    int idx, tex = -1;
    if ((st = ut__lex_word(lx, false, name, sizeof name, "a material name")) != UT_OK)
        return st;
    if (!strcmp(name, "default"))
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected a material name, found the reserved "
                            "name 'default'");
    while (!ut__lex_eol(lx)) {
        float *f = NULL;
        if ((st = ut__lex_word(lx, false, kw, sizeof kw, "a material field")) != UT_OK)
            return st;
        if (!strcmp(kw, "color")) {
            if ((st = colour(lx, &m.color, "the colour (3 numbers)")) != UT_OK)
                return st;
            continue;
        }
        if (!strcmp(kw, "emit") || !strcmp(kw, "reflectance")) {
            if ((st = radiometry(lx, kw, &m)) != UT_OK)
                return st;
            continue;
        }
        if (!strcmp(kw, "texture")) {
            char tn[64];
            if ((st = ut__lex_word(lx, false, tn, sizeof tn, "a texture name")) != UT_OK)
                return st;
            if ((tex = find_texture(sc, tn)) < 0)
                return ut__lex_fail(lx, UT_ERR_PARSE, "expected a defined texture name after "
                                    "'texture', found '%s'", tn);
            continue;
        }
        if (!strcmp(kw, "ka")) f = &m.ka;
        else if (!strcmp(kw, "kd")) f = &m.kd;
        else if (!strcmp(kw, "ks")) f = &m.ks;
        else if (!strcmp(kw, "shine")) f = &m.shine;
        else if (!strcmp(kw, "transmit")) f = &m.transmit;
        else if (!strcmp(kw, "ior")) f = &m.ior;
        else
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected color, ka, kd, ks, shine, transmit, "
                                "ior, emit, reflectance or texture in 'material', found '%s'",
                                kw);
        if ((st = ut__lex_float(lx, false, f, kw)) != UT_OK)
            return st;
        if (*f < 0)
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected %s >= 0, found %g", kw, *f);
    }
    if (m.ior <= 0)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected ior > 0, found %g", m.ior);
    if ((st = ut_scene_add_material(sc, &m, &idx)) != UT_OK)
        return st;
    if (!(sc->material_names[idx] = ut__strdup(lx->ctx, name)))
        return ut__nomem(lx->ctx, "a material name");
    if (tex >= 0 && (st = ut_scene_set_material_texture(sc, idx, tex)) != UT_OK)
        return st;
    r->rs->material = idx;       /* a new material is also the current one */
    return UT_OK;
}

static ut_status st_transform(utah_reader *r, const char *kw)
{
    ut__lex *lx = r->lx;
    ut_mat4d m;
    ut_status st = UT_OK;
    if (!strcmp(kw, "identity")) {
        r->rs->xf = ut_m4d_identity();
        return UT_OK;
    } else if (!strcmp(kw, "translate")) {
        ut_vec3d v;
        if ((st = vec3(lx, &v, "3 numbers after 'translate'")) != UT_OK)
            return st;
        m = ut_m4d_translate(v.x, v.y, v.z);
    } else if (!strcmp(kw, "scale")) {
        double s[3];
        int n = 0;
        while (n < 3 && !ut__lex_eol(lx))
            if ((st = num(lx, &s[n++], "a scale factor")) != UT_OK)
                return st;
        if (n != 1 && n != 3)
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected 1 or 3 numbers after 'scale', "
                                "found %d", n);
        if (n == 1)
            s[1] = s[2] = s[0];
        m = ut_m4d_scale(s[0], s[1], s[2]);
    } else if (!strcmp(kw, "rotate")) {
        char ax[32];
        double deg;
        if (!ut__lex_peek(lx, false, ax, sizeof ax))
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected x, y, z or an axis after 'rotate', "
                                "found end of line");
        if (!strcmp(ax, "x") || !strcmp(ax, "y") || !strcmp(ax, "z")) {
            ut__lex_word(lx, false, ax, sizeof ax, "an axis");
            if ((st = num(lx, &deg, "the angle in degrees")) != UT_OK)
                return st;
            m = ax[0] == 'x' ? ut_m4d_rotate_x(deg) : ax[0] == 'y' ? ut_m4d_rotate_y(deg)
                                                                    : ut_m4d_rotate_z(deg);
        } else {
            ut_vec3d a;
            if ((st = vec3(lx, &a, "x, y, z or 3 numbers (an axis) after 'rotate'")) != UT_OK ||
                (st = num(lx, &deg, "the angle in degrees")) != UT_OK)
                return st;
            if (ut_v3d_length(a) == 0)
                return ut__lex_fail(lx, UT_ERR_PARSE, "expected a non-zero rotation axis, "
                                    "found 0 0 0");
            m = ut_m4d_rotate_axis(a, deg);
        }
    } else {   /* shear */
        double s[6];
        int i;
        for (i = 0; i < 6; i++)
            if ((st = num(lx, &s[i], "6 numbers after 'shear' (xy xz yx yz zx "
                                     "zy)")) != UT_OK)
                return st;
        m = ut_m4d_shear(s[0], s[1], s[2], s[3], s[4], s[5]);
    }
    r->rs->xf = ut_m4d_mul(&m, &r->rs->xf);
    return UT_OK;
}

static ut_status st_render(utah_reader *r)
{
    ut__lex *lx = r->lx;
    ut_render_opts *o = &r->rs->sc->settings;
    char key[32], val[64];
    ut_status st;
    bool ok = true;
    long n;
    if ((st = ut__lex_word(lx, false, key, sizeof key, "a render setting")) != UT_OK)
        return st;
    if (!strcmp(key, "dither") || !strcmp(key, "sobel") || !strcmp(key, "gradient-opacity")) {
        *(key[0] == 'd' ? &o->fb.dither : key[0] == 's' ? &o->volume.sobel
                                                        : &o->volume.gradient_opacity) = true;
        return UT_OK;
    }
    if (!strcmp(key, "ss") || !strcmp(key, "subpixel-bits") || !strcmp(key, "zbits") ||
        !strcmp(key, "depth") || !strcmp(key, "tess")) {
        if ((st = ut__lex_long(lx, false, 0, 1 << 16, &n, key)) != UT_OK)
            return st;
        if (!strcmp(key, "ss")) o->raster.supersample = (int)n;
        else if (!strcmp(key, "subpixel-bits")) o->fixed.subpixel_bits = (int)n;
        else if (!strcmp(key, "zbits")) o->fixed.zbits = (int)n;
        else if (!strcmp(key, "depth")) o->ray.depth = (int)n;
        else o->tess.n = (int)n;
        return UT_OK;
    }
    if (!strcmp(key, "bsp-heuristic")) {
        if ((st = ut__lex_long(lx, false, 0, 1, &n, "the BSP heuristic (0 or 1)")) != UT_OK)
            return st;
        o->raster.bsp_root = n ? UT_BSP_ROOT_FEWEST_SPLITS : UT_BSP_ROOT_FIRST;
        return UT_OK;
    }
    if (!strcmp(key, "range")) {          /* LO HI: the output levels (ut_fb_opts) */
        long hi;
        if ((st = ut__lex_long(lx, false, 0, 254, &n, "the range's low level (0..254)")) !=
                UT_OK ||
            (st = ut__lex_long(lx, false, n + 1, 255, &hi, "the range's high level (above the "
                               "low one, at most 255)")) != UT_OK)
            return st;
        o->fb.range_lo = (int)n;
        o->fb.range_hi = (int)hi;
        return UT_OK;
    }
    if (!strcmp(key, "tol"))
        return num(lx, &o->tess.tol, "the tolerance");
    if (!strcmp(key, "step"))
        return num(lx, &o->volume.step, "the volume step in voxels");
    if (!strcmp(key, "iso")) {
        o->volume.has_iso = true;
        return num(lx, &o->volume.iso, "the isovalue");
    }
    if ((st = ut__lex_word(lx, false, val, sizeof val, "a value")) != UT_OK)
        return st;
    if (!strcmp(key, "mode")) ok = ut_mode_parse(val, &o->mode);
    else if (!strcmp(key, "visibility")) ok = ut_visibility_parse(val, &o->raster.visibility);
    else if (!strcmp(key, "view")) ok = ut_view_parse(val, &o->view);
    else if (!strcmp(key, "path")) ok = ut_path_parse(val, &o->raster.path);
    else if (!strcmp(key, "filter")) ok = ut_filter_parse(val, &o->raster.filter);
    else if (!strcmp(key, "aa")) ok = ut_aa_parse(val, &o->raster.aa);
    else if (!strcmp(key, "fb")) ok = ut_fb_format_parse(val, &o->fb.format);
    else if (!strcmp(key, "lighting")) ok = ut_lighting_parse(val, &o->lighting);
    else if (!strcmp(key, "accel")) ok = ut_accel_parse(val, &o->ray.accel);
    else if (!strcmp(key, "volume")) ok = ut_volume_method_parse(val, &o->volume.method);
    else if (!strcmp(key, "interp")) ok = ut_volume_interp_parse(val, &o->volume.interp);
    else
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected a render setting (mode, visibility, view, "
                            "path, subpixel-bits, ss, filter, aa, fb, lighting, zbits, dither, "
                            "accel, depth, tess, tol, bsp-heuristic, range, volume, interp, step, "
                            "iso, sobel, gradient-opacity), found '%s'", key);
    if (!ok)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected a value for 'render %s', found '%s'", key,
                            val);
    return UT_OK;
}

/* crease DEG | off: the crease angle of the meshes read after it (included files too). */
static ut_status st_crease(utah_reader *r)
{
    ut__lex *lx = r->lx;
    char w[32];
    double d;
    ut_status st;
    if (ut__lex_peek(lx, false, w, sizeof w) && !strcmp(w, "off")) {
        ut__lex_word(lx, false, w, sizeof w, "off");
        r->rs->crease = UT_CREASE_OFF;
        return UT_OK;
    }
    if ((st = num(lx, &d, "a crease angle in degrees (0..180) or 'off'")) !=
        UT_OK)
        return st;
    if (!(d >= 0 && d <= 180))
        return ut__lex_fail(lx, UT_ERR_RANGE, "expected a crease angle in 0..180 degrees, "
                            "found %g", d);
    r->rs->crease = d;
    return UT_OK;
}

static ut_status st_triangle(utah_reader *r)
{
    ut__lex *lx = r->lx;
    ut__mesh_builder mb;
    ut_status st = UT_OK;
    uint32_t v[3] = { 0, 1, 2 };
    int i;
    ut_vec3d p[3];
    ut__mb_init(&mb, lx->ctx);
    for (i = 0; i < 3 && st == UT_OK; i++)
        if ((st = vec3(lx, &p[i], "9 numbers after 'triangle'")) == UT_OK)
            st = ut__mb_position_d(&mb, p[i]);

    if (st == UT_OK)
        st = ut__mb_tri(&mb, v, NULL, NULL, NULL, NULL);
    if (st == UT_OK)
        st = ut__push_mesh(&mb, r->rs);
    ut__mb_free(&mb);
    return st;
}

static ut_status statement(utah_reader *r, const char *kw)
{
    ut__lex *lx = r->lx;
    ut__read_state *rs = r->rs;
    ut_scene *sc = rs->sc;
    ut_status st = UT_OK;
    if (!strcmp(kw, "size")) {
        long w, h;
        if ((st = ut__lex_long(lx, false, 1, 65536, &w, "the width")) != UT_OK ||
            (st = ut__lex_long(lx, false, 1, 65536, &h, "the height")) != UT_OK)
            return st;
        ut_scene_set_size(sc, (int)w, (int)h);
    } else if (!strcmp(kw, "background")) {
        ut_vec3f c;
        if ((st = colour(lx, &c, "the background colour (3 numbers)")) != UT_OK)
            return st;
        ut_scene_set_background(sc, c);
    } else if (!strcmp(kw, "ambient")) {
        if ((st = num(lx, &sc->ambient, "the ambient intensity")) != UT_OK)
            return st;
        if (sc->ambient < 0)
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected ambient >= 0, found %g", sc->ambient);
    } else if (!strcmp(kw, "camera")) {
        return st_camera(r);
    } else if (!strcmp(kw, "objectview")) {
        ut_vec3d d, up = ut_v3d(0, 1, 0);
        char w[16];
        if ((st = vec3(lx, &d, "the direction from the object to the eye (3 numbers)")) != UT_OK)
            return st;
        if (ut__lex_peek(lx, false, w, sizeof w) && !strcmp(w, "up")) {
            ut__lex_word(lx, false, w, sizeof w, "up");
            if ((st = vec3(lx, &up, "3 numbers after 'up'")) != UT_OK)
                return st;
        }
        if (ut_v3d_length(d) == 0 || ut_v3d_length(ut_v3d_cross(d, up)) == 0)
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected a non-zero direction not parallel "
                                "to up in 'objectview'");
        sc->objview_dir = d;
        sc->objview_up = up;
    } else if (!strcmp(kw, "light")) {
        return st_light(r);
    } else if (!strcmp(kw, "material")) {
        return st_material(r);
    } else if (!strcmp(kw, "use")) {
        char name[64];
        int idx;
        if ((st = ut__lex_word(lx, false, name, sizeof name, "a material name")) != UT_OK)
            return st;
        idx = strcmp(name, "default") ? ut__find_material(sc, name) : -1;
        if (idx == -2)
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected a defined material name after 'use', "
                                "found '%s'", name);
        rs->material = idx;
    } else if (!strcmp(kw, "identity") || !strcmp(kw, "translate") || !strcmp(kw, "scale") ||
               !strcmp(kw, "rotate") || !strcmp(kw, "shear")) {
        return st_transform(r, kw);
    } else if (!strcmp(kw, "push")) {
        if (r->sp >= MAX_STACK)
            return ut__lex_fail(lx, UT_ERR_PARSE, "'push' nested deeper than %d", MAX_STACK);
        r->stack_xf[r->sp] = rs->xf;
        r->stack_mat[r->sp] = rs->material;
        r->stack_map[r->sp] = r->map;
        r->stack_axis[r->sp] = r->map_axis;
        r->sp++;
    } else if (!strcmp(kw, "pop")) {
        if (r->sp == 0)
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected a 'push' before 'pop'");
        r->sp--;
        rs->xf = r->stack_xf[r->sp];
        rs->material = r->stack_mat[r->sp];
        r->map = r->stack_map[r->sp];
        r->map_axis = r->stack_axis[r->sp];
    } else if (!strcmp(kw, "include")) {
        char path[1024];
        if ((st = ut__lex_word(lx, false, path, sizeof path, "a file name")) != UT_OK)
            return st;
        if ((st = end_of_statement(lx, kw)) != UT_OK)
            return st;
        /* an error inside names this line once, with the chain above it (load.c) */
        rs->at_line = lx->line;
        return ut__read_path(lx->ctx, path, rs);
    } else if (!strcmp(kw, "sphere")) {
        ut_vec3d c;
        double rad;
        if ((st = vec3(lx, &c, "the sphere centre (3 numbers)")) != UT_OK ||
            (st = num(lx, &rad, "the sphere radius")) != UT_OK)
            return st;
        if (!(rad > 0))
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected a radius > 0, found %g", rad);
        if ((st = ut_scene_add_sphere(sc, c, rad, rs->material, &rs->xf)) != UT_OK)
            return st;
    } else if (!strcmp(kw, "triangle")) {
        st = st_triangle(r);
    } else if (!strcmp(kw, "render")) {
        st = st_render(r);
    } else if (!strcmp(kw, "crease")) {
        st = st_crease(r);
    } else if (!strcmp(kw, "texture")) {
        st = st_texture(r);
    } else if (!strcmp(kw, "map")) {
        st = st_map(r);
    } else if (ut__utah_geom_keyword(kw)) {      /* rd_utah_geom.c */
        st = ut__read_utah_geom(lx, rs, kw);
    } else if (ut__utah_volume_keyword(kw)) {    /* rd_volume.c */
        st = ut__read_utah_volume(lx, rs, kw);
    } else {
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected a statement (size, background, ambient, "
                            "camera, objectview, light, material, use, identity, translate, "
                            "scale, rotate, shear, push, pop, include, sphere, triangle, render, "
                            "crease, texture, map, bezier, bspline, bspatch, revolve, extrude, "
                            "quadric, mesh, volume, field, transfer, isosurface), "
                            "found '%s'", kw);
    }
    if (st != UT_OK)
        return st;
    return end_of_statement(lx, kw);
}

ut_status ut__read_utah(ut__lex *lx, ut__read_state *rs)
{
    utah_reader r;
    char kw[32];
    ut_status st;
    memset(&r, 0, sizeof r);
    r.lx = lx;
    r.rs = rs;
    lx->vars = rs->vars;           /* numbers may be expressions of clock and frame */
    while (!ut__lex_eof(lx)) {
        size_t i, n0 = rs->sc->n_objects;
        if ((st = ut__lex_word(lx, false, kw, sizeof kw, "a statement")) != UT_OK)
            return st;
        if ((st = statement(&r, kw)) != UT_OK)
            return st;
        /* the current map goes to the objects this statement made (an included file's
         * objects keep a map of their own) */
        for (i = n0; i < rs->sc->n_objects && r.map != UT__MAP_NONE; i++)
            if (rs->sc->objects[i].uv_map == UT__MAP_NONE) {
                rs->sc->objects[i].uv_map = r.map;
                rs->sc->objects[i].uv_axis = r.map_axis;
            }
        ut__lex_next_line(lx);
    }
    return UT_OK;
}
