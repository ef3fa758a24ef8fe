/* test/fuzz/fuzz_reader.h: the body shared by the scene-reader fuzz targets (fuzz_tri.c ...):
 * load the input under a name with the reader's extension, then check what the readers
 * promise, aborting (a libFuzzer crash) when a promise is broken:
 *  - success: every mesh index in range, every position and normal finite, every patch's
 *    control points inside the set;
 *  - failure: UT_ERR_PARSE, UT_ERR_RANGE, UT_ERR_UNSUPPORTED or UT_ERR_IO, no scene, a message
 *    "NAME:LINE: expected ..." (or "NAME: byte N: expected ..." in a binary body); a failure
 *    inside an included file adds " (included from NAME:LINE)" (fuzz_failure_ok).
 * Every scene target (fuzz_<fmt>.c) is fuzz_load with its extension, nothing more. */
#ifndef UT_FUZZ_READER_H
#define UT_FUZZ_READER_H
#include "utah.h"
#include "scene/scene_impl.h"
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void fuzz_check_mesh(const ut_mesh *m)
{
    size_t i;
    for (i = 0; i < m->n_positions; i++)
        if (!isfinite(m->positions[i].x) || !isfinite(m->positions[i].y) ||
            !isfinite(m->positions[i].z))
            abort();
    for (i = 0; i < m->n_normals; i++)
        if (!isfinite(m->normals[i].x) || !isfinite(m->normals[i].y) ||
            !isfinite(m->normals[i].z))
            abort();
    for (i = 0; i < 3 * m->n_tris; i++) {
        if (m->pos_idx[i] >= m->n_positions)
            abort();
        if (m->nrm_idx && m->nrm_idx[i] != UT_NO_INDEX && m->nrm_idx[i] >= m->n_normals)
            abort();
        if (m->uv_idx && m->uv_idx[i] != UT_NO_INDEX && m->uv_idx[i] >= m->n_uvs)
            abort();
    }
    if (m->front)
        for (i = 0; i < m->n_tris; i++)
            if (!isfinite(m->front[i].x) || !isfinite(m->back[i].x))
                abort();
}

static void fuzz_check_scene(const ut_scene *sc)
{
    size_t i, j;
    ut_scene_info inf;
    for (i = 0; i < sc->n_objects; i++) {
        const ut__object *o = &sc->objects[i];
        if (o->material < -1 || (o->material >= 0 && (size_t)o->material >= sc->n_materials))
            abort();
        if (o->kind == UT__OBJ_MESH) {
            if (!o->mesh || o->mesh->n_tris == 0)
                abort();
            fuzz_check_mesh(o->mesh);
        } else if (o->kind == UT__OBJ_PATCHES) {
            const ut__patch_set *ps = &o->patches;
            for (j = 0; j < ps->n; j++)
                if (ps->du[j] < 1 || ps->du[j] > 7 || ps->dv[j] < 1 || ps->dv[j] > 7 ||
                    ps->first[j] + (size_t)(ps->du[j] + 1) * (size_t)(ps->dv[j] + 1) > ps->n_cp)
                    abort();
        }
    }
    ut_scene_get_info(sc, &inf);             /* walks every object's bounds */
}

/* Does msg begin "FILE:LINE: " or "FILE: byte N: " (FILE == file when file is not NULL) and
 * go on to say "expected ..."? */
static bool fuzz_located(const char *msg, const char *file)
{
    const char *colon = strchr(msg, ':');
    const char *at;
    if (!colon || colon == msg)
        return false;
    if (file && ((size_t)(colon - msg) != strlen(file) || strncmp(msg, file, strlen(file))))
        return false;
    at = colon + 1;
    if (!strncmp(at, " byte ", 6))
        at += 6;
    if (*at < '0' || *at > '9')
        return false;
    while (*at >= '0' && *at <= '9')
        at++;
    return *at == ':' && strstr(at, ": expected ") != NULL;
}

/* The failure contract of a scene reader given the input `name`: UT_ERR_PARSE, UT_ERR_RANGE,
 * UT_ERR_UNSUPPORTED or (a file the input names, such as a .utah texture, could not be
 * read) UT_ERR_IO, with a message located in name (fuzz_located).  A failure in a file
 * that name includes (.utah "include") reads "INNER (included from NAME:LINE)", INNER either
 * located in the included file or, with UT_ERR_IO, "PATH: why" (the file could not be
 * read: "cannot open: ...", "is a directory, expected a file"). */
static bool fuzz_input_status(ut_status st)
{
    return st == UT_ERR_PARSE || st == UT_ERR_RANGE || st == UT_ERR_UNSUPPORTED ||
           st == UT_ERR_IO;
}

static bool fuzz_failure_ok(ut_status st, const char *msg, const char *name)
{
    static const char tail[] = " (included from ";
    const char *inc = strstr(msg, tail);
    size_t n = strlen(name);
    char inner[1024];
    if (!inc)
        return fuzz_input_status(st) && fuzz_located(msg, name);
    /* the outermost include is the last suffix: "... (included from NAME:LINE)" at the end */
    while (strstr(inc + 1, tail))
        inc = strstr(inc + 1, tail);
    if (strncmp(inc + sizeof tail - 1, name, n) || inc[sizeof tail - 1 + n] != ':' ||
        msg[strlen(msg) - 1] != ')' || (size_t)(inc - msg) >= sizeof inner)
        return false;
    memcpy(inner, msg, (size_t)(inc - msg));
    inner[inc - msg] = '\0';
    if (st == UT_ERR_IO)                 /* "PATH: cannot open: ...", "PATH: is a directory" */
        return inner[0] != ':' && strstr(inner, ": ") != NULL;
    return fuzz_input_status(st) && fuzz_located(inner, NULL);
}

static int fuzz_load(const char *name, const uint8_t *data, size_t size)
{
    ut_context *ctx = NULL;
    ut_context_desc d;
    ut_scene *sc = NULL;
    ut_status st;
    memset(&d, 0, sizeof d);
    d.threads = 1;
    if (ut_context_create(&d, &ctx) != UT_OK)
        return 0;
    st = ut_scene_load_memory(ctx, name, (const char *)data, size, &sc);
    if (st == UT_OK) {
        if (!sc)
            abort();
        fuzz_check_scene(sc);
    } else {
        const char *msg = ut_last_error(ctx);
        if (sc || !fuzz_failure_ok(st, msg, name)) {
            fprintf(stderr, "fuzz contract broken: %s%s, message '%s'\n", ut_status_name(st),
                    sc ? " with a scene" : "", msg);
            abort();
        }
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return 0;
}
#endif
