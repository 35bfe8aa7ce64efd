/* C99 tests of the deltamush deformer API: every status path, the rest pose, rigid motion,
 * zero iterations versus plain skinning, strides, topology and welding queries. */
#include "deltamush.h"
#include "dm_test.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { RINGS = 9, SEGS = 12, VERTS = RINGS * SEGS, QUADS = (RINGS - 1) * SEGS };

/* An open tube along z from 0 to 2 of radius 0.3, made of quads. */
typedef struct tube {
    float positions[VERTS * 3];
    uint32_t sizes[QUADS];
    uint32_t indices[QUADS * 4];
    uint32_t bones[VERTS * 2];
    float weights[VERTS * 2];
} tube;

static void make_tube(tube *t) {
    for (int r = 0; r < RINGS; r++) {
        for (int s = 0; s < SEGS; s++) {
            int v = r * SEGS + s;
            double a = 2.0 * 3.14159265358979 * s / SEGS;
            float z = 2.0f * (float)r / (RINGS - 1);
            t->positions[3 * v + 0] = (float)(0.3 * cos(a));
            t->positions[3 * v + 1] = (float)(0.3 * sin(a));
            t->positions[3 * v + 2] = z;
            /* Two influences: a blend across the joint at z = 1. */
            float w1 = z < 0.75f ? 0.0f : (z > 1.25f ? 1.0f : (z - 0.75f) / 0.5f);
            t->bones[2 * v + 0] = 0;
            t->bones[2 * v + 1] = 1;
            t->weights[2 * v + 0] = 1.0f - w1;
            t->weights[2 * v + 1] = w1;
        }
    }
    for (int r = 0; r + 1 < RINGS; r++) {
        for (int s = 0; s < SEGS; s++) {
            int f = r * SEGS + s, s1 = (s + 1) % SEGS;
            t->sizes[f] = 4;
            t->indices[4 * f + 0] = (uint32_t)(r * SEGS + s);
            t->indices[4 * f + 1] = (uint32_t)(r * SEGS + s1);
            t->indices[4 * f + 2] = (uint32_t)((r + 1) * SEGS + s1);
            t->indices[4 * f + 3] = (uint32_t)((r + 1) * SEGS + s);
        }
    }
}

static void mesh_desc(const tube *t, dm_mesh_desc *d) {
    dm_mesh_desc_default(d);
    d->vertex_count = VERTS;
    d->positions = t->positions;
    d->face_count = QUADS;
    d->face_sizes = t->sizes;
    d->face_indices = t->indices;
}

static void skin_desc(const tube *t, dm_skin_desc *s) {
    dm_skin_desc_default(s);
    s->bone_count = 2;
    s->influences_per_vertex = 2;
    s->bone_indices = t->bones;
    s->bone_weights = t->weights;
}

static void identity(float m[16]) {
    memset(m, 0, 16 * sizeof(float));
    m[0] = m[5] = m[10] = m[15] = 1.0f;
}

/* Column-major rigid transform: rotation by `angle` about x, then translation. */
static void rigid(float m[16], double angle, float tx, float ty, float tz) {
    identity(m);
    m[5] = (float)cos(angle);
    m[6] = (float)sin(angle);
    m[9] = (float)-sin(angle);
    m[10] = (float)cos(angle);
    m[12] = tx;
    m[13] = ty;
    m[14] = tz;
}

static void transform(const float m[16], const float p[3], float out[3]) {
    for (int r = 0; r < 3; r++) {
        out[r] = m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r];
    }
}

/* The bend pose: bone 0 at rest, bone 1 rotated by `angle` about the joint at z = 1. */
static void bend_pose(float bones[32], double angle) {
    identity(bones);
    float r[16];
    rigid(r, angle, 0.0f, 0.0f, 0.0f);
    /* world = T(0,0,1) * R * T(0,0,-1): the translation part is p - R p for p = (0,0,1). */
    memcpy(bones + 16, r, sizeof r);
    bones[16 + 12] = 0.0f;
    bones[16 + 13] = -r[9];
    bones[16 + 14] = 1.0f - r[10];
}

