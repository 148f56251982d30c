//! Statistics over packings (seeds), for ensembles and sweeps alike: mean,
//! sample standard deviation, standard error, the mean of unit vectors and
//! of angles, and a quantity's statistics beside each seed's value
//! ([`Stat`], [`DirectionStat`]).
//!
//! Undefined values are `None`, never NaN: the mean of nothing, the
//! standard deviation (and so the standard error) of fewer than two values,
//! the direction of vectors that cancel.

use serde::{Deserialize, Serialize};

/// The arithmetic mean; `None` for no values.
pub fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The sample standard deviation (divisor `n − 1`); `None` for fewer than
/// two values.
pub fn std(v: &[f64]) -> Option<f64> {
    if v.len() < 2 {
        return None;
    }
    let m = mean(v)?;
    let ss: f64 = v.iter().map(|x| (x - m).powi(2)).sum();
    Some((ss / (v.len() - 1) as f64).sqrt())
}

/// The standard error of the mean, `std/√n`; `None` for fewer than two
/// values.
pub fn stderr(v: &[f64]) -> Option<f64> {
    std(v).map(|s| s / (v.len() as f64).sqrt())
}

/// The component-wise mean of vectors; `None` for none.
pub fn mean_components(v: &[[f64; 3]]) -> Option<[f64; 3]> {
    if v.is_empty() {
        return None;
    }
    let mut m = [0.0; 3];
    for x in v {
        for (mi, xi) in m.iter_mut().zip(x) {
            *mi += xi / v.len() as f64;
        }
    }
    Some(m)
}

fn norm(a: &[f64; 3]) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The angle between two vectors in degrees (0 to 180).
pub fn angle_deg(a: &[f64; 3], b: &[f64; 3]) -> Option<f64> {
    let (na, nb) = (norm(a), norm(b));
    if na == 0.0 || nb == 0.0 {
        return None;
    }
    let c: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>() / (na * nb);
    Some(c.clamp(-1.0, 1.0).acos().to_degrees())
}

/// The mean of unit vectors (directions with a sign): their resultant made
/// unit, its length over the count `R̄` (1 when all agree, 0 when they
/// cancel), and the rms angle of the vectors from the mean direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanDirection {
    /// The mean direction (unit).
    pub direction: [f64; 3],
    /// Mean resultant length `R̄ = |Σ v̂|/n`.
    pub resultant: f64,
    /// Root mean square of the angles from the mean direction (degrees);
    /// `None` for fewer than two vectors.
    pub spread_deg: Option<f64>,
    /// `spread_deg/√n`, the standard error of the mean direction (degrees).
    pub stderr_deg: Option<f64>,
}

/// The mean direction of unit vectors (each normalised first); `None` for
/// none, or when they cancel.
pub fn mean_direction(v: &[[f64; 3]]) -> Option<MeanDirection> {
    let units: Vec<[f64; 3]> = v
        .iter()
        .filter(|x| norm(x) > 0.0)
        .map(|x| {
            let n = norm(x);
            [x[0] / n, x[1] / n, x[2] / n]
        })
        .collect();
    if units.len() != v.len() {
        return None;
    }
    let sum = mean_components(&units)?;
    let r = norm(&sum);
    if r <= 1e-12 {
        return None;
    }
    let direction = [sum[0] / r, sum[1] / r, sum[2] / r];
    let spread_deg = if units.len() < 2 {
        None
    } else {
        let angles: Vec<f64> = units
            .iter()
            .filter_map(|u| angle_deg(u, &direction))
            .collect();
        Some((angles.iter().map(|a| a * a).sum::<f64>() / angles.len() as f64).sqrt())
    };
    Some(MeanDirection {
        direction,
        resultant: r,
        spread_deg,
        stderr_deg: spread_deg.map(|s| s / (units.len() as f64).sqrt()),
    })
}

/// The circular mean of angles in degrees, in (−180, 180]; `None` for none
/// or when they cancel.
pub fn circular_mean_deg(v: &[f64]) -> Option<f64> {
    let units: Vec<[f64; 3]> = v
        .iter()
        .map(|a| [a.to_radians().cos(), a.to_radians().sin(), 0.0])
        .collect();
    let m = mean_direction(&units)?;
    Some(m.direction[1].atan2(m.direction[0]).to_degrees())
}

/// The difference of two angles in degrees, wrapped into (−180, 180].
pub fn wrap_deg(a: f64) -> f64 {
    let w = a.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

/// The circular standard deviation of angles in degrees (the sample
/// standard deviation of their differences from the circular mean, each
/// wrapped into (−180, 180]); `None` for fewer than two.
pub fn circular_std_deg(v: &[f64]) -> Option<f64> {
    let m = circular_mean_deg(v)?;
    let d: Vec<f64> = v.iter().map(|a| wrap_deg(a - m)).collect();
    std(&d)
}

/// One seed's value of a quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SeedValue {
    /// The seed.
    pub seed: u64,
    /// Its value.
    pub value: f64,
}

