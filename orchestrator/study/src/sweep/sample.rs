//! The values of run `index`: its grid point and its Monte Carlo sample.
//!
//! Run `index` is grid point `index / samples` and sample `index % samples`. The grid point is
//! read in mixed radix over the axes in name order, the first axis varying slowest. Sample `s`
//! draws from its own ChaCha8 stream: the generator seeded with the spec's `seed`
//! (`seed_from_u64`) and set to stream `s` (`set_stream`), then one draw per variable in name
//! order. So the values of a run depend only on the spec and the index, never on which worker
//! runs it or when, and every grid point sees the same samples (common random numbers: the
//! differences between grid points are not blurred by different draws).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, StandardUniform};

use super::spec::{Law, SweepSpec};

/// The varied values of run `index`, in the order of [`SweepSpec::varied`]; `nominal[j]` is the
/// nominal value of the j-th Monte Carlo variable (for relative laws).
pub fn run_values(spec: &SweepSpec, nominal: &[f64], index: usize) -> Vec<f64> {
    let samples = spec.samples();
    let mut point = index / samples;
    let sample = index % samples;
    let mut values = vec![0.0; spec.grid.len()];
    for (slot, axis) in values.iter_mut().zip(&spec.grid).rev() {
        let n = axis.values.len();
        *slot = axis.values[point % n];
        point /= n;
    }
    if let Some(mc) = &spec.monte_carlo {
        let mut rng = ChaCha8Rng::seed_from_u64(mc.seed);
        rng.set_stream(sample as u64);
        for (variable, &nominal) in mc.variables.iter().zip(nominal) {
            let x = match variable.law {
                Law::Uniform { low, high } => {
                    let u: f64 = StandardUniform.sample(&mut rng);
                    low + (high - low) * u
                }
                Law::Normal { mean, std_dev } => match Normal::new(mean, std_dev) {
                    Ok(normal) => normal.sample(&mut rng),
                    // Refused by the spec's validation (negative or non-finite deviation).
                    Err(_) => f64::NAN,
                },
            };
            values.push(if variable.relative {
                nominal * (1.0 + x)
            } else {
                x
            });
        }
    }
    values
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn spec() -> SweepSpec {
        SweepSpec::parse(
            r#"
scenario = "step"
[grid]
"a.x" = [1.0, 2.0]
"b.y" = [10.0, 20.0, 30.0]
[monte_carlo]
samples = 4
seed = 11
[monte_carlo.vary."c.u"]
distribution = "uniform"
low = -0.5
high = 0.5
relative = true
[monte_carlo.vary."c.v"]
distribution = "normal"
mean = 3.0
std_dev = 0.0
"#,
            Path::new("t.toml"),
        )
        .unwrap()
    }

    #[test]
    fn the_grid_is_row_major_and_samples_are_shared_by_grid_points() {
        let spec = spec();
        assert_eq!(spec.runs(), 24);
        let nominal = [2.0, 0.0];
        // Run 4*4 + 1 = 17: grid point 4 = (a.x index 1, b.y index 1), sample 1.
        let v = run_values(&spec, &nominal, 17);
        assert_eq!(&v[..2], &[2.0, 20.0]);
        assert!((1.0..=3.0).contains(&v[2]), "{v:?}");
        assert_eq!(v[3], 3.0);
        // The same sample at another grid point draws the same numbers.
        assert_eq!(run_values(&spec, &nominal, 1)[2..], v[2..]);
        // Different samples draw different numbers.
        assert_ne!(run_values(&spec, &nominal, 2)[2], v[2]);
        // Deterministic.
        assert_eq!(run_values(&spec, &nominal, 17), v);
    }
}