static double max_distance(const float *a, const float *b, int n) {
    double worst = 0.0;
    for (int i = 0; i < n; i++) {
        double dx = a[3 * i] - b[3 * i], dy = a[3 * i + 1] - b[3 * i + 1], dz = a[3 * i + 2] - b[3 * i + 2];
        double d = sqrt(dx * dx + dy * dy + dz * dz);
        if (!(d <= worst)) worst = d; /* NaN propagates as "worst" */
    }
    return worst;
}

static dm_deformer *bound_tube(const tube *t, uint32_t iterations, uint32_t collisions) {
    dm_mesh_desc d;
    mesh_desc(t, &d);
    dm_deformer *deformer = NULL;
    CHECK_STATUS(dm_deformer_create(&d, &deformer), DM_STATUS_OK);
    dm_skin_desc s;
    skin_desc(t, &s);
    CHECK_STATUS(dm_deformer_set_skin(deformer, &s), DM_STATUS_OK);
    dm_settings settings;
    dm_settings_default(&settings);
    settings.smoothing_iterations = iterations;
    settings.resolve_collisions = collisions;
    CHECK_STATUS(dm_deformer_bind(deformer, &settings), DM_STATUS_OK);
    return deformer;
}

static void test_version_and_names(void) {
    uint32_t v = dm_version();
    CHECK((v >> 16) == DM_VERSION_MAJOR);
    CHECK(((v >> 8) & 0xff) == DM_VERSION_MINOR);
    CHECK((v & 0xff) == DM_VERSION_PATCH);
    CHECK(DM_STATUS_OK == 0);
    CHECK(sizeof(dm_status) == 4);
    CHECK(strcmp(dm_status_name(DM_STATUS_OK), "DM_STATUS_OK") == 0);
    CHECK(strcmp(dm_status_name(DM_STATUS_NOT_BOUND), "DM_STATUS_NOT_BOUND") == 0);
    CHECK(strcmp(dm_status_name(DM_STATUS_INTERNAL), "DM_STATUS_INTERNAL") == 0);
    CHECK(strcmp(dm_status_name(12345), "DM_STATUS_UNKNOWN") == 0);
    CHECK(strcmp(dm_status_name(-1), "DM_STATUS_UNKNOWN") == 0);
}

static void test_last_error_message(void) {
    dm_deformer *d = NULL;
    CHECK_STATUS(dm_deformer_create(NULL, &d), DM_STATUS_NULL_POINTER);
    CHECK(d == NULL);
    size_t full = dm_last_error_message(NULL, 0);
    CHECK(full > 0);
    char big[256];
    CHECK(dm_last_error_message(big, sizeof big) == full);
    CHECK(strlen(big) == full);
    CHECK(strstr(big, "desc") != NULL);
    char small[4] = {'x', 'x', 'x', 'x'};
    CHECK(dm_last_error_message(small, sizeof small) == full);
    CHECK(small[3] == '\0' && strlen(small) == 3 && strncmp(small, big, 3) == 0);
    /* A successful call clears the message. */
    dm_ccd_options o;
    dm_ccd_options_default(&o);
    double p[12] = {0}, q[12] = {0};
    q[0] = 1.0;
    p[3] = 5, p[7] = 5, p[11] = 5; /* a triangle far away */
    q[3] = 5, q[7] = 5, q[11] = 5;
    int hit = -1;
    double toi = -1;
    CHECK_STATUS(dm_ccd_vertex_face(p, q, &o, &hit, &toi), DM_STATUS_OK);
    CHECK(dm_last_error_message(NULL, 0) == 0);
}

