//! The linearly implicit pair: ROS34PW2, a Rosenbrock-W method of order 3 with an embedded
//! solution of order 2, 4 stages, L-stable and stiffly accurate (J. Rang & L. Angermann, *New
//! Rosenbrock W-methods of order 3 for partial differential algebraic equations of index 1*,
//! BIT Numer. Math. 45 (2005) 761–787, Table "ROS34PW2"; the form of HNW II, §IV.7, (7.4)).
//!
//! A step of size `h` from `(t, y)`, with `W` an approximation of the Jacobian `df/dy`:
//!
//! ```text
//! (I - h γ W) k_i = h f(t + α_i h, y + Σ_{j<i} α_ij k_j) + h W Σ_{j<i} γ_ij k_j,  i = 1..4
//! y_new = y + Σ b_i k_i,    error estimate  Σ (b_i - b̂_i) k_i
//! ```
//!
//! **Why a W-method.** Its order conditions hold for *any* `W` (HNW II, §IV.7, "W-methods"),
//! so `W` may be approximate, stale, or zero in parts: the fast loop supplies only dense
//! diagonal blocks of it (each ball's own translation and rotation, where the stiffness of its
//! contacts lives) and every other component is integrated explicitly by the same stages (its
//! row of `W` is zero); the time derivative `df/dt` of the non-autonomous terms is likewise
//! left out (a zero column of the autonomised system's `W`), so no `γ_i h^2 f_t` term is
//! needed. L-stability (`R(∞) = 0`) damps a mode far faster than the step instead of
//! resolving it: the step is set by the error of what the norm controls, not by the stability
//! of the stiffest mode. The tests check the order (3 with the exact, a zero and a wrong `W`)
//! and the damping of a stiff mode at steps far beyond an explicit method's limit.
//!
//! **A kept `W` must still resemble `df/dy`.** The order holds with any `W`, but the error
//! constant of a stiff component grows with `h |J - W|`: a `W` whose stiff block has turned
//! away from the Jacobian's makes the error of that component, and so the step, as if it were
//! explicit. Kept for 8 steps, the bearing's blocks would turn with the motion: each ball's spin
//! with its orbit (0.27 rad) and the cage's land contact with its whirl (0.7 rad; 0.4 and 1.05
//! rad over the 12 steps `W` is kept now). So
//! the balls' spins are held in their orbits' frames (`state::BallCoordinates`) and the
//! system carries the cage's block along its whirl before every step that keeps `W`
//! (`OdeSystem::carry_jacobian`); at the reference operating point the steps fell from 111 to
//! 73 a revolution, and the answers the cage's speeds set (pocket and land wear) moved back
//! within their spread of the resolved path's (README, "What sets the fast path's step").
//!
//! **The filtered error estimate.** The embedded solution of order 2 is not L-stable: on
//! `y' = λ y` with the exact `W` its stability function tends to `R̂(∞) = -0.478` (computed
//! from the tableau), where the solution's `R(∞) = 0`. So the raw estimate
//! `Σ (b_i - b̂_i) k_i` of a stiff component is about half of whatever the step damped out,
//! and a stiff mode the method damps correctly still sets the step. The estimate is therefore
//! multiplied by `(I - h γ W)^-1` (whose factors the step already holds), as RADAU5 filters its
//! own (Hairer & Wanner, *Solving ODEs II*, 2nd ed., §IV.8, "Error estimation", after
//! Shampine): it leaves a component outside `W` (a zero row) and a non-stiff one
//! (`|h γ λ| << 1`) as it is, and divides a stiff one by `1 - h γ λ`. On the reference
//! bearing it took 9 % off the steps of the fast loop (cage block in `W`, 40 revolutions).

use super::{Integrator, OdeSystem, Trial};

/// How far the `s` of kept factors may lie from a trial's `h γ`, relative: the steps a
/// sample interval is split into differ in their last bits, and the factors of the first
/// serve the second.
const SCALE_REUSE: f64 = 1e-9;

