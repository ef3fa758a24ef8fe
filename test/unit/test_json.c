/* test/unit/test_json.c: the CLI's JSON writer (tools/json.c) against RFC 8259: quote,
 * backslash and control characters escaped (the two-character forms where the RFC has them,
 * \u00XX otherwise), UTF-8 passed through, fields separated, nested objects closed, and
 * non-finite numbers written as null. */
#include "helpers.h"
#include "../../tools/json.c"
#include <stdio.h>
#include <string.h>

/* What w wrote into f, as a string (fails the test on I/O errors). */
static const char *contents(FILE *f)
{
    static char buf[1024];
    size_t n;
    fflush(f);
    rewind(f);
    n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    return buf;
}

static void test_escapes(void **state)
{
    FILE *f = tmpfile();
    (void)state;
    assert_non_null(f);
    json_string(f, "a\"b\\c/d\b\f\n\r\t\x01\x1f\x7f \xc3\xa9");
    assert_string_equal(contents(f),
                        "\"a\\\"b\\\\c/d\\b\\f\\n\\r\\t\\u0001\\u001f\\u007f \xc3\xa9\"");
    fclose(f);
}

static void test_objects(void **state)
{
    FILE *f = tmpfile();
    jw w;
    (void)state;
    assert_non_null(f);
    jw_begin(&w, f);
    jw_str(&w, "scene", "dir \"x\"\\s.utah");
    jw_int(&w, "n", 42);
    jw_sint(&w, "s", -3);
    jw_num(&w, "ms", 1.23456, 3);
    jw_num(&w, "bad", 1.0 / 0.0, 3);
    jw_numg(&w, "g", 1e-7);
    jw_bool(&w, "b", false);
    jw_str(&w, "none", NULL);
    jw_object(&w, "model");
    jw_bool(&w, "z", true);
    jw_raw(&w, "hw", "{\"k\":1}");
    jw_end(&w);
    jw_int(&w, "after", 1);
    jw_end(&w);
    assert_string_equal(contents(f),
                        "{\"scene\":\"dir \\\"x\\\"\\\\s.utah\",\"n\":42,\"s\":-3,\"ms\":1.235,"
                        "\"bad\":null,\"g\":1e-07,\"b\":false,\"none\":null,"
                        "\"model\":{\"z\":true,\"hw\":{\"k\":1}},\"after\":1}\n");
    fclose(f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_escapes),
        cmocka_unit_test(test_objects),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
