/* C99 tests of the standalone CCD API: defaults, hits with conservative times of impact,
 * misses, and every bad-input status. */
#include "deltamush.h"
#include "dm_test.h"

#include <math.h>
#include <string.h>

/* A point falling through the triangle z = 0 (x, y in the unit corner), crossing at t = 0.5. */
static void falling_point(double t0[12], double t1[12]) {
    const double start[12] = {0.2, 0.2, 1.0, 0, 0, 0, 1, 0, 0, 0, 1, 0};
    memcpy(t0, start, sizeof start);
    memcpy(t1, start, sizeof start);
    t1[2] = -1.0;
}

static void test_defaults(void) {
    dm_ccd_options o;
    memset(&o, 0xff, sizeof o);
    dm_ccd_options_default(&o);
    CHECK(o.struct_size == sizeof o);
    CHECK(o.min_separation == 0.0);
    CHECK(o.tolerance == 1e-6);
    CHECK(o.max_iterations == 1000000);
    CHECK(o.t_max == 1.0);
    dm_ccd_options_default(NULL); /* does nothing */
}

static void test_vertex_face(void) {
    dm_ccd_options o;
    dm_ccd_options_default(&o);
    double t0[12], t1[12], toi = -1.0;
    int hit = -1;
    falling_point(t0, t1);
    CHECK_STATUS(dm_ccd_vertex_face(t0, t1, &o, &hit, &toi), DM_STATUS_OK);
    CHECK(hit == 1);
    CHECK(toi <= 0.5 && toi > 0.5 - 1e-3);

    /* The same point passing beside the triangle (x + y > 1) never touches it. */
    t0[0] = t1[0] = 0.8;
    t0[1] = t1[1] = 0.8;
    CHECK_STATUS(dm_ccd_vertex_face(t0, t1, &o, &hit, &toi), DM_STATUS_OK);
    CHECK(hit == 0);
    CHECK(isinf(toi));

    /* A point stopping short of the plane, within the minimum separation, is a contact. */
    falling_point(t0, t1);
    t1[2] = 0.001;
    CHECK_STATUS(dm_ccd_vertex_face(t0, t1, &o, &hit, &toi), DM_STATUS_OK);
    CHECK(hit == 0);
    o.min_separation = 0.01;
    CHECK_STATUS(dm_ccd_vertex_face(t0, t1, &o, &hit, &toi), DM_STATUS_OK);
    CHECK(hit == 1);

    /* t_max before the crossing time. */
    dm_ccd_options_default(&o);
    o.t_max = 0.25;
    falling_point(t0, t1);
    CHECK_STATUS(dm_ccd_vertex_face(t0, t1, &o, &hit, &toi), DM_STATUS_OK);
    CHECK(hit == 0);
}

static void test_edge_edge(void) {
    dm_ccd_options o;
    dm_ccd_options_default(&o);
    /* Edge a along x at z = 1 moving down to z = -1; edge b along y at z = 0: they cross at t = 0.5. */
    double t0[12] = {-1, 0, 1, 1, 0, 1, 0, -1, 0, 0, 1, 0};
    double t1[12] = {-1, 0, -1, 1, 0, -1, 0, -1, 0, 0, 1, 0};
    int hit = -1;
    double toi = -1.0;
    CHECK_STATUS(dm_ccd_edge_edge(t0, t1, &o, &hit, &toi), DM_STATUS_OK);
    CHECK(hit == 1);
    CHECK(toi <= 0.5 && toi > 0.5 - 1e-3);
    /* Shift edge b beyond the end of edge a: no contact. */
    t0[6] = t0[9] = t1[6] = t1[9] = 2.0;
    CHECK_STATUS(dm_ccd_edge_edge(t0, t1, &o, &hit, &toi), DM_STATUS_OK);
    CHECK(hit == 0);
}

static void test_bad_input(void) {
    dm_ccd_options o;
    dm_ccd_options_default(&o);
    double t0[12], t1[12], toi = 7.0;
    int hit = 7;
    falling_point(t0, t1);
    CHECK_STATUS(dm_ccd_vertex_face(NULL, t1, &o, &hit, &toi), DM_STATUS_NULL_POINTER);
    CHECK_STATUS(dm_ccd_vertex_face(t0, NULL, &o, &hit, &toi), DM_STATUS_NULL_POINTER);
    CHECK_STATUS(dm_ccd_vertex_face(t0, t1, NULL, &hit, &toi), DM_STATUS_NULL_POINTER);
    CHECK_STATUS(dm_ccd_vertex_face(t0, t1, &o, NULL, &toi), DM_STATUS_NULL_POINTER);
    CHECK_STATUS(dm_ccd_edge_edge(t0, t1, &o, &hit, NULL), DM_STATUS_NULL_POINTER);
    CHECK(hit == 7 && toi == 7.0); /* untouched on failure */

    t0[4] = NAN;
    CHECK_STATUS(dm_ccd_vertex_face(t0, t1, &o, &hit, &toi), DM_STATUS_NON_FINITE);
    falling_point(t0, t1);
    t1[11] = -INFINITY;
    CHECK_STATUS(dm_ccd_edge_edge(t0, t1, &o, &hit, &toi), DM_STATUS_NON_FINITE);
    falling_point(t0, t1);

    o.tolerance = -1e-6;
    CHECK_STATUS(dm_ccd_vertex_face(t0, t1, &o, &hit, &toi), DM_STATUS_INVALID_ARGUMENT);
    dm_ccd_options_default(&o);
    o.min_separation = -0.1;
    CHECK_STATUS(dm_ccd_edge_edge(t0, t1, &o, &hit, &toi), DM_STATUS_INVALID_ARGUMENT);
    dm_ccd_options_default(&o);
    o.t_max = 0.0;
    CHECK_STATUS(dm_ccd_vertex_face(t0, t1, &o, &hit, &toi), DM_STATUS_INVALID_ARGUMENT);
    dm_ccd_options_default(&o);
    o.tolerance = NAN;
    CHECK_STATUS(dm_ccd_vertex_face(t0, t1, &o, &hit, &toi), DM_STATUS_NON_FINITE);
    dm_ccd_options_default(&o);
    o.struct_size = 8;
    CHECK_STATUS(dm_ccd_vertex_face(t0, t1, &o, &hit, &toi), DM_STATUS_STRUCT_SIZE);
    CHECK(hit == 7 && toi == 7.0);
}

int main(void) {
    test_defaults();
    test_vertex_face();
    test_edge_edge();
    test_bad_input();
    return dm_test_summary();
}