/// ROS34PW2 in the form above (Rang & Angermann 2005): `γ`, `α_ij`, `γ_ij`, `b`, `b̂`.
pub(super) struct RosenbrockTableau {
    pub gamma: f64,
    /// `alpha[i]` is the row of stage `i` (length `i`).
    pub alpha: [&'static [f64]; 4],
    /// `gamma_ij` below the diagonal, row `i` of length `i`.
    pub gamma_below: [&'static [f64]; 4],
    pub b: [f64; 4],
    pub b_hat: [f64; 4],
}

impl RosenbrockTableau {
    /// The stage's node `α_i = Σ_j α_ij`.
    fn node(&self, stage: usize) -> f64 {
        self.alpha[stage].iter().sum()
    }
}

#[rustfmt::skip]
pub(super) const ROS34PW2: RosenbrockTableau = RosenbrockTableau {
    gamma: 4.3586652150845900e-1,
    alpha: [
        &[],
        &[8.7173304301691801e-1],
        &[8.4457060015369423e-1, -1.1299064236484185e-1],
        &[0.0, 0.0, 1.0],
    ],
    gamma_below: [
        &[],
        &[-8.7173304301691801e-1],
        &[-9.0338057013044082e-1, 5.4180672388095326e-2],
        &[2.4212380706095346e-1, -1.2232505839045147, 5.4526025533510214e-1],
    ],
    b: [2.4212380706095346e-1, -1.2232505839045147, 1.5452602553351020, 4.3586652150845900e-1],
    b_hat: [3.7810903145819369e-1, -9.6042292212423178e-2, 5.0e-1, 2.1793326075422950e-1],
};

/// Which components `W` couples: dense diagonal blocks (each ball) and a border (the ring)
/// coupled to every block and to itself. A component in neither has a zero row and column: it
/// is integrated explicitly.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JacobianStructure {
    pub blocks: Vec<Vec<usize>>,
    pub border: Vec<usize>,
}

/// `W` in the bordered block-diagonal ("arrowhead") form of a [`JacobianStructure`], and the
/// factors of `I - h γ W`, allocated once: per block `j` its own `B_j` (rows and columns its
/// components), `C_j` (its rows, the border's columns), `D_j` (the border's rows, its
/// columns), and the border's own `R`; each row-major. The system fills `B`, `C`, `D`, `R`
/// through [`Jacobian::block`], [`Jacobian::block_border`], [`Jacobian::border_block`] and
/// [`Jacobian::border`].
#[derive(Clone, Debug, Default)]
pub struct Jacobian {
    structure: JacobianStructure,
    b: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    d: Vec<Vec<f64>>,
    r: Vec<f64>,
    /// LU factors of each `A_j = I - s B_j` with pivots, `Z_j = A_j^-1 (-s C_j)`, and the
    /// Schur complement `S = I - s R - Σ (-s D_j) Z_j` with its pivots.
    a_lu: Vec<Vec<f64>>,
    a_pivots: Vec<Vec<usize>>,
    z: Vec<Vec<f64>>,
    s_lu: Vec<f64>,
    s_pivots: Vec<usize>,
    scale: f64,
    /// The factors hold `I - scale W` for `W` but the blocks marked in `stale` (and, if
    /// `schur_stale`, the Schur complement); `false` before the first factoring and after one
    /// failed.
    factored: bool,
    /// Block `j` was written since it was factored.
    stale: Vec<bool>,
    /// The border's rows or columns (`R`, some `C_j` or `D_j`) were written since the Schur
    /// complement was formed.
    schur_stale: bool,
    /// Scratch: one block's values, the border's (twice).
    scratch: Vec<f64>,
    border_scratch: Vec<f64>,
    border_sums: Vec<f64>,
    /// `in_structure[i]`: component `i` is in a block or the border.
    in_structure: Vec<bool>,
}

/// Runs `body` with `m` (a block's size) and `r` (the border's) bound to the sizes the bearing
/// uses as constants, so that the compiler unrolls the blocks' loops (a body's 9 stiff
/// components against the ring's border of 6, or 10 with its tilt; the same arithmetic in the
/// same order), and to their values at run time otherwise.
macro_rules! with_sizes {
    ($m:expr, $r:expr, |$mm:ident, $rr:ident| $body:expr) => {
        match ($m, $r) {
            (9, 6) => {
                let ($mm, $rr): (usize, usize) = (9, 6);
                $body
            }
            (9, 10) => {
                let ($mm, $rr): (usize, usize) = (9, 10);
                $body
            }
            (m, r) => {
                let ($mm, $rr): (usize, usize) = (m, r);
                $body
            }
        }
    };
}

impl Jacobian {
    pub fn new(structure: JacobianStructure) -> Self {
        let r = structure.border.len();
        let sizes: Vec<usize> = structure.blocks.iter().map(Vec::len).collect();
        let longest = sizes.iter().copied().max().unwrap_or(0).max(r);
        Self {
            b: sizes.iter().map(|m| vec![0.0; m * m]).collect(),
            c: sizes.iter().map(|m| vec![0.0; m * r]).collect(),
            d: sizes.iter().map(|m| vec![0.0; r * m]).collect(),
            r: vec![0.0; r * r],
            a_lu: sizes.iter().map(|m| vec![0.0; m * m]).collect(),
            a_pivots: sizes.iter().map(|&m| vec![0; m]).collect(),
            z: sizes.iter().map(|m| vec![0.0; m * r]).collect(),
            s_lu: vec![0.0; r * r],
            s_pivots: vec![0; r],
            scale: 0.0,
            factored: false,
            stale: vec![true; sizes.len()],
            schur_stale: true,
            scratch: vec![0.0; longest],
            border_scratch: vec![0.0; r],
            border_sums: vec![0.0; r],
            in_structure: {
                let all = || structure.blocks.iter().flatten().chain(&structure.border);
                let mut v = vec![false; all().max().map_or(0, |m| m + 1)];
                all().for_each(|&i| v[i] = true);
                v
            },
            structure,
        }
    }

    pub fn structure(&self) -> &JacobianStructure {
        &self.structure
    }

    /// Whether component `i` is in a block or the border.
    pub fn holds(&self, i: usize) -> bool {
        self.in_structure.get(i).copied().unwrap_or(false)
    }

    /// `B_j`: block `j`'s rows, its own columns.
    pub fn block(&mut self, j: usize) -> &mut [f64] {
        self.stale[j] = true;
        &mut self.b[j]
    }

    /// `C_j`: block `j`'s rows, the border's columns.
    pub fn block_border(&mut self, j: usize) -> &mut [f64] {
        self.stale[j] = true;
        self.schur_stale = true;
        &mut self.c[j]
    }

    /// `D_j`: the border's rows, block `j`'s columns.
    pub fn border_block(&mut self, j: usize) -> &mut [f64] {
        self.stale[j] = true;
        self.schur_stale = true;
        &mut self.d[j]
    }

    /// `R`: the border's rows and columns.
    pub fn border(&mut self) -> &mut [f64] {
        self.schur_stale = true;
        &mut self.r
    }

    /// The first component whose row holds a value that is not finite.
    pub fn first_non_finite(&self) -> Option<usize> {
        let st = &self.structure;
        let r = st.border.len();
        for (j, comps) in st.blocks.iter().enumerate() {
            let m = comps.len();
            for (row, &comp) in comps.iter().enumerate() {
                let own = &self.b[j][row * m..(row + 1) * m];
                let border = &self.c[j][row * r..(row + 1) * r];
                if own.iter().chain(border).any(|v| !v.is_finite()) {
                    return Some(comp);
                }
            }
        }
        for (row, &comp) in st.border.iter().enumerate() {
            let own = &self.r[row * r..(row + 1) * r];
            if own.iter().any(|v| !v.is_finite())
                || self.d.iter().any(|d| {
                    let m = d.len() / r.max(1);
                    d[row * m..(row + 1) * m].iter().any(|v| !v.is_finite())
                })
            {
                return Some(comp);
            }
        }
        None
    }

    /// Factors `I - s W`, or keeps the factors of `I - s' W` when `s'` is within
    /// [`SCALE_REUSE`] of `s` (the step's factors then hold `I - s (s'/s) W`: a W-method
    /// keeps its order with any `W`, and the trial uses the same `(s'/s) W` throughout,
    /// [`Jacobian::scale`]). Of the blocks, only those written since are factored again, and
    /// the Schur complement is formed again when a block coupled to the border was (a block
    /// turned alone, the cage's carried along its whirl, costs its own factors only). `false`
    /// when a factor is singular (the step is then retried shorter).
    pub(super) fn factor(&mut self, s: f64) -> bool {
        let kept = self.factored && (s - self.scale).abs() <= SCALE_REUSE * s.abs();
        self.factored = if kept {
            self.refactor_stale()
        } else {
            self.factor_anew(s)
        };
        self.factored
    }

