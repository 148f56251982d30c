#ifndef NONCOAX_PLASTICITY_H
#define NONCOAX_PLASTICITY_H

/* Generated from crates/plasticity-c/src/lib.rs by cbindgen: do not edit (NONCOAX_BLESS=1 cargo test -p plasticity-c rewrites it). */

#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>

/**
 * The outcome of a call.
 */
typedef enum NcxStatus {
  /**
   * Success: the outputs are written.
   */
  NCX_OK = 0,
  /**
   * A required pointer was null.
   */
  NCX_NULL_POINTER = 1,
  /**
   * The rule or the elastic compliance was refused (a negative or
   * non-finite modulus, a zero or out-of-plane `N̂1`, a compliance that is
   * not positive definite).
   */
  NCX_INVALID_MODEL = 2,
  /**
   * The stress has no frame (isotropic), or an argument is not finite.
   */
  NCX_NO_FRAME = 3,
  /**
   * No stress increment gives the strain increment (a rule too strongly
   * non-associated to be driven by strain).
   */
  NCX_NO_SOLUTION = 4,
  /**
   * Several stress increments give it.
   */
  NCX_SEVERAL_SOLUTIONS = 5,
  /**
   * A zone's compliance is singular.
   */
  NCX_SINGULAR = 6,
  /**
   * An internal error (a bug): the message says what.
   */
  NCX_INTERNAL = 7,
} NcxStatus;

/**
 * A material model: created by [`ncx_model_new`], freed by
 * [`ncx_model_free`]. Immutable once made, so one model may be used from
 * many threads at once.
 */
typedef struct NcxModel NcxModel;

/**
 * The calibrated rule: moduli (strain per unit stress, `≥ 0`) and
 * directions as `[d, s, q]` (normalised on creation; `n1[2]` must be 0).
 */
typedef struct NcxRule {
  /**
   * `K1`, the modulus of the in-plane loading mechanism.
   */
  double k1;
  /**
   * `K2`, the modulus of the non-coaxial mechanism.
   */
  double k2;
  /**
   * `N̂1`, the flow direction of mechanism 1.
   */
  double n1[3];
  /**
   * `M̂1`, its loading direction.
   */
  double m1[3];
} NcxRule;

/**
 * A symmetric 2×2 tensor by its components (shear not doubled).
 */
typedef struct NcxTensor {
  /**
   * `A11`.
   */
  double xx;
  /**
   * `A22`.
   */
  double yy;
  /**
   * `A12 = A21`.
   */
  double xy;
} NcxTensor;

/**
 * The result of a strain-driven update.
 */
typedef struct NcxUpdate {
  /**
   * The stress increment.
   */
  struct NcxTensor dsigma;
  /**
   * The consistent tangent `D` of its zone, row-major, Mandel:
   * `dσ = D·dε` for every strain increment whose answer lies in that zone.
   */
  double tangent[9];
  /**
   * 1 where mechanism 1 is loading in that zone.
   */
  int32_t loading;
  /**
   * 1 where `dσ_q ≥ 0` in that zone.
   */
  int32_t dsigma_q_nonnegative;
  /**
   * 1 where the answer lies on a boundary between zones (the tangent is
   * then that of the first zone: unloading before loading, `dσ_q ≥ 0`
   * before `dσ_q < 0`).
   */
  int32_t on_boundary;
} NcxUpdate;

#ifdef __cplusplus
extern "C" {
#endif // __cplusplus

/**
 * Creates a material model from the rule `rule` and the elastic compliance
 * `compliance` (9 entries, row-major, Mandel). With `measured_at` not null,
 * the compliance is taken as measured at that stress and turns with the
 * stress, like the rule's directions; with it null, it is fixed in `x, y`.
 * On success `*out` holds the model, to be freed with [`ncx_model_free`].
 *
 * # Safety
 *
 * Each pointer must be null or valid: `compliance` for 9 doubles, `out`
 * for writing a pointer. `rule`, `compliance` and `out` are required,
 * `measured_at` optional.
 */
enum NcxStatus ncx_model_new(const struct NcxRule *rule,
                             const double *compliance,
                             const struct NcxTensor *measured_at,
                             struct NcxModel **out);

/**
 * Frees a model made by [`ncx_model_new`] (null: nothing).
 *
 * # Safety
 *
 * `model` must be null or a pointer from [`ncx_model_new`] not yet freed.
 */
void ncx_model_free(struct NcxModel *model);

/**
 * The strain-driven update at the stress `sigma`: the stress increment
 * that gives the strain increment `deps`, its zone and the consistent
 * tangent, into `*out`.
 *
 * # Safety
 *
 * Each pointer must be null or valid; all are required.
 */
enum NcxStatus ncx_stress_increment(const struct NcxModel *model,
                                    const struct NcxTensor *sigma,
                                    const struct NcxTensor *deps,
                                    struct NcxUpdate *out);

/**
 * The stress-driven response at the stress `sigma`: the elastic and the
 * plastic strain increments of the stress increment `dsigma`.
 *
 * # Safety
 *
 * Each pointer must be null or valid; all are required.
 */
enum NcxStatus ncx_strain(const struct NcxModel *model,
                          const struct NcxTensor *sigma,
                          const struct NcxTensor *dsigma,
                          struct NcxTensor *elastic,
                          struct NcxTensor *plastic);

/**
 * The message of the last failed call on this thread (empty if none
 * failed), valid until the next call on this thread.
 */
const char *ncx_last_error(void);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* NONCOAX_PLASTICITY_H */
