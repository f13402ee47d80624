//! Replicates of the measurement: its iGPS noise added once more, to see how far the model
//! input moves with the noise.

use crate::numeric::noise_level;
use crate::recording::Recording;

/// The recording with white noise of each 3D position track's own level (iGPS and motion
/// capture, per axis, estimated from the data) added once more, seeded: a replicate of the measurement for seeing how far the
/// model input, and what is fitted with it, moves with the noise (see
/// [`crate::fit::widen_to_input_spread`]).
pub fn noise_again(rec: &Recording, seed: u64) -> Recording {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    let mut out = rec.clone();
    for track in out.igps.values_mut().chain(out.mocap.values_mut()) {
        for axis in 0..3 {
            let sigma = noise_level(&track.t, |i| track.v[i][axis]);
            let Ok(noise) = Normal::new(0.0, sigma) else {
                continue;
            };
            for p in &mut track.v {
                p[axis] += noise.sample(&mut rng);
            }
        }
    }
    out
}