    /// The `s` of the factors `I - s W` the last [`Jacobian::factor`] made or kept.
    pub(super) fn scale(&self) -> f64 {
        self.scale
    }

    /// [`Jacobian::refactor_stale_any_width`], compiled wide where the processor allows
    /// ([`crate::wide_vectors`]), as are [`Jacobian::add_product`] and [`Jacobian::solve`].
    fn refactor_stale(&mut self) -> bool {
        let jacobian = self;
        crate::wide_vectors::wide_vectors!(Jacobian::refactor_stale_any_width(
            jacobian: &mut Jacobian,
        ) -> bool)
    }

    /// [`Jacobian::add_product_any_width`], compiled wide where the processor allows.
    fn add_product(&mut self, scale: f64, u: &[f64], out: &mut [f64]) {
        let jacobian = self;
        crate::wide_vectors::wide_vectors!(Jacobian::add_product_any_width(
            jacobian: &mut Jacobian,
            scale: f64,
            u: &[f64],
            out: &mut [f64],
        ) -> ())
    }

    /// [`Jacobian::solve_any_width`], compiled wide where the processor allows.
    fn solve(&mut self, x: &mut [f64]) {
        let jacobian = self;
        crate::wide_vectors::wide_vectors!(Jacobian::solve_any_width(
            jacobian: &mut Jacobian,
            x: &mut [f64],
        ) -> ())
    }

    fn factor_anew(&mut self, s: f64) -> bool {
        self.scale = s;
        self.stale.fill(true);
        self.schur_stale = true;
        self.refactor_stale()
    }

    /// Factors the stale blocks again at `self.scale`, then the Schur complement
    /// `S = I - s R + Σ s D_j Z_j` (blocks in order) if a stale block is coupled to the
    /// border or the border was written.
    #[inline(always)]
    fn refactor_stale_any_width(&mut self) -> bool {
        let s = self.scale;
        let r = self.structure.border.len();
        for (j, comps) in self.structure.blocks.iter().enumerate() {
            if !self.stale[j] {
                continue;
            }
            let coupled = self.c[j].iter().chain(&self.d[j]).any(|&v| v != 0.0);
            self.schur_stale |= coupled;
            let factored = with_sizes!(comps.len(), r, |m, r| factor_block(
                Block {
                    b: &self.b[j],
                    c: &self.c[j],
                    d: &self.d[j],
                    m,
                    r,
                },
                s,
                &mut self.a_lu[j],
                &mut self.a_pivots[j],
                &mut self.z[j],
                &mut self.scratch[..m],
            ));
            if !factored {
                return false;
            }
            self.stale[j] = false;
        }
        if !self.schur_stale || r == 0 {
            return true;
        }
        identity_minus(&mut self.s_lu, &self.r, r, s);
        for (j, comps) in self.structure.blocks.iter().enumerate() {
            let m = comps.len();
            subtract_border_product(
                &mut self.s_lu[..r * r],
                &self.d[j][..r * m],
                &self.z[j][..m * r],
                s,
                &mut self.border_scratch[..r],
                m,
            );
        }
        self.schur_stale = !lu_factor(&mut self.s_lu, r, &mut self.s_pivots);
        !self.schur_stale
    }

    /// `out += scale W u` on the structure's components (others untouched).
    #[inline(always)]
    fn add_product_any_width(&mut self, scale: f64, u: &[f64], out: &mut [f64]) {
        let st = &self.structure;
        let r = st.border.len();
        let u_border = &mut self.border_scratch;
        gather(u_border, u, &st.border);
        // The border's rows: `R u_r`, then each block's `D_j u_j` added in block order.
        let border_rows = &mut self.border_sums;
        for (row, sum) in border_rows.iter_mut().enumerate() {
            *sum = dot(&self.r[row * r..(row + 1) * r], u_border);
        }
        for (j, comps) in st.blocks.iter().enumerate() {
            with_sizes!(comps.len(), r, |m, r| {
                let block = Block {
                    b: &self.b[j],
                    c: &self.c[j],
                    d: &self.d[j],
                    m,
                    r,
                };
                let u_block = &mut self.scratch[..m];
                gather(u_block, u, comps);
                block.add_product(scale, u_block, u_border, comps, out, border_rows);
            });
        }
        for (&i, sum) in st.border.iter().zip(border_rows.iter()) {
            out[i] += scale * sum;
        }
    }

    /// `x = (I - s W)^-1 x` in place on the structure's components (others unchanged, their
    /// rows of `W` being zero), with the factors of [`Jacobian::factor`]: `y_j = A_j^-1 x_j`,
    /// `x_r = S^-1 (x_r + s Σ D_j y_j)`, `x_j = y_j - Z_j x_r`.
    #[inline(always)]
    fn solve_any_width(&mut self, x: &mut [f64]) {
        let st = &self.structure;
        let r = st.border.len();
        let s = self.scale;
        let xr = &mut self.border_scratch;
        gather(xr, x, &st.border);
        for (j, comps) in st.blocks.iter().enumerate() {
            with_sizes!(comps.len(), r, |m, r| {
                let y = &mut self.scratch[..m];
                gather(y, x, comps);
                lu_solve_sized(&self.a_lu[j], m, &self.a_pivots[j], y);
                for (&i, v) in comps.iter().zip(y.iter()) {
                    x[i] = *v;
                }
                let d = &self.d[j][..r * m];
                for (row, v) in xr.iter_mut().enumerate() {
                    *v += s * dot(&d[row * m..(row + 1) * m], y);
                }
            });
        }
        if r == 0 {
            return;
        }
        lu_solve(&self.s_lu, r, &self.s_pivots, xr);
        for (&i, v) in st.border.iter().zip(xr.iter()) {
            x[i] = *v;
        }
        for (j, comps) in st.blocks.iter().enumerate() {
            with_sizes!(comps.len(), r, |m, r| {
                let (z, xr) = (&self.z[j][..m * r], &xr[..r]);
                for (row, &i) in comps.iter().enumerate() {
                    x[i] -= dot(&z[row * r..(row + 1) * r], xr);
                }
            });
        }
    }
}

/// One block's parts of `W`, row-major: `B_j` (`m x m`), `C_j` (`m x r`), `D_j` (`r x m`).
struct Block<'a> {
    b: &'a [f64],
    c: &'a [f64],
    d: &'a [f64],
    m: usize,
    r: usize,
}