static void test_create_errors(const tube *t) {
    dm_mesh_desc d;
    dm_deformer *out = NULL;
    mesh_desc(t, &d);
    CHECK_STATUS(dm_deformer_create(&d, NULL), DM_STATUS_NULL_POINTER);

    mesh_desc(t, &d);
    d.struct_size = 8;
    CHECK_STATUS(dm_deformer_create(&d, &out), DM_STATUS_STRUCT_SIZE);

    mesh_desc(t, &d);
    d.positions = NULL;
    CHECK_STATUS(dm_deformer_create(&d, &out), DM_STATUS_NULL_POINTER);

    mesh_desc(t, &d);
    d.face_indices = NULL;
    CHECK_STATUS(dm_deformer_create(&d, &out), DM_STATUS_NULL_POINTER);

    mesh_desc(t, &d);
    d.position_stride = 5;
    CHECK_STATUS(dm_deformer_create(&d, &out), DM_STATUS_INVALID_ARGUMENT);

    mesh_desc(t, &d);
    d.weld_tolerance = NAN;
    CHECK_STATUS(dm_deformer_create(&d, &out), DM_STATUS_NON_FINITE);

    tube bad = *t;
    bad.positions[7] = NAN;
    mesh_desc(&bad, &d);
    CHECK_STATUS(dm_deformer_create(&d, &out), DM_STATUS_NON_FINITE);
    bad = *t;
    bad.positions[7] = INFINITY;
    mesh_desc(&bad, &d);
    CHECK_STATUS(dm_deformer_create(&d, &out), DM_STATUS_NON_FINITE);

    bad = *t;
    bad.indices[5] = VERTS;
    mesh_desc(&bad, &d);
    CHECK_STATUS(dm_deformer_create(&d, &out), DM_STATUS_INDEX_OUT_OF_RANGE);
    CHECK(out == NULL); /* out-parameters are written only on success */

    dm_deformer_destroy(NULL); /* a no-op */
}

static void test_skin_and_bind_errors(const tube *t) {
    dm_mesh_desc d;
    mesh_desc(t, &d);
    dm_deformer *deformer = NULL;
    CHECK_STATUS(dm_deformer_create(&d, &deformer), DM_STATUS_OK);
    dm_skin_desc s;

    CHECK_STATUS(dm_deformer_set_skin(NULL, &s), DM_STATUS_NULL_POINTER);
    CHECK_STATUS(dm_deformer_set_skin(deformer, NULL), DM_STATUS_NULL_POINTER);
    skin_desc(t, &s);
    s.struct_size = 4;
    CHECK_STATUS(dm_deformer_set_skin(deformer, &s), DM_STATUS_STRUCT_SIZE);
    skin_desc(t, &s);
    s.influences_per_vertex = 0;
    CHECK_STATUS(dm_deformer_set_skin(deformer, &s), DM_STATUS_INVALID_ARGUMENT);
    skin_desc(t, &s);
    s.bone_indices = NULL;
    CHECK_STATUS(dm_deformer_set_skin(deformer, &s), DM_STATUS_NULL_POINTER);

    tube bad = *t;
    bad.bones[11] = 2;
    skin_desc(&bad, &s);
    CHECK_STATUS(dm_deformer_set_skin(deformer, &s), DM_STATUS_INDEX_OUT_OF_RANGE);
    bad = *t;
    bad.weights[3] = NAN;
    skin_desc(&bad, &s);
    CHECK_STATUS(dm_deformer_set_skin(deformer, &s), DM_STATUS_NON_FINITE);
    bad = *t;
    bad.weights[3] = -0.5f;
    skin_desc(&bad, &s);
    CHECK_STATUS(dm_deformer_set_skin(deformer, &s), DM_STATUS_INVALID_ARGUMENT);
    float ibm[32];
    identity(ibm);
    identity(ibm + 16);
    ibm[20] = NAN;
    skin_desc(t, &s);
    s.inverse_bind_matrices = ibm;
    CHECK_STATUS(dm_deformer_set_skin(deformer, &s), DM_STATUS_NON_FINITE);

    /* Evaluate before bind, and evaluate without a skin. */
    float bones[32], out[VERTS * 3];
    identity(bones);
    identity(bones + 16);
    CHECK_STATUS(dm_deformer_evaluate(deformer, bones, 2, out, 0), DM_STATUS_NOT_BOUND);
    dm_settings settings;
    dm_settings_default(&settings);
    CHECK_STATUS(dm_deformer_bind(deformer, &settings), DM_STATUS_OK);
    CHECK_STATUS(dm_deformer_evaluate(deformer, bones, 2, out, 0), DM_STATUS_NO_SKIN);

    CHECK_STATUS(dm_deformer_bind(NULL, &settings), DM_STATUS_NULL_POINTER);
    CHECK_STATUS(dm_deformer_bind(deformer, NULL), DM_STATUS_NULL_POINTER);
    dm_settings_default(&settings);
    settings.struct_size = 12;
    CHECK_STATUS(dm_deformer_bind(deformer, &settings), DM_STATUS_STRUCT_SIZE);
    dm_settings_default(&settings);
    settings.smoothing_step = NAN;
    CHECK_STATUS(dm_deformer_bind(deformer, &settings), DM_STATUS_NON_FINITE);
    dm_settings_default(&settings);
    settings.smoothing_step = 0.0f;
    CHECK_STATUS(dm_deformer_bind(deformer, &settings), DM_STATUS_INVALID_ARGUMENT);
    dm_settings_default(&settings);
    settings.smoothing_weights = 77;
    CHECK_STATUS(dm_deformer_bind(deformer, &settings), DM_STATUS_INVALID_ARGUMENT);
    dm_settings_default(&settings);
    settings.min_separation = -1.0f;
    CHECK_STATUS(dm_deformer_bind(deformer, &settings), DM_STATUS_INVALID_ARGUMENT);
    /* The default CCD tolerance is 0 (follow the separation), and valid; a negative one not. */
    dm_settings_default(&settings);
    CHECK(settings.ccd_tolerance == 0.0);
    settings.min_separation = 1e-2f;
    CHECK_STATUS(dm_deformer_bind(deformer, &settings), DM_STATUS_OK);
    settings.ccd_tolerance = -1e-4;
    CHECK_STATUS(dm_deformer_bind(deformer, &settings), DM_STATUS_INVALID_ARGUMENT);
    settings.ccd_tolerance = 1e-3;
    CHECK_STATUS(dm_deformer_bind(deformer, &settings), DM_STATUS_OK);
    float mask[VERTS];
    for (int i = 0; i < VERTS; i++) mask[i] = 1.0f;
    mask[9] = INFINITY;
    dm_settings_default(&settings);
    settings.smoothing_mask = mask;
    CHECK_STATUS(dm_deformer_bind(deformer, &settings), DM_STATUS_NON_FINITE);
    dm_deformer_destroy(deformer);
}

