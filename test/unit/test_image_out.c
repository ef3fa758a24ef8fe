/* test/unit/test_image_out.c: the output-file rules of ut_image_write and
 * ut_mesh_write_obj_opts: the temporary-file hook (called with a file that exists beside the
 * target, with the thread's signals blocked, then with NULL once it is gone, on success and
 * on failure), temporary names within NAME_MAX for the longest legal names (cut at a UTF-8
 * character boundary), replaced files
 * keeping their permission bits, and files that are not writable refused unless forced (the
 * rule holds for root too: a file with no write bit is not writable). */
#define _POSIX_C_SOURCE 200809L
#include "helpers.h"
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* What the hook saw: the calls, whether the temporary existed, its name. */
typedef struct hook_log {
    int calls, nulls;
    bool existed, same_dir, blocked;
    char dir[512], tmp[1024];
} hook_log;

/* SIGINT, SIGTERM and SIGHUP all blocked in the calling thread. */
static bool signals_blocked(void)
{
    sigset_t cur;
    assert_int_equal(pthread_sigmask(SIG_BLOCK, NULL, &cur), 0);
    return sigismember(&cur, SIGINT) == 1 && sigismember(&cur, SIGTERM) == 1 &&
           sigismember(&cur, SIGHUP) == 1;
}

static void hook(void *user, const char *tmp_path)
{
    hook_log *h = user;
    struct stat sb;
    h->calls++;
    if (!tmp_path) {
        h->nulls++;
        return;
    }
    h->existed = stat(tmp_path, &sb) == 0 && S_ISREG(sb.st_mode);
    h->blocked = signals_blocked();
    h->same_dir = strncmp(tmp_path, h->dir, strlen(h->dir)) == 0 &&
                  !strchr(tmp_path + strlen(h->dir) + 1, '/');
    snprintf(h->tmp, sizeof h->tmp, "%s", tmp_path);
}

static mode_t mode_of(const char *path)
{
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    return sb.st_mode & 0777;
}