impl Block<'_> {
    /// `out_j += scale (B_j u_j + C_j u_r)` and `border_rows += D_j u_j`, `u_j` the block's
    /// components of `u` (gathered), `u_r` the border's.
    #[inline(always)]
    fn add_product(
        &self,
        scale: f64,
        u_block: &[f64],
        u_border: &[f64],
        comps: &[usize],
        out: &mut [f64],
        border_rows: &mut [f64],
    ) {
        let (m, r) = (self.m, self.r);
        let (b, c, d) = (&self.b[..m * m], &self.c[..m * r], &self.d[..r * m]);
        let (u_block, u_border) = (&u_block[..m], &u_border[..r]);
        for (row, &i) in comps.iter().enumerate() {
            let own = dot(&b[row * m..(row + 1) * m], u_block);
            let border = dot(&c[row * r..(row + 1) * r], u_border);
            out[i] += scale * (own + border);
        }
        for (row, sum) in border_rows.iter_mut().enumerate() {
            *sum += dot(&d[row * m..(row + 1) * m], u_block);
        }
    }
}

/// One block's factors: `A_j = I - s B_j` and its LU, and `Z_j = A_j^-1 (-s C_j)` (one border
/// column at a time). `false` when `A_j` is singular.
#[inline(always)]
fn factor_block(
    block: Block<'_>,
    s: f64,
    a: &mut [f64],
    pivots: &mut [usize],
    z: &mut [f64],
    col: &mut [f64],
) -> bool {
    let (m, r) = (block.m, block.r);
    let (a, z, col) = (&mut a[..m * m], &mut z[..m * r], &mut col[..m]);
    identity_minus(a, &block.b[..m * m], m, s);
    if !lu_factor_sized(a, m, pivots) {
        return false;
    }
    let c = &block.c[..m * r];
    for k in 0..r {
        for (row, v) in col.iter_mut().enumerate() {
            *v = -s * c[row * r + k];
        }
        lu_solve_sized(a, m, pivots, col);
        for (row, v) in col.iter().enumerate() {
            z[row * r + k] = *v;
        }
    }
    true
}

/// `Σ_c a_c b_c`, summed in `c` order: every product of `W` and its factors is summed so, the
/// order the results' bits depend on.
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `values[k] = x[components[k]]`.
#[inline(always)]
fn gather(values: &mut [f64], x: &[f64], components: &[usize]) {
    for (v, &i) in values.iter_mut().zip(components) {
        *v = x[i];
    }
}

/// `out = I - s w`, both row-major `m x m`.
#[inline(always)]
fn identity_minus(out: &mut [f64], w: &[f64], m: usize, s: f64) {
    for row in 0..m {
        for col in 0..m {
            out[row * m + col] = if row == col { 1.0 } else { 0.0 } - s * w[row * m + col];
        }
    }
}

/// The Schur complement's update `S += s D_j Z_j` (`S` being `I - s R - Σ (-s D_j) Z_j`), `D_j`
/// `r x m` and `Z_j` `m x r` row-major: row `i`'s entries each summed over `c` in order, as a
/// dot product would, but all `r` of them at once (they share `D_j`'s row), each starting from
/// its first product as a sum starting from `-0` does. A zero row of `D_j` (a border component
/// no contact of the block moves: the ring's position and tilt rows) adds nothing, skipped.
#[inline(always)]
fn subtract_border_product(
    s_lu: &mut [f64],
    d: &[f64],
    z: &[f64],
    s: f64,
    row_sums: &mut [f64],
    m: usize,
) {
    let r = row_sums.len();
    for i in 0..r {
        let d_row = &d[i * m..(i + 1) * m];
        if d_row.iter().all(|&v| v == 0.0) {
            continue;
        }
        for (sum, &z0) in row_sums.iter_mut().zip(&z[..r]) {
            *sum = d_row[0] * z0;
        }
        for c in 1..m {
            let (dc, z_row) = (d_row[c], &z[c * r..(c + 1) * r]);
            for (sum, &zk) in row_sums.iter_mut().zip(z_row) {
                *sum += dc * zk;
            }
        }
        for (entry, sum) in s_lu[i * r..(i + 1) * r].iter_mut().zip(row_sums.iter()) {
            *entry += s * sum;
        }
    }
}

/// In-place LU factorisation with partial pivoting of the row-major `m x m` matrix `a`
/// (Golub & Van Loan, *Matrix Computations*, 4th ed., Algorithm 3.4.1): `P A = L U`, `L`
/// unit lower below the diagonal, `U` on and above; `pivots[k]` the row swapped with `k`.
/// `false` when a pivot is zero or not finite. The sizes the bearing uses (a body's block of
/// 9, the ring's border of 6 or 10) get their own copy with the size known to the compiler,
/// which unrolls its loops (the same arithmetic in the same order).
fn lu_factor(a: &mut [f64], m: usize, pivots: &mut [usize]) -> bool {
    match m {
        9 => lu_factor_sized(a, 9, pivots),
        6 => lu_factor_sized(a, 6, pivots),
        10 => lu_factor_sized(a, 10, pivots),
        _ => lu_factor_sized(a, m, pivots),
    }
}

#[inline(always)]
fn lu_factor_sized(a: &mut [f64], m: usize, pivots: &mut [usize]) -> bool {
    let (a, pivots) = (&mut a[..m * m], &mut pivots[..m]);
    for k in 0..m {
        let p = (k..m)
            .max_by(|&i, &j| a[i * m + k].abs().total_cmp(&a[j * m + k].abs()))
            .unwrap_or(k);
        pivots[k] = p;
        if p != k {
            for c in 0..m {
                a.swap(k * m + c, p * m + c);
            }
        }
        let pivot = a[k * m + k];
        if pivot == 0.0 || !pivot.is_finite() {
            return false;
        }
        for i in k + 1..m {
            let l = a[i * m + k] / pivot;
            a[i * m + k] = l;
            if l != 0.0 {
                for c in k + 1..m {
                    a[i * m + c] -= l * a[k * m + c];
                }
            }
        }
    }
    true
}