static void test_evaluate_errors(const tube *t) {
    dm_deformer *d = bound_tube(t, 10, 1);
    float bones[32], out[VERTS * 3];
    identity(bones);
    identity(bones + 16);
    CHECK_STATUS(dm_deformer_evaluate(NULL, bones, 2, out, 0), DM_STATUS_NULL_POINTER);
    CHECK_STATUS(dm_deformer_evaluate(d, NULL, 2, out, 0), DM_STATUS_NULL_POINTER);
    CHECK_STATUS(dm_deformer_evaluate(d, bones, 2, NULL, 0), DM_STATUS_NULL_POINTER);
    CHECK_STATUS(dm_deformer_evaluate(d, bones, 1, out, 0), DM_STATUS_BONE_COUNT_MISMATCH);
    CHECK_STATUS(dm_deformer_evaluate(d, bones, 2, out, 6), DM_STATUS_INVALID_ARGUMENT);
    bones[16 + 13] = INFINITY;
    CHECK_STATUS(dm_deformer_evaluate(d, bones, 2, out, 0), DM_STATUS_NON_FINITE);
    float points[VERTS * 3];
    memcpy(points, t->positions, sizeof points);
    points[4] = NAN;
    CHECK_STATUS(dm_deformer_evaluate_points(d, points, 0, out, 0), DM_STATUS_NON_FINITE);
    CHECK_STATUS(dm_deformer_evaluate_points(d, NULL, 0, out, 0), DM_STATUS_NULL_POINTER);

    /* Finite input too large for single precision once skinned (the tube's top, z = 2,
       scaled by 3e38) or smoothed (neighbours of +-3e38 summed): an error, and the output
       keeps what it held. */
    for (int i = 0; i < VERTS * 3; i++) out[i] = 7.0f;
    identity(bones);
    identity(bones + 16);
    bones[16] = bones[16 + 5] = bones[16 + 10] = 3e38f;
    CHECK_STATUS(dm_deformer_evaluate(d, bones, 2, out, 0), DM_STATUS_NON_FINITE);
    memcpy(points, t->positions, sizeof points);
    for (int i = 0; i < VERTS; i++) points[3 * i] = (i % 2) ? 3e38f : -3e38f;
    CHECK_STATUS(dm_deformer_evaluate_points(d, points, 0, out, 0), DM_STATUS_NON_FINITE);
    for (int i = 0; i < VERTS * 3; i++) CHECK(out[i] == 7.0f);
    char message[512];
    dm_last_error_message(message, sizeof message);
    CHECK(strstr(message, "single precision") != NULL);

    dm_collision_report report;
    CHECK_STATUS(dm_deformer_collision_report(d, NULL), DM_STATUS_NULL_POINTER);
    report.struct_size = 4;
    CHECK_STATUS(dm_deformer_collision_report(d, &report), DM_STATUS_STRUCT_SIZE);
    dm_topology_info info;
    info.struct_size = 4;
    CHECK_STATUS(dm_deformer_topology(d, &info), DM_STATUS_STRUCT_SIZE);
    CHECK_STATUS(dm_deformer_topology(NULL, &info), DM_STATUS_NULL_POINTER);
    dm_deformer_destroy(d);
}