/// A quantity over the seeds that have it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    /// The quantity (`k1_kbar`, `porosity`, …).
    pub name: String,
    /// Seeds with a value.
    pub n: usize,
    /// Mean over them (circular for an angle).
    pub mean: Option<f64>,
    /// Sample standard deviation (divisor n − 1); none for one seed.
    pub std: Option<f64>,
    /// Standard error of the mean, `std/√n`.
    pub stderr: Option<f64>,
    /// `std/|mean|`, the relative scatter between packings.
    pub relative_std: Option<f64>,
    /// True for an angle in degrees, averaged on the circle.
    pub circular: bool,
    /// Each seed's value.
    pub values: Vec<SeedValue>,
}

impl Stat {
    /// The statistics of `values`.
    pub fn of(name: &str, values: Vec<SeedValue>, circular: bool) -> Stat {
        let v: Vec<f64> = values.iter().map(|s| s.value).collect();
        let (mean, std) = if circular {
            (circular_mean_deg(&v), circular_std_deg(&v))
        } else {
            (mean(&v), std(&v))
        };
        let stderr = std.map(|s| s / (v.len() as f64).sqrt());
        Stat {
            name: name.to_owned(),
            n: v.len(),
            mean,
            std,
            stderr,
            relative_std: match (std, mean) {
                (Some(s), Some(m)) if m != 0.0 && !circular => Some(s / m.abs()),
                _ => None,
            },
            circular,
            values,
        }
    }
}

/// One seed's unit vector.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SeedVector {
    /// The seed.
    pub seed: u64,
    /// Its components `[d, s, q]`.
    pub value: [f64; 3],
}

/// A fitted direction over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DirectionStat {
    /// `m1` or `n1`.
    pub name: String,
    /// Seeds with a value.
    pub n: usize,
    /// The mean direction (normalised resultant), its resultant length and
    /// the spread of the seeds' directions about it.
    pub mean: Option<MeanDirection>,
    /// Each seed's direction.
    pub values: Vec<SeedVector>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12 * (1.0 + b.abs())
    }

    #[test]
    fn mean_std_and_stderr_of_a_known_sample() {
        let v = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        assert!(close(mean(&v).unwrap(), 5.0));
        // Σ(x − 5)² = 32, sample variance 32/7.
        assert!(close(std(&v).unwrap(), (32.0f64 / 7.0).sqrt()));
        assert!(close(
            stderr(&v).unwrap(),
            (32.0f64 / 7.0).sqrt() / 8f64.sqrt()
        ));
    }

    #[test]
    fn one_value_has_a_mean_but_no_spread_and_none_has_nothing() {
        assert_eq!(mean(&[3.5]), Some(3.5));
        assert_eq!(std(&[3.5]), None);
        assert_eq!(stderr(&[3.5]), None);
        assert_eq!(mean(&[]), None);
        assert_eq!(std(&[]), None);
        let one = mean_direction(&[[0.0, 2.0, 0.0]]).unwrap();
        assert_eq!(one.direction, [0.0, 1.0, 0.0]);
        assert_eq!((one.spread_deg, one.stderr_deg), (None, None));
        assert_eq!(mean_direction(&[]), None);
        assert_eq!(circular_std_deg(&[10.0]), None);
    }

    #[test]
    fn equal_values_have_zero_spread() {
        assert_eq!(std(&[1.25; 4]), Some(0.0));
        let d = mean_direction(&[[0.6, 0.8, 0.0]; 3]).unwrap();
        assert!(close(d.resultant, 1.0));
        assert!(d.spread_deg.unwrap() < 1e-6);
    }

    #[test]
    fn the_mean_direction_is_the_normalised_resultant() {
        // Two unit vectors 20° either side of x̂: the mean is x̂, each 20°
        // from it, R̄ = cos 20°.
        let a = 20f64.to_radians();
        let v = [[a.cos(), a.sin(), 0.0], [a.cos(), -a.sin(), 0.0]];
        let m = mean_direction(&v).unwrap();
        assert!(close(m.direction[0], 1.0) && m.direction[1].abs() < 1e-15);
        assert!(close(m.resultant, a.cos()));
        assert!((m.spread_deg.unwrap() - 20.0).abs() < 1e-9);
        assert!((m.stderr_deg.unwrap() - 20.0 / 2f64.sqrt()).abs() < 1e-9);
        // Vectors that are not unit count as their directions.
        let scaled = mean_direction(&[[3.0 * a.cos(), 3.0 * a.sin(), 0.0], v[1]]).unwrap();
        assert!((scaled.direction[0] - 1.0).abs() < 1e-12);
        // Opposite vectors have no mean direction.
        assert_eq!(mean_direction(&[[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]), None);
    }

    #[test]
    fn angles_average_on_the_circle() {
        // 170° and −170° average to 180°, not to 0°, and differ by 20°.
        let m = circular_mean_deg(&[170.0, -170.0]).unwrap();
        assert!((wrap_deg(m - 180.0)).abs() < 1e-9, "{m}");
        let s = circular_std_deg(&[170.0, -170.0]).unwrap();
        assert!((s - 200f64.sqrt()).abs() < 1e-9, "{s}");
        // Away from the cut it is the ordinary mean.
        assert!((circular_mean_deg(&[10.0, 20.0, 30.0]).unwrap() - 20.0).abs() < 1e-9);
        assert!((circular_std_deg(&[10.0, 20.0, 30.0]).unwrap() - 10.0).abs() < 1e-9);
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
    }
}
