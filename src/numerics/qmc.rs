//! Scrambled Sobol points for the samplers that must not depend on threads, shards or the
//! order of runs: point `i` of the Owen-scrambled Sobol sequence of `sobol_burley`
//! (Burley 2020), scrambled by a seed hashed from a master seed and a key. The first `2^m`
//! points stratify every dimension (one point in each interval `[j 2^-m, (j+1) 2^-m)`), and a
//! coordinate `k 2^-23` is taken at the middle of its cell, `(k + ½) 2^-23`, so that it lies
//! in the open interval (0, 1) and an inverse CDF never sees 0 or 1.

use sha2::{Digest, Sha256};

/// The scramble seed of the stream `key` under `master`.
pub fn stream_seed(master: u64, key: &str) -> u32 {
    let digest = Sha256::digest(format!("bmac-robust/1\n{master}\n{key}").as_bytes());
    u32::from_le_bytes([digest[0], digest[1], digest[2], digest[3]])
}

/// Coordinate `d` of point `i` of the stream with seed `seed`, in (0, 1).
pub fn unit(seed: u32, i: u32, d: u32) -> f64 {
    f64::from(sobol_burley::sample(i, d, seed)) + 0.5 / f64::from(1u32 << 23)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stream_is_open_and_stratified() {
        let seed = stream_seed(0, "0123456789abcdef");
        assert_ne!(seed, stream_seed(1, "0123456789abcdef"));
        for d in 0..3 {
            let mut cells = vec![0; 64];
            for i in 0..64 {
                let u = unit(seed, i, d);
                assert!(u > 0.0 && u < 1.0);
                cells[(u * 64.0) as usize] += 1;
            }
            assert!(cells.iter().all(|&c| c == 1), "dimension {d}: {cells:?}");
        }
    }
}