static void test_rest_pose_reproduces(const tube *t) {
    for (uint32_t collisions = 0; collisions < 2; collisions++) {
        dm_deformer *d = bound_tube(t, 10, collisions);
        float bones[32], out[VERTS * 3];
        identity(bones);
        identity(bones + 16);
        CHECK_STATUS(dm_deformer_evaluate(d, bones, 2, out, 0), DM_STATUS_OK);
        double err = max_distance(out, t->positions, VERTS);
        CHECK(err < 1e-5);
        if (!(err < 1e-5)) fprintf(stderr, "rest pose error %g (collisions %u)\n", err, collisions);
        dm_deformer_destroy(d);
    }
}

static void test_rigid_motion(const tube *t) {
    dm_deformer *d = bound_tube(t, 10, 1);
    float m[16], bones[32], out[VERTS * 3], expected[VERTS * 3];
    rigid(m, 0.7, 1.5f, -2.0f, 0.25f);
    memcpy(bones, m, sizeof m);
    memcpy(bones + 16, m, sizeof m);
    CHECK_STATUS(dm_deformer_evaluate(d, bones, 2, out, 0), DM_STATUS_OK);
    for (int i = 0; i < VERTS; i++) transform(m, t->positions + 3 * i, expected + 3 * i);
    double err = max_distance(out, expected, VERTS);
    CHECK(err < 1e-5);
    if (!(err < 1e-5)) fprintf(stderr, "rigid motion error %g\n", err);
    dm_deformer_destroy(d);
}

/* Plain linear blend skinning, written independently of the library. */
static void lbs(const tube *t, const float bones[32], float *out) {
    for (int v = 0; v < VERTS; v++) {
        float acc[3] = {0, 0, 0};
        for (int k = 0; k < 2; k++) {
            float p[3];
            transform(bones + 16 * t->bones[2 * v + k], t->positions + 3 * v, p);
            for (int c = 0; c < 3; c++) acc[c] += t->weights[2 * v + k] * p[c];
        }
        memcpy(out + 3 * v, acc, sizeof acc);
    }
}

static void test_zero_iterations_is_plain_skinning(const tube *t) {
    dm_deformer *d = bound_tube(t, 0, 0);
    float bones[32], out[VERTS * 3], expected[VERTS * 3];
    bend_pose(bones, 1.0);
    CHECK_STATUS(dm_deformer_evaluate(d, bones, 2, out, 0), DM_STATUS_OK);
    lbs(t, bones, expected);
    double err = max_distance(out, expected, VERTS);
    CHECK(err < 1e-5);
    if (!(err < 1e-5)) fprintf(stderr, "zero iterations vs LBS error %g\n", err);
    dm_deformer_destroy(d);
}