/// Solves `A x = b` in place with the factors of [`lu_factor`] (sized as it is).
fn lu_solve(lu: &[f64], m: usize, pivots: &[usize], b: &mut [f64]) {
    match m {
        9 => lu_solve_sized(lu, 9, pivots, b),
        6 => lu_solve_sized(lu, 6, pivots, b),
        10 => lu_solve_sized(lu, 10, pivots, b),
        _ => lu_solve_sized(lu, m, pivots, b),
    }
}

#[inline(always)]
fn lu_solve_sized(lu: &[f64], m: usize, pivots: &[usize], b: &mut [f64]) {
    let (lu, b) = (&lu[..m * m], &mut b[..m]);
    for (k, &p) in pivots[..m].iter().enumerate() {
        b.swap(k, p);
    }
    for i in 1..m {
        let row = &lu[i * m..i * m + i];
        let s: f64 = row.iter().zip(&b[..i]).map(|(l, x)| l * x).sum();
        b[i] -= s;
    }
    for i in (0..m).rev() {
        let row = &lu[i * m..(i + 1) * m];
        let s: f64 = row[i + 1..]
            .iter()
            .zip(&b[i + 1..])
            .map(|(u, x)| u * x)
            .sum();
        b[i] = (b[i] - s) / row[i];
    }
}

impl Integrator {
    /// One ROS34PW2 trial of size `h` from `(t, y)` with `f(t, y)` valid in `k[..n]` and `W`
    /// evaluated at `(t, y)`: the increments into `k[n..5n]`, the new state into `y_new`, the
    /// error estimate divided by `h` into `err_acc` (the norm's convention), and the norm.
    pub(super) fn rosenbrock_trial<S: OdeSystem>(
        &mut self,
        system: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
        t_new: f64,
    ) -> Result<Trial, S::Error> {
        let n = self.dimension;
        let tab = &ROS34PW2;
        if !self.jacobian.factor(h * tab.gamma) {
            let st = self.jacobian.structure();
            let component = st.blocks.first().map_or(0, |c| c[0]);
            return Ok(Trial::NonFinite { component });
        }
        // The factors may be those of `I - h' γ W` for an `h'` a rounding away from `h`
        // ([`Jacobian::factor`]): the stages then use `(h'/h) W` throughout, `h W` below being
        // `h' W`.
        let h_w = self.jacobian.scale() / tab.gamma;
        for stage in 0..4 {
            // The stage's derivative into `k_stage` (slot 0 holds f(t, y)).
            let (f0, increments) = self.k.split_at_mut(n);
            let (done, rest) = increments.split_at_mut(stage * n);
            let k_stage = &mut rest[..n];
            if stage == 0 {
                k_stage.copy_from_slice(f0);
            } else {
                super::combine(&mut self.y_stage, done, n, tab.alpha[stage]);
                for (a, &yv) in self.y_stage.iter_mut().zip(y) {
                    *a += yv;
                }
                let node = tab.node(stage);
                let t_stage = if node == 1.0 { t_new } else { t + node * h };
                self.stats.rhs_evaluations += 1;
                system.derivative(t_stage, &self.y_stage, k_stage)?;
                if let Some(component) = k_stage.iter().position(|v| !v.is_finite()) {
                    return Ok(Trial::NonFinite { component });
                }
            }
            // r = h f + h W Σ γ_ij k_j, then k = (I - h γ W)^-1 r.
            k_stage.iter_mut().for_each(|v| *v *= h);
            if stage > 0 {
                super::combine(&mut self.err_acc, done, n, tab.gamma_below[stage]);
                self.jacobian.add_product(h_w, &self.err_acc, k_stage);
            }
            self.jacobian.solve(k_stage);
        }
        let increments = &self.k[n..5 * n];
        super::combine(&mut self.y_new, increments, n, &tab.b);
        for (a, &yv) in self.y_new.iter_mut().zip(y) {
            *a += yv;
        }
        let e: [f64; 4] = std::array::from_fn(|i| (tab.b[i] - tab.b_hat[i]) / h);
        super::combine(&mut self.err_acc, increments, n, &e);
        // The filtered estimate (I - h γ W)^-1 e: see the module documentation.
        self.jacobian.solve(&mut self.err_acc);
        Ok(self.error_norm(y, h))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order conditions of a W-method (HNW II, §IV.7, "W-methods"): `W` being arbitrary,
    /// each elementary differential's coefficient must match separately, and those of trees
    /// with a `W` node (coefficients `γ*_ij = γ_ij + γ δ_ij`) must vanish, the exact solution
    /// having none. Up to order 3 for `b` (`Σ b = 1`; `Σ b α_i = 1/2`, `Σ b γ*_i = 0`;
    /// `Σ b α_i^2 = 1/3`, `Σ b α_ij α_j = 1/6`, `Σ b α_ij γ*_j = Σ b γ*_ij α_j = Σ b γ*_ij γ*_j
    /// = 0`, with `α_i = Σ_j α_ij`, `γ*_i = Σ_j γ*_ij`) and up to order 2 for `b̂`. Tolerance
    /// 1e-14: the coefficients are published to 17 digits.
    #[test]
    fn ros34pw2_satisfies_the_w_order_conditions() {
        let t = &ROS34PW2;
        let s = 4;
        let alpha = |i: usize, j: usize| if j < i { t.alpha[i][j] } else { 0.0 };
        let gamma = |i: usize, j: usize| match j.cmp(&i) {
            std::cmp::Ordering::Less => t.gamma_below[i][j],
            std::cmp::Ordering::Equal => t.gamma,
            std::cmp::Ordering::Greater => 0.0,
        };
        let a: Vec<f64> = (0..s).map(|i| (0..s).map(|j| alpha(i, j)).sum()).collect();
        let g: Vec<f64> = (0..s).map(|i| (0..s).map(|j| gamma(i, j)).sum()).collect();
        let close =
            |x: f64, y: f64, what: &str| assert!((x - y).abs() < 1e-14, "{what}: {x} against {y}");
        type Coeff<'a> = &'a dyn Fn(usize, usize) -> f64;
        let tall = |w: &[f64; 4], m: Coeff, v: &[f64]| -> f64 {
            (0..s)
                .map(|i| w[i] * (0..s).map(|j| m(i, j) * v[j]).sum::<f64>())
                .sum()
        };
        for (w, label) in [(&t.b, "b"), (&t.b_hat, "b_hat")] {
            let sum = |v: &dyn Fn(usize) -> f64| (0..s).map(|i| w[i] * v(i)).sum::<f64>();
            close(sum(&|_| 1.0), 1.0, &format!("{label}: order 1"));
            close(sum(&|i| a[i]), 0.5, &format!("{label}: order 2, f' f"));
            close(sum(&|i| g[i]), 0.0, &format!("{label}: order 2, W f"));
        }
        let b = &t.b;
        let sum = |v: &dyn Fn(usize) -> f64| (0..s).map(|i| b[i] * v(i)).sum::<f64>();
        close(sum(&|i| a[i] * a[i]), 1.0 / 3.0, "order 3, f''(f, f)");
        close(tall(b, &alpha, &a), 1.0 / 6.0, "order 3, f' f' f");
        close(tall(b, &alpha, &g), 0.0, "order 3, f' W f");
        close(tall(b, &gamma, &a), 0.0, "order 3, W f' f");
        close(tall(b, &gamma, &g), 0.0, "order 3, W W f");
    }

    /// Reference: the stability functions of the tableau on `y' = λ y` with the exact `W`,
    /// evaluated from the stage equations at `z = h λ = -1e8`: the solution's `R(∞) = 0`
    /// (L-stable, Rang & Angermann 2005) to 1e-6, and the embedded solution's
    /// `R̂(∞) = -0.478` to 1e-3, the value the filtered error estimate (module documentation)
    /// is built on.
    #[test]
    fn the_embedded_solution_is_not_l_stable() {
        let t = &ROS34PW2;
        let z = -1e8;
        let mut k = [0.0; 4];
        for i in 0..4 {
            let y_stage = 1.0 + (0..i).map(|j| t.alpha[i][j] * k[j]).sum::<f64>();
            let coupling: f64 = (0..i).map(|j| t.gamma_below[i][j] * k[j]).sum();
            k[i] = (z * y_stage + z * coupling) / (1.0 - t.gamma * z);
        }
        let r = 1.0 + (0..4).map(|i| t.b[i] * k[i]).sum::<f64>();
        let r_hat = 1.0 + (0..4).map(|i| t.b_hat[i] * k[i]).sum::<f64>();
        println!("R(-1e8) = {r:.3e}, R̂(-1e8) = {r_hat:.4}");
        assert!(r.abs() < 1e-6, "R = {r}");
        assert!((r_hat + 0.478).abs() < 1e-3, "R̂ = {r_hat}");
    }

    #[test]
    fn lu_solves_a_pivoting_system() {
        // A needs a row swap at once (zero leading entry); x = (1, 2, 3).
        let mut a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 4.0, -1.0, 2.0];
        let x = [1.0, 2.0, 3.0];
        let mut b: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|c| a[i * 3 + c] * x[c]).sum())
            .collect();
        let mut piv = vec![0; 3];
        assert!(lu_factor(&mut a, 3, &mut piv));
        lu_solve(&a, 3, &piv, &mut b);
        for (u, v) in b.iter().zip(x) {
            assert!((u - v).abs() < 1e-14, "{b:?}");
        }
    }
}

