/* A finite-element code's use of the rule, in miniature: one model, a
 * strain path whose deviatoric direction turns, the stress integrated
 * from the strain-driven updates. Each step is checked against the
 * consistent tangent and against the stress-driven response, and the
 * refusals are checked for their status and message. Prints the final
 * stress and the count of loading steps; exits non-zero on a failed check.
 *
 *   cc drive.c -I../../include libnoncoax_plasticity.a -lm -lpthread -ldl -o drive
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "noncoax_plasticity.h"

static int failures = 0;

static void check(int ok, const char *what) {
    if (!ok) {
        fprintf(stderr, "check failed: %s\n", what);
        failures++;
    }
}

/* Mandel components [xx, yy, sqrt(2) xy]. */
static void mandel(const NcxTensor *t, double m[3]) {
    m[0] = t->xx;
    m[1] = t->yy;
    m[2] = sqrt(2.0) * t->xy;
}

static double norm(const NcxTensor *t) {
    return sqrt(t->xx * t->xx + t->yy * t->yy + 2.0 * t->xy * t->xy);
}

int main(void) {
    const NcxRule rule = {3.0, 0.7, {0.2, 0.98, 0.0}, {0.35, 0.9, 0.25}};
    const double compliance[9] = {1.3, -0.2, 0.05, -0.2, 1.1, 0.02, 0.04, 0.03, 1.6};
    const NcxTensor measured_at = {-0.9, -1.1, 0.05};
    NcxModel *model = NULL;
    if (ncx_model_new(&rule, compliance, &measured_at, &model) != NCX_OK) {
        fprintf(stderr, "ncx_model_new: %s\n", ncx_last_error());
        return 2;
    }

    NcxTensor sigma = {-0.8, -1.25, 0.12};
    const int steps = 60;
    int loading = 0;
    for (int k = 0; k < steps; k++) {
        double t = 2.0 * k * M_PI / 80.0;
        NcxTensor deps = {2e-3 * cos(t), -2e-3 * cos(t) + 2e-4, 2e-3 * sin(t)};
        NcxUpdate u;
        if (ncx_stress_increment(model, &sigma, &deps, &u) != NCX_OK) {
            fprintf(stderr, "step %d: %s\n", k, ncx_last_error());
            return 3;
        }
        /* The tangent maps the strain increment to the stress increment. */
        double e[3], s[3];
        mandel(&deps, e);
        mandel(&u.dsigma, s);
        for (int i = 0; i < 3; i++) {
            double de = 0.0;
            for (int j = 0; j < 3; j++) de += u.tangent[3 * i + j] * e[j];
            check(fabs(de - s[i]) <= 1e-12 * norm(&u.dsigma), "tangent times deps is dsigma");
        }
        /* The stress-driven response of dsigma gives deps back. */
        NcxTensor el, pl;
        check(ncx_strain(model, &sigma, &u.dsigma, &el, &pl) == NCX_OK, "ncx_strain");
        NcxTensor back = {el.xx + pl.xx - deps.xx, el.yy + pl.yy - deps.yy, el.xy + pl.xy - deps.xy};
        check(norm(&back) <= 1e-12 * norm(&deps), "the strain of dsigma is deps");
        loading += u.loading;
        sigma.xx += u.dsigma.xx;
        sigma.yy += u.dsigma.yy;
        sigma.xy += u.dsigma.xy;
    }
    printf("sigma %.17g %.17g %.17g\n", sigma.xx, sigma.yy, sigma.xy);
    printf("loading %d of %d\n", loading, steps);

    /* Refusals: a status, and a message naming what is wrong. */
    NcxRule bad = rule;
    bad.k1 = -1.0;
    NcxModel *none = NULL;
    check(ncx_model_new(&bad, compliance, NULL, &none) == NCX_INVALID_MODEL && none == NULL,
          "a negative K1 is refused");
    check(strstr(ncx_last_error(), "k1") != NULL, "the message names k1");
    const double singular[9] = {1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0};
    check(ncx_model_new(&rule, singular, NULL, &none) == NCX_INVALID_MODEL,
          "a compliance that is not positive definite is refused");
    check(strstr(ncx_last_error(), "positive definite") != NULL, "the message says why");
    check(ncx_model_new(NULL, compliance, NULL, &none) == NCX_NULL_POINTER, "a null rule");
    check(strstr(ncx_last_error(), "rule") != NULL, "the message names the rule");
    const NcxTensor iso = {-1.0, -1.0, 0.0}, deps = {1e-3, 0.0, 0.0};
    NcxUpdate u;
    check(ncx_stress_increment(model, &iso, &deps, &u) == NCX_NO_FRAME, "an isotropic stress has no frame");
    check(ncx_stress_increment(model, &sigma, NULL, &u) == NCX_NULL_POINTER, "a null strain increment");
    check(strstr(ncx_last_error(), "deps") != NULL, "the message names deps");
    ncx_model_free(model);
    ncx_model_free(NULL);
    return failures == 0 ? 0 : 1;
}