static void test_mush_bends_and_points_agree(const tube *t) {
    dm_deformer *d = bound_tube(t, 10, 0);
    float bones[32], out[VERTS * 3], skinned[VERTS * 3], from_points[VERTS * 3];
    bend_pose(bones, 1.2);
    CHECK_STATUS(dm_deformer_evaluate(d, bones, 2, out, 0), DM_STATUS_OK);
    lbs(t, bones, skinned);
    double diff = max_distance(out, skinned, VERTS);
    CHECK(diff > 1e-4 && diff < 0.5); /* Delta Mush changes the bend, but stays near it */
    CHECK_STATUS(dm_deformer_evaluate_points(d, skinned, 0, from_points, 0), DM_STATUS_OK);
    CHECK(max_distance(out, from_points, VERTS) < 1e-5);

    /* Strided output: 4 floats per vertex, the 4th untouched. */
    float strided[VERTS * 4];
    for (int i = 0; i < VERTS * 4; i++) strided[i] = -7.0f;
    CHECK_STATUS(dm_deformer_evaluate(d, bones, 2, strided, 16), DM_STATUS_OK);
    int ok = 1;
    for (int i = 0; i < VERTS; i++) {
        for (int c = 0; c < 3; c++) ok &= strided[4 * i + c] == out[3 * i + c];
        ok &= strided[4 * i + 3] == -7.0f;
    }
    CHECK(ok);

    dm_collision_report report;
    report.struct_size = sizeof report;
    CHECK_STATUS(dm_deformer_collision_report(d, &report), DM_STATUS_OK);
    CHECK(report.skinning_ms >= 0.0 && report.smoothing_ms >= 0.0);
    size_t count = 99;
    CHECK_STATUS(dm_deformer_collisions(d, NULL, 0, &count), DM_STATUS_OK);
    CHECK(count == report.event_count);
    float scales[VERTS];
    CHECK_STATUS(dm_deformer_delta_scales(d, scales, VERTS), DM_STATUS_OK);
    CHECK_STATUS(dm_deformer_delta_scales(d, scales, VERTS - 1), DM_STATUS_COUNT_MISMATCH);
    dm_deformer_destroy(d);
}

static int compare_doubles(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double tube_distance(const tube *t, uint32_t a, uint32_t b) {
    return max_distance(t->positions + 3 * a, t->positions + 3 * b, 1);
}

/* The tube's median edge length (the upper middle one) over its bounding-box diagonal,
 * from its own rings: the edges along each ring and between consecutive rings. */
static double tube_median_edge(const tube *t) {
    enum { EDGES = RINGS * SEGS + (RINGS - 1) * SEGS };
    double lengths[EDGES];
    int n = 0;
    for (int r = 0; r < RINGS; r++) {
        for (int s = 0; s < SEGS; s++) {
            uint32_t v = (uint32_t)(r * SEGS + s);
            lengths[n++] = tube_distance(t, v, (uint32_t)(r * SEGS + (s + 1) % SEGS));
            if (r + 1 < RINGS) lengths[n++] = tube_distance(t, v, v + SEGS);
        }
    }
    qsort(lengths, EDGES, sizeof lengths[0], compare_doubles);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int v = 0; v < VERTS; v++) {
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], t->positions[3 * v + k]);
            hi[k] = fmax(hi[k], t->positions[3 * v + k]);
        }
    }
    double diagonal = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                           (hi[2] - lo[2]) * (hi[2] - lo[2]));
    return lengths[EDGES / 2] / diagonal;
}

static void test_topology_queries(const tube *t) {
    dm_deformer *d = bound_tube(t, 10, 0);
    dm_topology_info info;
    info.struct_size = sizeof info;
    CHECK_STATUS(dm_deformer_topology(d, &info), DM_STATUS_OK);
    CHECK(info.vertex_count == VERTS);
    CHECK(info.face_count == QUADS);
    /* Rings: SEGS edges each; between rings: SEGS each. */
    CHECK(info.edge_count == RINGS * SEGS + (RINGS - 1) * SEGS);
    CHECK(info.boundary_edge_count == 2 * SEGS);
    CHECK(info.nonmanifold_edge_count == 0);

    uint32_t v = 3 * SEGS + 5, expected[4] = {2 * SEGS + 5, 3 * SEGS + 4, 3 * SEGS + 6, 4 * SEGS + 5};
    size_t count = 0;
    CHECK_STATUS(dm_deformer_vertex_neighbors(d, v, NULL, 0, &count), DM_STATUS_OK);
    CHECK(count == 4);
    uint32_t got[8];
    CHECK_STATUS(dm_deformer_vertex_neighbors(d, v, got, 8, &count), DM_STATUS_OK);
    CHECK(count == 4 && memcmp(got, expected, sizeof expected) == 0);
    CHECK_STATUS(dm_deformer_vertex_neighbors(d, v, got, 2, &count), DM_STATUS_BUFFER_TOO_SMALL);
    CHECK(count == 4 && got[0] == expected[0] && got[1] == expected[1]);
    CHECK_STATUS(dm_deformer_vertex_neighbors(d, VERTS, got, 8, &count), DM_STATUS_INDEX_OUT_OF_RANGE);
    CHECK_STATUS(dm_deformer_vertex_neighbors(d, v, got, 8, NULL), DM_STATUS_NULL_POINTER);

    size_t pairs = 99;
    CHECK_STATUS(dm_deformer_find_self_intersections(d, t->positions, 0, NULL, 0, &pairs), DM_STATUS_OK);
    CHECK(pairs == 0);

    float median = -1.0f;
    CHECK_STATUS(dm_deformer_median_edge_length(d, &median), DM_STATUS_OK);
    double expected_median = tube_median_edge(t);
    CHECK(fabs(median - expected_median) <= 1e-5 * expected_median);
    CHECK_STATUS(dm_deformer_median_edge_length(d, NULL), DM_STATUS_NULL_POINTER);
    CHECK_STATUS(dm_deformer_median_edge_length(NULL, &median), DM_STATUS_NULL_POINTER);
    dm_deformer_destroy(d);
}