static void test_temp_hook(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = th_fresh_dir("hook");
    ut_image *img = th_pattern8(ctx, 4, 4);
    ut_write_opts o = {0};
    hook_log h;
    char path[600];
    (void)state;
    memset(&h, 0, sizeof h);
    snprintf(h.dir, sizeof h.dir, "%s", dir);
    o.temp_fn = hook;
    o.temp_user = &h;
    assert_int_equal(ut_image_write(img, th_join(dir, "a.ppm"), &o), UT_OK);
    assert_int_equal(h.calls, 2);                /* the path, then NULL */
    assert_int_equal(h.nulls, 1);
    assert_true(h.existed);
    assert_true(h.same_dir);
    assert_true(h.blocked);                      /* told before any handler can run */
    assert_false(signals_blocked());             /* and the mask given back */
    assert_non_null(strstr(h.tmp, "/.a.ppm.tmp-"));
    assert_int_equal(access(h.tmp, F_OK), -1);   /* renamed away */
    assert_int_equal(th_count_entries(dir), 1);
    /* a failure after the temporary exists (the target is a directory): NULL comes too */
    memset(&h, 0, sizeof h);
    snprintf(h.dir, sizeof h.dir, "%s", dir);
    snprintf(path, sizeof path, "%s/d.ppm", dir);
    assert_int_equal(mkdir(path, 0777), 0);
    assert_int_equal(ut_image_write(img, path, &o), UT_ERR_IO);
    assert_int_equal(h.calls, 2);
    assert_int_equal(h.nulls, 1);
    assert_true(h.existed);
    assert_int_equal(access(h.tmp, F_OK), -1);
    assert_int_equal(th_count_entries(dir), 2);
    rmdir(path);
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

/* The longest names: the temporary's base name (after the directory) fits NAME_MAX. */
static void test_long_names(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = th_fresh_dir("long");
    ut_image *img = th_pattern8(ctx, 4, 4);
    ut_write_opts o = {0};
    hook_log h;
    long max = pathconf(dir, _PC_NAME_MAX);
    static const size_t lens[3] = { 251, 254, 255 };
    char name[300], *p;
    size_t i, k, cut;
    (void)state;
    if (max < 0)
        max = 255;
    o.temp_fn = hook;
    o.temp_user = &h;
    for (i = 0; i < 3 && lens[i] <= (size_t)max; i++) {
        memset(&h, 0, sizeof h);
        snprintf(h.dir, sizeof h.dir, "%s", dir);
        memset(name, 'n', lens[i] - 4);
        memcpy(name + lens[i] - 4, ".ppm", 5);
        assert_int_equal(ut_image_write(img, th_join(dir, name), &o), UT_OK);
        assert_true(h.existed);
        assert_true(strlen(strrchr(h.tmp, '/') + 1) <= (size_t)max);
        assert_int_equal(mode_of(th_join(dir, name)) & 0600, 0600);
        assert_int_equal(th_count_entries(dir), 1);
        remove(th_join(dir, name));
    }
    /* 125 two-byte characters and "x.ppm" (255 bytes): the base is cut between characters,
     * so the kept part is an even number of bytes, all of them pairs */
    memset(&h, 0, sizeof h);
    snprintf(h.dir, sizeof h.dir, "%s", dir);
    for (k = 0; k < 125; k++)
        memcpy(name + 2 * k, "\xc3\xa9", 2);
    memcpy(name + 250, "x.ppm", 6);
    if (max >= 255) {
        assert_int_equal(ut_image_write(img, th_join(dir, name), &o), UT_OK);
        p = strrchr(h.tmp, '/') + 1;
        assert_true(strlen(p) <= (size_t)max);
        assert_int_equal(p[0], '.');
        cut = (size_t)(strstr(p, ".tmp-") - p) - 1;
        assert_true(cut > 0);
        assert_int_equal(cut % 2, 0);
        assert_memory_equal(p + 1, name, cut);
        assert_int_equal(th_count_entries(dir), 1);
    }
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

static void test_modes_and_force(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = th_fresh_dir("modes");
    ut_image *img = th_pattern8(ctx, 4, 4);
    ut_write_opts o = {0};
    const char *f = th_join(dir, "m.ppm");
    static const mode_t kept[3] = { 0600, 0640, 0751 };
    unsigned char *bytes;
    size_t n, i;
    (void)state;
    for (i = 0; i < 3; i++) {                    /* replaced files keep their bits */
        th_write_bytes(f, "old", 3);
        assert_int_equal(chmod(f, kept[i]), 0);
        assert_int_equal(ut_image_write(img, f, NULL), UT_OK);
        assert_int_equal(mode_of(f), kept[i]);
    }
    /* not writable: refused (the old bytes stay, nothing else is made), then forced */
    th_write_bytes(f, "old", 3);
    assert_int_equal(chmod(f, 0444), 0);
    th_expect_status(ctx, ut_image_write(img, f, NULL), UT_ERR_IO, "m.ppm: not replaced");
    assert_non_null(strstr(ut_last_error(ctx), "force"));
    bytes = th_slurp(f, &n);
    assert_int_equal(n, 3);
    assert_memory_equal(bytes, "old", 3);
    free(bytes);
    assert_int_equal(th_count_entries(dir), 1);
    o.force = true;
    assert_int_equal(ut_image_write(img, f, &o), UT_OK);
    bytes = th_slurp(f, &n);
    assert_true(n > 3 && bytes[0] == 'P' && bytes[1] == '6');
    free(bytes);
    assert_int_equal(mode_of(f), 0444);
    assert_int_equal(th_count_entries(dir), 1);
    /* the mesh writer takes the same rules */
    {
        static const ut_vec3f pos[3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 } };
        static const uint32_t idx[3] = { 0, 1, 2 };
        const char *obj = th_join(dir, "m.obj");
        ut_mesh_desc d;
        ut_mesh *m = NULL;
        memset(&d, 0, sizeof d);
        d.n_positions = 3;
        d.positions = pos;
        d.n_tris = 1;
        d.pos_idx = idx;
        assert_int_equal(ut_mesh_create(ctx, &d, &m), UT_OK);
        th_write_bytes(obj, "old", 3);
        assert_int_equal(chmod(obj, 0400), 0);
        th_expect_status(ctx, ut_mesh_write_obj(ctx, m, obj), UT_ERR_IO, "m.obj: not replaced");
        assert_int_equal(ut_mesh_write_obj_opts(ctx, m, obj, &o), UT_OK);
        assert_int_equal(mode_of(obj), 0400);
        bytes = th_slurp(obj, &n);
        assert_non_null(strstr((const char *)bytes, "\nf 1 2 3\n"));
        free(bytes);
        assert_int_equal(th_count_entries(dir), 2);
        ut_mesh_free(m);
    }
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_temp_hook),
        cmocka_unit_test(test_long_names),
        cmocka_unit_test(test_modes_and_force),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    rmdir(th_tmpdir());
    return rc;
}
