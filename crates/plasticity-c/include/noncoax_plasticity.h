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

/**
 * The rule of a 3D state on its principal frame `(d, s, w, q23, q13,
 * q12)` (Mandel components on the frame's unit tensors):
 * `dε_p = Σᵢ kᵢ·(nᵢ + tᵢ)·<mᵢ:dσ̃> + kq·dσ_q`, `dσ̃` the increment with
 * its shears by magnitude; the `rule` of a row of a 3D run's `fits.json`,
 * moduli in the units the caller's stresses are in.
 */
typedef struct NcxSpaceRule {
  /**
   * Coaxial mechanisms, 0 to 2 (the entries past it are ignored).
   */
  uint32_t mechanisms;
  /**
   * Each mechanism's modulus `k ≥ 0`.
   */
  double k[2];
  /**
   * Each mechanism's flow direction `n` on `(d, s, w)`.
   */
  double n[2][3];
  /**
   * Each mechanism's loading direction `m` on `(d, s, w, |q23|, |q13|,
   * |q12|)`.
   */
  double m[2][6];
  /**
   * The shears `t` that come with each mechanism's flow.
   */
  double t[2][3];
  /**
   * The non-coaxial moduli, row `j` the plastic shear of plane `j`.
   */
  double kq[3][3];
} NcxSpaceRule;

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
 * The plastic strain increment `plastic` of the 3D rule for the frame
 * stress increment `dsigma` (six numbers each).
 *
 * # Safety
 *
 * Each pointer must be null or valid; all are required.
 */
enum NcxStatus ncx_space_plastic_strain(const struct NcxSpaceRule *rule,
                                        const double (*dsigma)[6],
                                        double (*plastic)[6]);

/**
 * The strain-driven update of the 3D rule with the elastic compliance
 * `elastic` (6×6, row-major, on the frame): the stress increment `dsigma`
 * of the frame strain increment `deps` and its zone's consistent tangent
 * `tangent` (6×6, row-major).
 *
 * # Safety
 *
 * Each pointer must be null or valid; all are required.
 */
enum NcxStatus ncx_space_stress_increment(const struct NcxSpaceRule *rule,
                                          const double (*elastic)[6][6],
                                          const double (*deps)[6],
                                          double (*dsigma)[6],
                                          double (*tangent)[6][6]);

/**
 * The message of the last failed call on this thread (empty if none
 * failed), valid until the next call on this thread.
 */
const char *ncx_last_error(void);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* NONCOAX_PLASTICITY_H */