static void test_welding(void) {
    /* Two triangles sharing an edge, but with the shared vertices duplicated (a UV seam). */
    float p[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, /* second copy: */ 1, 0, 0, 0, 1, 0, 1, 1, 0};
    uint32_t idx[] = {0, 1, 2, 3, 5, 4};
    dm_mesh_desc d;
    dm_mesh_desc_default(&d);
    d.vertex_count = 6;
    d.positions = p;
    d.face_count = 2;
    d.face_indices = idx;
    dm_deformer *welded = NULL, *apart = NULL;
    CHECK_STATUS(dm_deformer_create(&d, &welded), DM_STATUS_OK);
    uint32_t map[6];
    CHECK_STATUS(dm_deformer_weld_map(welded, map, 6), DM_STATUS_OK);
    CHECK(map[3] == map[1] && map[4] == map[2] && map[0] != map[5]);
    CHECK_STATUS(dm_deformer_weld_map(welded, map, 5), DM_STATUS_COUNT_MISMATCH);
    dm_topology_info info;
    info.struct_size = sizeof info;
    CHECK_STATUS(dm_deformer_topology(welded, &info), DM_STATUS_OK);
    CHECK(info.vertex_count == 4 && info.edge_count == 5 && info.boundary_edge_count == 4);

    d.weld_tolerance = -1.0f;
    CHECK_STATUS(dm_deformer_create(&d, &apart), DM_STATUS_OK);
    CHECK_STATUS(dm_deformer_topology(apart, &info), DM_STATUS_OK);
    CHECK(info.vertex_count == 6 && info.edge_count == 6 && info.boundary_edge_count == 6);
    dm_deformer_destroy(welded);
    dm_deformer_destroy(apart);
}

static void test_rigid_weights_helper(const tube *t) {
    float joints[] = {0, 0, 0, 0, 0, 1, 0, 0, 2};
    int32_t parents[] = {-1, 0, 1};
    uint32_t bones[VERTS];
    CHECK_STATUS(dm_skeleton_rigid_weights(joints, parents, 3, t->positions, 0, VERTS, bones), DM_STATUS_OK);
    /* A vertex follows the joint whose transform moves the nearest bone segment (the
     * segment's parent end): the bottom ring follows joint 0, the ring at z = 1.75 joint 1. */
    CHECK(bones[0] == 0 && bones[7 * SEGS] == 1);
    parents[2] = 9;
    CHECK_STATUS(dm_skeleton_rigid_weights(joints, parents, 3, t->positions, 0, VERTS, bones),
                 DM_STATUS_INDEX_OUT_OF_RANGE);
    CHECK_STATUS(dm_skeleton_rigid_weights(NULL, parents, 3, t->positions, 0, VERTS, bones),
                 DM_STATUS_NULL_POINTER);
}

/* A rigidly weighted tube bent by 135 degrees: plain skinning folds the inside of the joint
 * through itself. With resolution on, the result must have no intersecting face pair, events
 * must have been resolved, and the event list, report and delta scales must agree. */
