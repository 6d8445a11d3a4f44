//! A sparse quadratic program, minimise 1/2 x^T P x + q^T x subject to
//! equalities A_eq x = b_eq and inequalities A_le x <= b_le, solved by
//! Clarabel.
//!
//! Why Clarabel (the choice is Clarabel or OSQP): it is pure Rust
//! (OSQP's crate builds its C library), it is an interior-point method,
//! so its answer is accurate to its tolerances whatever the problem's
//! scaling (OSQP's ADMM converges to about 1e-3 relative unless polished,
//! and slowly on the ill-conditioned curvature objective), and the core
//! already uses it for the ISO 3888 driver line.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT, ZeroConeT,
};

/// Sparse rows (row, column, value) with their right-hand sides.
#[derive(Clone, Debug, Default)]
pub struct Rows {
    entries: Vec<(usize, usize, f64)>,
    rhs: Vec<f64>,
}

impl Rows {
    /// Adds the row sum_k a_k x_col_k (relation) `rhs`.
    pub fn push(&mut self, terms: &[(usize, f64)], rhs: f64) {
        let row = self.rhs.len();
        self.entries.extend(terms.iter().filter(|(_, v)| *v != 0.0).map(|&(c, v)| (row, c, v)));
        self.rhs.push(rhs);
    }

    /// Rows so far.
    pub fn len(&self) -> usize {
        self.rhs.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.rhs.is_empty()
    }
}

/// The program.
#[derive(Clone, Debug, Default)]
pub struct Program {
    /// Variables.
    pub vars: usize,
    /// P's upper triangle (row <= column; a lower entry is moved up), as
    /// (row, column, value) entries that add up.
    pub p: Vec<(usize, usize, f64)>,
    /// q.
    pub q: Vec<f64>,
    /// A_eq x = b_eq.
    pub eq: Rows,
    /// A_le x <= b_le.
    pub le: Rows,
}

/// The solver's status when it did not solve the program.
#[derive(Clone, Debug, PartialEq)]
pub struct Unsolved(pub String);

impl Program {
    /// A program in `vars` variables with nothing in it.
    pub fn new(vars: usize) -> Program {
        Program { vars, q: vec![0.0; vars], ..Program::default() }
    }

    /// Adds w (sum_k a_k x_k)^2 to the objective 1/2 x^T P x (so P gains
    /// 2 w a a^T).
    pub fn add_square(&mut self, terms: &[(usize, f64)], w: f64) {
        for &(i, a) in terms {
            for &(j, b) in terms {
                if i <= j {
                    self.p.push((i, j, 2.0 * w * a * b));
                }
            }
        }
    }

    /// Adds w (sum_k a_k x_k + c)^2 to the objective (constant aside: P
    /// gains 2 w a a^T, q gains 2 w c a).
    pub fn add_affine_square(&mut self, terms: &[(usize, f64)], c: f64, w: f64) {
        self.add_square(terms, w);
        for &(i, a) in terms {
            self.q[i] += 2.0 * w * c * a;
        }
    }

    /// Solves; the solution x, or the solver's status.
    pub fn solve(&self) -> Result<Vec<f64>, Unsolved> {
        let mut upper = std::collections::BTreeMap::<(usize, usize), f64>::new();
        for &(i, j, v) in &self.p {
            *upper.entry((i.min(j), i.max(j))).or_default() += v;
        }
        let (keys, vals): (Vec<(usize, usize)>, Vec<f64>) = upper.into_iter().unzip();
        let (pr, pc): (Vec<usize>, Vec<usize>) = keys.into_iter().unzip();
        let p = CscMatrix::new_from_triplets(self.vars, self.vars, pr, pc, vals);
        let m_eq = self.eq.len();
        let mut entries = self.eq.entries.clone();
        entries.extend(self.le.entries.iter().map(|&(r, c, v)| (r + m_eq, c, v)));
        let mut b = self.eq.rhs.clone();
        b.extend(&self.le.rhs);
        let (rows, cols, vals) = entries.into_iter().fold((vec![], vec![], vec![]), |mut acc, (r, c, v)| {
            acc.0.push(r);
            acc.1.push(c);
            acc.2.push(v);
            acc
        });
        let a = CscMatrix::new_from_triplets(b.len(), self.vars, rows, cols, vals);
        let cones: [SupportedConeT<f64>; 2] = [ZeroConeT(m_eq), NonnegativeConeT(self.le.len())];
        let settings = DefaultSettingsBuilder::default().verbose(false).max_iter(200).build().expect("valid settings");
        let mut solver = DefaultSolver::new(&p, &self.q, &a, &b, &cones, settings)
            .map_err(|e| Unsolved(format!("the program could not be set up: {e:?}")))?;
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver.solution.x.clone()),
            status => Err(Unsolved(format!("{status:?}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_program_has_its_hand_solution() {
        // min (x - 1)^2 + (y - 2)^2 s.t. x + y = 2, x <= 0.2: x = 0.2, y = 1.8.
        let mut pb = Program::new(2);
        pb.add_square(&[(0, 1.0)], 1.0);
        pb.add_square(&[(1, 1.0)], 1.0);
        pb.q = vec![-2.0, -4.0];
        pb.eq.push(&[(0, 1.0), (1, 1.0)], 2.0);
        pb.le.push(&[(0, 1.0)], 0.2);
        let x = pb.solve().unwrap();
        assert!((x[0] - 0.2).abs() < 1e-7 && (x[1] - 1.8).abs() < 1e-7, "{x:?}");
        // A coupled square: min (x - y)^2 + x^2 s.t. y = 1: x = 1/2.
        let mut pb = Program::new(2);
        pb.add_square(&[(0, 1.0), (1, -1.0)], 1.0);
        pb.add_square(&[(0, 1.0)], 1.0);
        pb.eq.push(&[(1, 1.0)], 1.0);
        assert!((pb.solve().unwrap()[0] - 0.5).abs() < 1e-7);
    }

    #[test]
    fn an_infeasible_program_says_so() {
        let mut pb = Program::new(1);
        pb.add_square(&[(0, 1.0)], 1.0);
        pb.le.push(&[(0, 1.0)], -1.0);
        pb.le.push(&[(0, -1.0)], -1.0);
        assert!(pb.solve().is_err());
    }
}
