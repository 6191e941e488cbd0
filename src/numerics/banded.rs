//! Banded LU factorisation with partial pivoting (the LAPACK `gbtrf`/`gbtrs` scheme), O(n)
//! for fixed bandwidths. nalgebra has dense and sparse solvers but no banded one, and a
//! general sparse LU would be slower for a band of a few diagonals.

#![allow(clippy::needless_range_loop)] // index loops follow the band algorithm's subscripts

/// A square band matrix with `lower` sub-diagonals and `upper` super-diagonals, stored by rows
/// with room for the fill-in of partial pivoting.
#[derive(Debug, Clone, PartialEq)]
pub struct BandMatrix {
    n: usize,
    lower: usize,
    upper: usize,
    /// Row-major band: row `i` holds columns `i − lower ..= i + lower + upper`.
    data: Vec<f64>,
}

/// Facts about a factorisation that a solver uses to judge its result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FactorInfo {
    /// Smallest `|pivot|`.
    pub min_pivot: f64,
    /// Largest `|pivot|`.
    pub max_pivot: f64,
    /// Sign of the determinant (+1 or −1; 0 if singular).
    pub det_sign: i8,
}

/// A matrix that cannot be factorised: a zero or non-finite pivot at this row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Singular {
    /// The row.
    pub row: usize,
}

impl BandMatrix {
    /// A zero `n × n` matrix of the given bandwidths.
    pub fn zeros(n: usize, lower: usize, upper: usize) -> Self {
        BandMatrix { n, lower, upper, data: vec![0.0; n * Self::width_of(lower, upper)] }
    }

    fn width_of(lower: usize, upper: usize) -> usize {
        2 * lower + upper + 1
    }

    fn width(&self) -> usize {
        Self::width_of(self.lower, self.upper)
    }

    /// Order of the matrix.
    pub fn size(&self) -> usize {
        self.n
    }

    fn index(&self, i: usize, j: usize) -> usize {
        debug_assert!(j + self.lower >= i && j <= i + self.lower + self.upper, "({i}, {j}) outside the band");
        i * self.width() + (j + self.lower - i)
    }

    /// Set entry `(i, j)`, which must lie within the band.
    pub fn set(&mut self, i: usize, j: usize, value: f64) {
        let k = self.index(i, j);
        self.data[k] = value;
    }

    /// Add to entry `(i, j)`.
    pub fn add(&mut self, i: usize, j: usize, value: f64) {
        let k = self.index(i, j);
        self.data[k] += value;
    }

    /// Entry `(i, j)` (zero outside the stored band).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        if j + self.lower < i || j > i + self.lower + self.upper {
            0.0
        } else {
            self.data[self.index(i, j)]
        }
    }

    /// `y = A x` (for tests and residual checks; uses the unfactorised matrix).
    pub fn mul_vec(&self, x: &[f64]) -> Vec<f64> {
        (0..self.n)
            .map(|i| {
                let lo = i.saturating_sub(self.lower);
                let hi = (i + self.upper).min(self.n - 1);
                (lo..=hi).map(|j| self.get(i, j) * x[j]).sum()
            })
            .collect()
    }

    /// Factorise in place, `P A = L U`, returning the row permutation and pivot facts.
    pub fn factor(mut self) -> Result<BandLu, Singular> {
        let n = self.n;
        let (kl, w) = (self.lower, self.width());
        let mut perm = vec![0usize; n];
        let mut info = FactorInfo { min_pivot: f64::INFINITY, max_pivot: 0.0, det_sign: 1 };
        for k in 0..n {
            // Pivot: largest |a(i, k)| for i in k..=k+kl.
            let last = (k + kl).min(n - 1);
            let mut p = k;
            let mut best = self.data[k * w + kl].abs();
            for i in k + 1..=last {
                // Entry (i, k), inside the band since i − k ≤ kl.
                let v = self.data[i * w + kl + k - i].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return Err(Singular { row: k });
            }
            perm[k] = p;
            let col_end = (k + kl + self.upper).min(n - 1);
            if p != k {
                info.det_sign = -info.det_sign;
                for j in k..=col_end {
                    let (a, b) = (self.index(k, j), self.index(p, j));
                    self.data.swap(a, b);
                }
            }
            let pivot = self.data[self.index(k, k)];
            info.min_pivot = info.min_pivot.min(pivot.abs());
            info.max_pivot = info.max_pivot.max(pivot.abs());
            if pivot < 0.0 {
                info.det_sign = -info.det_sign;
            }
            let inverse = 1.0 / pivot;
            for i in k + 1..=last {
                let ik = self.index(i, k);
                // Most entries under the pivot of the beam's band are structural zeros: skip
                // their division (0 / pivot is 0) and their row update.
                if self.data[ik] != 0.0 {
                    let factor = self.data[ik] * inverse;
                    self.data[ik] = factor;
                    // Row k's columns k+1..=col_end lie before row i's in the storage: split
                    // there, so the update is one loop over two slices (no index checks).
                    let (head, tail) = self.data.split_at_mut(i * w);
                    let src = &head[k * w + kl + 1..=k * w + kl + col_end - k];
                    let dst = &mut tail[kl + k + 1 - i..=kl + col_end - i];
                    for (d, s) in dst.iter_mut().zip(src) {
                        *d -= factor * s;
                    }
                }
            }
        }
        Ok(BandLu { matrix: self, perm, info })
    }
}

/// A factorised band matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct BandLu {
    matrix: BandMatrix,
    perm: Vec<usize>,
    /// Pivot facts.
    pub info: FactorInfo,
}

impl BandLu {
    /// Solve `A x = b` in place.
    pub fn solve(&self, b: &mut [f64]) {
        let a = &self.matrix;
        let n = a.n;
        let (kl, w) = (a.lower, a.width());
        for k in 0..n {
            b.swap(k, self.perm[k]);
            let last = (k + kl).min(n - 1);
            for i in k + 1..=last {
                b[i] -= a.data[i * w + kl + k - i] * b[k];
            }
        }
        for k in (0..n).rev() {
            let col_end = (k + kl + a.upper).min(n - 1);
            let row = &a.data[k * w + kl..k * w + kl + col_end - k + 1];
            let mut s = b[k];
            for (r, x) in row[1..].iter().zip(&b[k + 1..=col_end]) {
                s -= r * x;
            }
            b[k] = s / row[0];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_banded_system_needing_pivots() {
        // A random-looking band with a zero on the diagonal, so pivoting is required.
        let n = 40;
        let mut m = BandMatrix::zeros(n, 2, 3);
        for i in 0..n {
            for j in i.saturating_sub(2)..=(i + 3).min(n - 1) {
                let h = ((i as f64) * 12.9898 + (j as f64) * 78.233).sin() * 43758.5453;
                let v = 2.0 * (h - h.floor()) - 1.0;
                m.set(i, j, if i == j && i % 5 == 0 { 0.0 } else { v });
            }
        }
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let b = m.mul_vec(&x);
        let lu = m.factor().unwrap();
        let mut y = b.clone();
        lu.solve(&mut y);
        for (a, e) in y.iter().zip(&x) {
            assert!((a - e).abs() < 1e-10, "{a} vs {e}");
        }
    }

    #[test]
    fn determinant_sign_of_a_diagonal() {
        let mut m = BandMatrix::zeros(3, 1, 1);
        m.set(0, 0, 2.0);
        m.set(1, 1, -3.0);
        m.set(2, 2, 4.0);
        assert_eq!(m.factor().unwrap().info.det_sign, -1);
    }
}