#[cfg(test)]
mod convergence {
    use super::super::{Integrator, Jacobian, JacobianStructure, Method, OdeSystem, Settings};

    /// The Van der Pol oscillator `x' = v, v' = mu (1 - x^2) v - x` (nonlinear, with a
    /// Jacobian block over both components), its `W` the exact Jacobian times `scale` plus
    /// `skew` off the diagonal: `scale = 1, skew = 0` exact, `scale = 0` none (the explicit
    /// method), others wrong.
    struct VanDerPol {
        mu: f64,
        scale: f64,
        skew: f64,
    }
    impl OdeSystem for VanDerPol {
        type Error = String;
        fn dimension(&self) -> usize {
            2
        }
        fn derivative(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
            dy[0] = y[1];
            dy[1] = self.mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
            Ok(())
        }
        fn jacobian_structure(&self) -> JacobianStructure {
            JacobianStructure {
                blocks: vec![vec![0, 1]],
                border: vec![],
            }
        }
        fn jacobian(&mut self, _t: f64, y: &[f64], w: &mut Jacobian) -> Result<(), String> {
            let w = w.block(0);
            let exact = [
                0.0,
                1.0,
                -2.0 * self.mu * y[0] * y[1] - 1.0,
                self.mu * (1.0 - y[0] * y[0]),
            ];
            for (i, (w, e)) in w.iter_mut().zip(exact).enumerate() {
                *w = self.scale * e + if i == 1 || i == 2 { self.skew } else { 0.0 };
            }
            Ok(())
        }
    }

    fn settings() -> Settings {
        Settings {
            method: Method::Ros34pw2,
            relative_tolerance: vec![1e-6; 2],
            absolute_tolerance: vec![1e-6; 2],
            initial_step: 1e-3,
            min_step: 1e-12,
            max_step: 1.0,
            vectors: Vec::new(),
        }
    }

    /// `y` at `t_final` after `n` fixed steps from (2, 0).
    fn solve(sys: &mut VanDerPol, t_final: f64, n: usize) -> [f64; 2] {
        let mut integ = Integrator::new(settings(), 2);
        let (mut t, mut y) = (0.0, vec![2.0, 0.0]);
        for _ in 0..n {
            integ
                .fixed_step(sys, &mut t, &mut y, t_final / n as f64)
                .unwrap();
        }
        [y[0], y[1]]
    }