static void test_collision_resolution(const tube *t) {
    tube rigid_tube = *t;
    for (int v = 0; v < VERTS; v++) {
        float w1 = t->positions[3 * v + 2] >= 1.0f ? 1.0f : 0.0f;
        rigid_tube.weights[2 * v + 0] = 1.0f - w1;
        rigid_tube.weights[2 * v + 1] = w1;
    }
    float bones[32], out[VERTS * 3], skinned[VERTS * 3];
    bend_pose(bones, 135.0 * 3.14159265358979 / 180.0);
    lbs(&rigid_tube, bones, skinned);
    dm_deformer *d = bound_tube(&rigid_tube, 10, 1);
    size_t skinned_pairs = 0, result_pairs = 99;
    CHECK_STATUS(dm_deformer_find_self_intersections(d, skinned, 0, NULL, 0, &skinned_pairs), DM_STATUS_OK);
    CHECK(skinned_pairs > 0); /* the scene really folds through itself */
    CHECK_STATUS(dm_deformer_evaluate(d, bones, 2, out, 0), DM_STATUS_OK);
    CHECK_STATUS(dm_deformer_find_self_intersections(d, out, 0, NULL, 0, &result_pairs), DM_STATUS_OK);
    dm_collision_report report;
    report.struct_size = sizeof report;
    CHECK_STATUS(dm_deformer_collision_report(d, &report), DM_STATUS_OK);
    printf("collision resolution: skinning %zu pairs, result %zu pairs, %u events, %u frozen, "
           "min delta scale %g\n", skinned_pairs, result_pairs, report.event_count,
           report.frozen_vertex_count, report.min_delta_scale);
    CHECK(result_pairs == 0);
    CHECK(report.event_count > 0 && report.frozen_vertex_count > 0);
    CHECK(report.min_delta_scale >= 0.0f && report.min_delta_scale < 1.0f);

    size_t count = 0;
    CHECK_STATUS(dm_deformer_collisions(d, NULL, 0, &count), DM_STATUS_OK);
    CHECK(count == report.event_count);
    dm_collision events[4096];
    size_t capacity = count < 4096 ? count : 4096;
    CHECK_STATUS(dm_deformer_collisions(d, events, capacity, &count), DM_STATUS_OK);
    int valid = 1;
    for (size_t i = 0; i < capacity; i++) {
        valid &= events[i].kind == DM_COLLISION_VERTEX_FACE || events[i].kind == DM_COLLISION_EDGE_EDGE;
        valid &= events[i].time >= 0.0f && events[i].time <= 1.0f;
        for (int k = 0; k < 4; k++) valid &= events[i].vertices[k] < VERTS;
    }
    CHECK(valid);
    if (count > 1) {
        CHECK_STATUS(dm_deformer_collisions(d, events, 1, &count), DM_STATUS_BUFFER_TOO_SMALL);
    }
    float scales[VERTS];
    CHECK_STATUS(dm_deformer_delta_scales(d, scales, VERTS), DM_STATUS_OK);
    float smallest = 1.0f;
    for (int i = 0; i < VERTS; i++) smallest = scales[i] < smallest ? scales[i] : smallest;
    CHECK(smallest == report.min_delta_scale);
    CHECK_STATUS(dm_deformer_delta_scales(NULL, scales, VERTS), DM_STATUS_NULL_POINTER);
    CHECK_STATUS(dm_deformer_find_self_intersections(d, NULL, 0, NULL, 0, &count), DM_STATUS_NULL_POINTER);
    CHECK_STATUS(dm_deformer_find_self_intersections(d, out, 0, NULL, 0, NULL), DM_STATUS_NULL_POINTER);
    CHECK_STATUS(dm_deformer_collisions(d, NULL, 0, NULL), DM_STATUS_NULL_POINTER);
    dm_deformer_destroy(d);
}

int main(void) {
    tube *t = malloc(sizeof *t);
    if (!t) return 2;
    make_tube(t);
    test_version_and_names();
    test_last_error_message();
    test_create_errors(t);
    test_skin_and_bind_errors(t);
    test_evaluate_errors(t);
    test_rest_pose_reproduces(t);
    test_rigid_motion(t);
    test_zero_iterations_is_plain_skinning(t);
    test_mush_bends_and_points_agree(t);
    test_topology_queries(t);
    test_welding();
    test_rigid_weights_helper(t);
    test_collision_resolution(t);
    free(t);
    return dm_test_summary();
}
