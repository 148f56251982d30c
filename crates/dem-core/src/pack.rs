//! Random loose packings: the starting point of every assembly.

use crate::dim::{Dim, Two, Vector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A loose random packing in a square (cubic) periodic box of side `side`.
#[derive(Debug, Clone, PartialEq)]
pub struct LoosePacking<D: Dim = Two> {
    /// Centres, inside `[0, side)^N`.
    pub centres: Vec<D::Vec>,
    /// Radii.
    pub radii: Vec<f64>,
    /// Side of the periodic box.
    pub side: f64,
}

/// Why a loose packing could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PackError {
    /// The parameters are out of range.
    #[error("invalid packing parameter {field}: {reason}")]
    Invalid {
        /// Which parameter.
        field: &'static str,
        /// Why.
        reason: String,
    },
    /// Random sequential addition found no free place.
    #[error(
        "no free place for disc {disc} of {n} after {attempts} attempts: the target solid fraction {fraction} is too dense for random placement (use at most about 0.5)"
    )]
    Jammed {
        /// Disc that could not be placed.
        disc: usize,
        /// Number of discs asked for.
        n: usize,
        /// Attempts made for it.
        attempts: usize,
        /// The target solid fraction.
        fraction: f64,
    },
}

/// `n` discs with radii uniform in `[r_min, r_max]`, placed without overlap
/// by random sequential addition (largest first) in a square periodic box
/// sized for solid fraction `fraction`: [`loose`] in the plane.
pub fn random_loose(
    n: usize,
    r_min: f64,
    r_max: f64,
    fraction: f64,
    seed: u64,
) -> Result<LoosePacking, PackError> {
    loose::<Two>(n, r_min, r_max, fraction, seed)
}

/// `n` particles (discs or spheres) with radii uniform in `[r_min, r_max]`,
/// placed without overlap by random sequential addition (largest first) in
/// a square (cubic) periodic box sized for solid fraction `fraction`. The
/// same seed gives the same packing. Particles are numbered along a
/// Z-order curve across the box, so that neighbours in space are mostly
/// neighbours in memory.
pub fn loose<D: Dim>(
    n: usize,
    r_min: f64,
    r_max: f64,
    fraction: f64,
    seed: u64,
) -> Result<LoosePacking<D>, PackError> {
    if n == 0 {
        return Err(PackError::Invalid {
            field: "n",
            reason: "need at least one disc".into(),
        });
    }
    if !(r_min > 0.0 && r_min.is_finite()) {
        return Err(PackError::Invalid {
            field: "r_min",
            reason: format!("must be positive and finite, got {r_min}"),
        });
    }
    if !(r_max >= r_min && r_max.is_finite()) {
        return Err(PackError::Invalid {
            field: "r_max",
            reason: format!("must be finite and at least r_min = {r_min}, got {r_max}"),
        });
    }
    if !(fraction > 0.0 && fraction < 0.9) {
        return Err(PackError::Invalid {
            field: "fraction",
            reason: format!("must be in (0, 0.9), got {fraction}"),
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut radii: Vec<f64> = (0..n)
        .map(|_| {
            if r_max > r_min {
                rng.random_range(r_min..=r_max)
            } else {
                r_min
            }
        })
        .collect();
    radii.sort_by(|a, b| b.total_cmp(a));
    let solid: f64 = radii.iter().map(|&r| D::measure(r)).sum();
    // At least two largest diameters plus room, so that a periodic cell of
    // this side is valid.
    let side = D::root(solid / fraction).max(4.0 * r_max + 1e-9);
    let nb = ((side / (2.0 * r_max)).floor() as usize).max(1);
    let bw = side / nb as f64;
    let axes = D::N;
    let bin = |p: D::Vec| {
        let x = D::components(p);
        let mut c = [0usize; 3];
        for a in 0..axes {
            c[a] = ((x[a] / bw) as usize).min(nb - 1);
        }
        c
    };
    let index = |c: [usize; 3]| (c[2] * nb + c[1]) * nb + c[0];
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); nb.pow(axes as u32)];
    let mut centres: Vec<D::Vec> = Vec::with_capacity(n);
    const ATTEMPTS: usize = 200_000;
    for (i, &ri) in radii.iter().enumerate() {
        let mut placed = false;
        for _ in 0..ATTEMPTS {
            let mut x = [0.0; 3];
            for c in x.iter_mut().take(axes) {
                *c = rng.random_range(0.0..side);
            }
            let p = D::from_components(x);
            let c = bin(p);
            let free = (0..3usize.pow(axes as u32)).all(|k| {
                let mut g = [0usize; 3];
                for a in 0..axes {
                    g[a] = (c[a] + nb + (k / 3usize.pow(a as u32)) % 3 - 1) % nb;
                }
                grid[index(g)].iter().all(|&j| {
                    let mut d = D::components(p - centres[j as usize]);
                    for x in d.iter_mut().take(axes) {
                        *x -= side * (*x / side).round();
                    }
                    let r = ri + radii[j as usize];
                    D::from_components(d).norm2() >= r * r
                })
            });
            if free {
                grid[index(c)].push(i as u32);
                centres.push(p);
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(PackError::Jammed {
                disc: i,
                n,
                attempts: ATTEMPTS,
                fraction,
            });
        }
    }
    // Number along a Z-order (Morton) curve over the grid: particles close
    // in space are close in memory, and runs of consecutive indices fill
    // compact patches.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| (morton(bin(centres[i]), axes), i));
    Ok(LoosePacking {
        centres: order.iter().map(|&i| centres[i]).collect(),
        radii: order.iter().map(|&i| radii[i]).collect(),
        side,
    })
}

/// Interleave the bits of the first `axes` coordinates of `c` (the Z-order
/// curve index): bit `i` of axis `a` lands at bit `axes·i + a`.
fn morton(c: [usize; 3], axes: usize) -> u64 {
    let mut code = 0u64;
    for i in 0..64 / axes {
        for (a, &x) in c.iter().enumerate().take(axes) {
            code |= ((x as u64 >> i) & 1) << (axes * i + a);
        }
    }
    code
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packing_has_no_overlap_and_is_reproducible() {
        let p = random_loose(300, 0.5, 1.0, 0.4, 7).unwrap();
        assert_eq!(p, random_loose(300, 0.5, 1.0, 0.4, 7).unwrap());
        assert_ne!(p, random_loose(300, 0.5, 1.0, 0.4, 8).unwrap());
        for i in 0..300 {
            assert!(p.radii[i] >= 0.5 && p.radii[i] <= 1.0);
            for j in 0..i {
                let mut d = p.centres[i] - p.centres[j];
                d.x -= p.side * (d.x / p.side).round();
                d.y -= p.side * (d.y / p.side).round();
                assert!(d.norm() >= p.radii[i] + p.radii[j] - 1e-12, "{i} {j}");
            }
        }
        let solid: f64 = p.radii.iter().map(|r| std::f64::consts::PI * r * r).sum();
        assert!((solid / (p.side * p.side) - 0.4).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_name_the_field() {
        let e = random_loose(10, -1.0, 1.0, 0.4, 0).unwrap_err();
        assert!(e.to_string().contains("r_min"), "{e}");
        let e = random_loose(10, 0.5, 0.4, 0.4, 0).unwrap_err();
        assert!(e.to_string().contains("r_max"), "{e}");
        let e = random_loose(10, 0.5, 1.0, f64::NAN, 0).unwrap_err();
        assert!(e.to_string().contains("fraction"), "{e}");
    }
}