    /// Reference: the order of a W-method holds for any `W` (HNW II, §IV.7). Van der Pol
    /// with mu = 1 to t = 2, against a solution with 8 times the finest step's count: with the
    /// exact Jacobian, none (`W = 0`) and a wrong one (J plus 5 off the diagonal), the observed order
    /// `log2(e(h)/e(h/2))` over h = 2/40 .. 2/320 lies in [2.8, 3.4] (expected 3).
    #[test]
    fn ros34pw2_is_of_order_three_with_any_w() {
        for (scale, skew) in [(1.0, 0.0), (0.0, 0.0), (1.0, 5.0)] {
            let mut sys = VanDerPol {
                mu: 1.0,
                scale,
                skew,
            };
            let reference = solve(&mut sys, 2.0, 2560);
            let errors: Vec<f64> = [40, 80, 160, 320]
                .iter()
                .map(|&n| {
                    let y = solve(&mut sys, 2.0, n);
                    ((y[0] - reference[0]).powi(2) + (y[1] - reference[1]).powi(2)).sqrt()
                })
                .collect();
            let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
            println!(
                "W = {scale} J + {skew} (off-diagonal): errors {errors:?}, orders {orders:.3?}"
            );
            for p in &orders {
                assert!(
                    (2.8..=3.4).contains(p),
                    "W = {scale} J + {skew}: observed order {p} ({errors:?})"
                );
            }
        }
    }

    /// `y' = lambda (y - cos t) - sin t`, `y = cos t` once the transient `exp(lambda t)` has
    /// gone (Prothero-Robinson), with `lambda = -1e6` and the exact Jacobian. Reference: an
    /// L-stable method (`R(inf) = 0`, Rang & Angermann 2005) damps the stiff mode at any step:
    /// from `y(0) = 2` (a transient of amplitude 1) the adaptive run to t = 10 at rtol = atol
    /// = 1e-6 takes fewer than 2000 steps, the step set by the accuracy of cos t (an explicit
    /// method's stability needs `h < 3.3e-6`, over 3e6 steps), and ends within 1e-5 of cos 10.
    #[test]
    fn ros34pw2_damps_a_stiff_mode_at_long_steps() {
        struct Prothero;
        impl OdeSystem for Prothero {
            type Error = String;
            fn dimension(&self) -> usize {
                1
            }
            fn derivative(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
                dy[0] = -1e6 * (y[0] - t.cos()) - t.sin();
                Ok(())
            }
            fn jacobian_structure(&self) -> JacobianStructure {
                JacobianStructure {
                    blocks: vec![],
                    border: vec![0],
                }
            }
            fn jacobian(&mut self, _t: f64, _y: &[f64], w: &mut Jacobian) -> Result<(), String> {
                w.border()[0] = -1e6;
                Ok(())
            }
        }
        let mut integ = Integrator::new(
            Settings {
                relative_tolerance: vec![1e-6],
                absolute_tolerance: vec![1e-6],
                ..settings()
            },
            1,
        );
        let (mut t, mut y) = (0.0, vec![2.0]);
        while t < 10.0 {
            integ.step(&mut Prothero, &mut t, &mut y, 10.0).unwrap();
            assert!(integ.stats().steps < 2000, "too many steps at t = {t}");
        }
        let s = integ.stats();
        println!(
            "{} steps, {} rejected, y(10) - cos 10 = {:.3e}",
            s.steps,
            s.rejected_steps,
            y[0] - 10f64.cos()
        );
        assert!((y[0] - 10f64.cos()).abs() < 1e-5, "y(10) = {}", y[0]);
    }
}

#[cfg(test)]
mod arrowhead {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// Values in [-1, 1): the tests' fixed stream ([`crate::statistics::uniform_values`]).
    fn uniform_values(seed: u64) -> impl FnMut() -> f64 {
        let mut values = crate::statistics::uniform_values(seed);
        move || values() * 2.0 - 1.0
    }

    /// Reference: dense Gaussian elimination (nalgebra's LU). `(I - s W) x = b` solved through
    /// the blocks' factors and the Schur complement equals the dense solution, and `W u` the
    /// dense product, to 1e-12 relative; two blocks of 3 and 2 components and a border of 2,
    /// spread over 9 components (two outside the structure), W's entries pseudo-random. The
    /// factors, kept for the same `W` and `s`, are made anew when either changes.
    #[test]
    fn bordered_solve_and_product_equal_the_dense_ones() {
        // Sizes run through the general kernels.
        bordered_against_dense(
            JacobianStructure {
                blocks: vec![vec![0, 2, 3], vec![5, 6]],
                border: vec![7, 1],
            },
            &[],
        );
        // The bearing's sizes (the kernels with constant sizes), with border rows no block
        // touches as the ring's position rows (the Schur update skips them).
        let blocks = (0..3).map(|j| (j * 9..j * 9 + 9).collect()).collect();
        let border = (27..33).collect();
        bordered_against_dense(JacobianStructure { blocks, border }, &[0, 2, 4]);
    }

    /// What `factor` keeps: after one block is written, only it is factored again (an
    /// uncoupled block: the Schur complement kept; a coupled one: formed again), the same bits
    /// as factors made from scratch; a scale within `SCALE_REUSE` keeps the factors (and
    /// `scale()` says which), one beyond it makes them anew. Exact equality: the same
    /// arithmetic in the same order.
    #[test]
    fn factors_are_made_again_only_where_w_or_the_scale_changed() {
        // Blocks 0 and 1 coupled to the border, block 2 not (as the cage's).
        let structure = JacobianStructure {
            blocks: vec![(0..9).collect(), (9..18).collect(), (18..27).collect()],
            border: (27..33).collect(),
        };
        let mut next = uniform_values(99_u64);
        let fill = |w: &mut Jacobian, values: &mut dyn FnMut() -> f64| {
            for j in 0..3 {
                w.block(j).iter_mut().for_each(|v| *v = values());
                if j < 2 {
                    w.block_border(j).iter_mut().for_each(|v| *v = values());
                    w.border_block(j).iter_mut().for_each(|v| *v = values());
                }
            }
            w.border().iter_mut().for_each(|v| *v = values());
        };
        let values: Vec<f64> = (0..2000).map(|_| next()).collect();
        let filled = || {
            let mut w = Jacobian::new(structure.clone());
            let mut it = values.iter().copied();
            fill(&mut w, &mut || it.next().unwrap());
            w
        };
        let b: Vec<f64> = (0..33).map(|i| (i as f64 * 0.37).sin()).collect();
        let solved = |w: &mut Jacobian| {
            let mut x = b.clone();
            w.solve(&mut x);
            x
        };
        let s = 0.3;
        for j in [2, 0] {
            let mut kept = filled();
            assert!(kept.factor(s));
            kept.block(j)[4] += 0.5;
            assert!(kept.factor(s));
            let mut fresh = filled();
            fresh.block(j)[4] += 0.5;
            assert!(fresh.factor_anew(s));
            assert_eq!(solved(&mut kept), solved(&mut fresh), "block {j} written");
        }
        let mut w = filled();
        assert!(w.factor(s));
        let before = solved(&mut w);
        assert!(w.factor(s * (1.0 + 0.5 * SCALE_REUSE)));
        assert_eq!(w.scale(), s);
        assert_eq!(solved(&mut w), before);
        assert!(w.factor(s * 1.01));
        assert_eq!(w.scale(), s * 1.01);
        assert_ne!(solved(&mut w), before);
    }

    /// The factors, `solve` and `add_product` compiled for AVX2 (where this processor has it)
    /// and for the baseline give the same bits (`crate::wide_vectors`): the bearing's sizes,
    /// twelve coupled blocks of 9, an uncoupled one (as the cage's) and a border of 6, `W`
    /// filled at random, factored at two scales, then at a scale within `SCALE_REUSE` after
    /// one block was written (the kept factors, that block's made again).
    #[test]
    fn wide_and_baseline_factors_and_solves_are_the_same_bits() {
        let structure = JacobianStructure {
            blocks: (0..13).map(|j| (j * 9..j * 9 + 9).collect()).collect(),
            border: (117..123).collect(),
        };
        let run = || {
            let mut next = uniform_values(2024_u64);
            let mut w = Jacobian::new(structure.clone());
            for j in 0..13 {
                w.block(j).iter_mut().for_each(|v| *v = 3.0 * next());
                if j < 12 {
                    w.block_border(j).iter_mut().for_each(|v| *v = next());
                    w.border_block(j).iter_mut().for_each(|v| *v = next());
                }
            }
            w.border().iter_mut().for_each(|v| *v = 2.0 * next());
            let b: Vec<f64> = (0..123).map(|_| next()).collect();
            let mut results = Vec::new();
            for s in [0.05, 0.3] {
                assert!(w.factor(s));
                let mut x = b.clone();
                w.solve(&mut x);
                let mut product = b.clone();
                w.add_product(s, &x, &mut product);
                results.extend(x.iter().chain(&product).map(|v| v.to_bits()));
            }
            w.block(3)[10] += 0.25;
            assert!(w.factor(0.3 * (1.0 + 0.5 * SCALE_REUSE)));
            let mut x = b.clone();
            w.solve(&mut x);
            results.extend(x.iter().map(|v| v.to_bits()));
            results
        };
        let (wide, baseline) = crate::wide_vectors::wide_and_baseline(run);
        assert_eq!(wide, baseline);
    }

    /// `solve` and `add_product` against nalgebra's dense LU and product of the same `W`,
    /// filled at random but for the border rows `zero_border_rows` of every `D_j` (within
    /// 1e-12 of the largest component).
    fn bordered_against_dense(structure: JacobianStructure, zero_border_rows: &[usize]) {
        let mut w = Jacobian::new(structure.clone());
        let mut next = uniform_values(12345_u64);
        let n = structure
            .blocks
            .iter()
            .flatten()
            .chain(&structure.border)
            .max()
            .unwrap()
            + 1;
        let mut dense = DMatrix::<f64>::zeros(n, n);
        let rb = structure.border.len();
        for (j, comps) in structure.blocks.iter().enumerate() {
            let m = comps.len();
            for r in 0..m {
                for c in 0..m {
                    let v = 3.0 * next();
                    w.block(j)[r * m + c] = v;
                    dense[(comps[r], comps[c])] = v;
                }
                for k in 0..rb {
                    let (v, mut u) = (next(), next());
                    if zero_border_rows.contains(&k) {
                        u = 0.0;
                    }
                    w.block_border(j)[r * rb + k] = v;
                    dense[(comps[r], structure.border[k])] = v;
                    w.border_block(j)[k * m + r] = u;
                    dense[(structure.border[k], comps[r])] = u;
                }
            }
        }
        for a in 0..rb {
            for b in 0..rb {
                let v = 2.0 * next();
                w.border()[a * rb + b] = v;
                dense[(structure.border[a], structure.border[b])] = v;
            }
        }
        let s = 0.7;
        let b: Vec<f64> = (0..n).map(|_| next()).collect();
        let x = factored_solve_against_dense(&mut w, &dense, &b, s, "solve");
        let mut product = vec![0.0; n];
        w.add_product(1.0, &b, &mut product);
        let dense_product = &dense * DVector::from_vec(b.clone());
        for i in 0..n {
            assert!(
                (product[i] - dense_product[i]).abs() < 1e-12 * dense_product.amax(),
                "product, component {i}"
            );
        }
        // The factors are kept for the same `W` and `s` (the same solve, bit for bit), made
        // anew for another `s` and after `W` is written (each against the dense solve).
        assert!(w.factor(s));
        let mut again = b.clone();
        w.solve(&mut again);
        assert_eq!(again, x);
        let comp = structure.blocks[0][0];
        w.block(0)[0] += 1.0;
        dense[(comp, comp)] += 1.0;
        for s in [s, 0.3] {
            factored_solve_against_dense(&mut w, &dense, &b, s, "solve after a change");
        }
    }

    /// `(I - s W) x = b` through `w`'s factors (made by `factor(s)`) against nalgebra's dense
    /// LU of the same `W`, within 1e-12 of the largest component; returns `x`.
    fn factored_solve_against_dense(
        w: &mut Jacobian,
        dense: &DMatrix<f64>,
        b: &[f64],
        s: f64,
        what: &str,
    ) -> Vec<f64> {
        let n = b.len();
        let expected = (DMatrix::identity(n, n) - s * dense)
            .lu()
            .solve(&DVector::from_column_slice(b))
            .unwrap();
        assert!(w.factor(s));
        let mut x = b.to_vec();
        w.solve(&mut x);
        for i in 0..n {
            assert!(
                (x[i] - expected[i]).abs() < 1e-12 * expected.amax(),
                "{what}, s = {s}, component {i}"
            );
        }
        x
    }
}
