//! Reverse mode: a thread-local tape of elementary operations.
//!
//! A [`TapeVar`] is a value and the index of the tape node that computed it, or no index for a
//! constant. Operations on constants only produce constants and record nothing; adding or
//! subtracting a constant records nothing either (partial 1: the result keeps the index of its
//! active operand); every other operation records one node with at most two parents and the
//! local partials ([`crate::partials`]), except that a power of two active operands records its
//! base in a node before it and leaves the exponent's partial (a logarithm) to the sweep.
//! `select` records nothing: it hands on the chosen operand, index and all, so the adjoint flows
//! only into the branch taken. `trunc`/`round` return constants (zero derivative). The value of
//! every `TapeVar` is computed by exactly the `f64` operations of the `f64` model (bitwise the
//! `f64` run). Two values are
//! [`Real::identical`] when they are the same node or two nodes with the same parents and
//! partials, so the model's `PowCache` reuses a power as in the `f64` run.
//!
//! Use: [`Tape::start`] a recording (clears the thread's tape), create inputs with
//! [`TapeVar::input`], run the model, then [`Tape::gradient`] of the objective with respect to the
//! inputs. `TapeVar`s of an
//! earlier recording must not be mixed with a later one. (Named apart from the output variables
//! of `threepg_core::Var`.)

use crate::partials as pd;
use std::cell::UnsafeCell;
use std::mem::ManuallyDrop;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};
use threepg_core::Real;

const NONE: u32 = u32::MAX;

/// The flag on a node's second parent saying that its partial is left to the sweep: the node is
/// a power `x^e` of two active operands, its `pb` holds the result `r` and the node just before
/// it holds the base `x` (as its `pa`); the sweep computes `∂/∂e = r·ln x` only where the
/// adjoint reaches the power. Indices stay below it ([`MAX_NODES`]).
const DEFERRED: u32 = 1 << 31;

/// The most nodes a tape holds: every index below `DEFERRED − 1`, so that no flagged index is
/// `NONE`.
const MAX_NODES: usize = DEFERRED as usize - 1;

#[derive(Clone, Copy, Debug)]
struct Node {
    a: u32,
    b: u32,
    pa: f64,
    pb: f64,
}

thread_local! {
    /// This thread's nodes, in recording order. Reached only through [`with_tape`].
    /// `ManuallyDrop`: a thread-local without a destructor is a plain thread-local slot, with no
    /// "initialised/destroyed" check on every access (a tape is one per thread; [`Tape::free`]
    /// releases its memory; otherwise it goes with the process).
    static TAPE: UnsafeCell<ManuallyDrop<Vec<Node>>> = const { UnsafeCell::new(ManuallyDrop::new(Vec::new())) };
}

/// Runs `f` on this thread's tape.
#[inline(always)]
fn with_tape<T>(f: impl FnOnce(&mut Vec<Node>) -> T) -> T {
    TAPE.with(
        #[inline(always)]
        |t| {
            // SAFETY: `TAPE` is private to this module and only reached here. The closures
            // passed to `with_tape` (in `push` and `Tape`) neither call `with_tape` again nor
            // let the reference escape, so this is the only reference to the thread's tape
            // while it lives (a plain `RefCell` without the borrow flag).
            f(unsafe { &mut *t.get() })
        },
    )
}

/// A value recorded on the thread's tape (or a constant).
#[derive(Clone, Copy, Debug)]
pub struct TapeVar {
    /// The value (the same bits as the `f64` model's).
    pub v: f64,
    idx: u32,
}

impl PartialEq for TapeVar {
    fn eq(&self, o: &Self) -> bool {
        self.v == o.v
    }
}

/// Records a node. The only check on the path of every node is for a full buffer; the limit of
/// [`MAX_NODES`] (`2^31 − 1`) is checked where the buffer grows, which never reserves beyond it.
#[inline(always)]
fn push(a: u32, pa: f64, b: u32, pb: f64) -> u32 {
    with_tape(|t| {
        let i = t.len();
        if i == t.capacity() {
            grow(t);
        }
        // SAFETY: `i < t.capacity()` (ensured just above), so the slot is allocated; it is
        // written before the length covers it
        unsafe {
            t.as_mut_ptr().add(i).write(Node { a, b, pa, pb });
            t.set_len(i + 1);
        }
        i as u32
    })
}

/// Room for more nodes: doubles the buffer (at least 2^16 nodes), never beyond [`MAX_NODES`]
/// (`Vec::reserve_exact` records the capacity asked for, so every index stays below it).
#[cold]
#[inline(never)]
fn grow(t: &mut Vec<Node>) {
    let room = MAX_NODES - t.len();
    if room == 0 {
        tape_full();
    }
    t.reserve_exact(t.len().max(1 << 16).min(room));
    debug_assert!(t.capacity() <= MAX_NODES);
}

#[cold]
#[inline(never)]
fn tape_full() -> ! {
    panic!("tape full (2^31 - 1 nodes)")
}

impl TapeVar {
    /// A constant: records nothing, has no derivative.
    #[inline(always)]
    pub fn constant(v: f64) -> Self {
        Self { v, idx: NONE }
    }

    /// An independent input: a new leaf of the tape.
    pub fn input(v: f64) -> Self {
        Self { v, idx: push(NONE, 0.0, NONE, 0.0) }
    }

    /// Whether this value is on the tape (depends on an input).
    #[inline(always)]
    pub fn is_active(&self) -> bool {
        self.idx != NONE
    }

    /// The tape node, if any.
    pub fn index(&self) -> Option<usize> {
        (self.idx != NONE).then_some(self.idx as usize)
    }

    #[inline(always)]
    fn unary(v: f64, a: Self, pa: f64) -> Self {
        if a.idx == NONE {
            return Self::constant(v);
        }
        Self { v, idx: push(a.idx, pa, NONE, 0.0) }
    }

    /// `a ± constant`, `constant + a`: partial 1, so the result shares `a`'s node (or constness)
    /// instead of recording one; the adjoints of the result's uses then add up in `a`'s node.
    #[inline(always)]
    fn alias(v: f64, a: Self) -> Self {
        Self { v, idx: a.idx }
    }

    #[inline(always)]
    fn binary(v: f64, a: Self, pa: f64, b: Self, pb: f64) -> Self {
        match (a.idx == NONE, b.idx == NONE) {
            (true, true) => Self::constant(v),
            (false, true) => Self { v, idx: push(a.idx, pa, NONE, 0.0) },
            (true, false) => Self { v, idx: push(b.idx, pb, NONE, 0.0) },
            (false, false) => Self { v, idx: push(a.idx, pa, b.idx, pb) },
        }
    }
}

/// The thread's tape.
pub struct Tape;

impl Tape {
    /// Starts a new recording on this thread (drops the previous tape's nodes, keeps its memory).
    pub fn start() {
        with_tape(|t| t.clear());
    }

    /// Number of nodes recorded so far.
    pub fn len() -> usize {
        with_tape(|t| t.len())
    }

    /// Bytes of the recorded nodes.
    pub fn bytes() -> usize {
        Self::len() * std::mem::size_of::<Node>()
    }

    /// Releases the thread's tape memory (and its sweeps' adjoints).
    pub fn free() {
        with_tape(|t| *t = Vec::new());
        ADJOINTS.with(|a| a.take());
    }

    /// `d y / d x` for each `x` of `wrt` (0 for a constant), by one reverse sweep over the nodes
    /// up to `y`. Strong zeros: a zero adjoint or a zero partial contributes nothing (0 · ∞ = 0),
    /// as in forward mode. (A value that shares its node with another — `select`, `± constant`,
    /// an identical power — reads that node's adjoint.)
    pub fn gradient(y: TapeVar, wrt: &[TapeVar]) -> Vec<f64> {
        ADJOINTS.with(|cell| {
            let mut adj = cell.take();
            let grad = with_tape(|t| sweep(t, &mut adj, y, wrt));
            cell.set(adj);
            grad
        })
    }
}

thread_local! {
    /// This thread's adjoints, one per node, all zero between sweeps: kept from one gradient to
    /// the next, so that a sweep neither allocates nor clears megabytes.
    static ADJOINTS: std::cell::Cell<Vec<f64>> = const { std::cell::Cell::new(Vec::new()) };
}

/// The reverse sweep of [`Tape::gradient`] on `adj`, which is all zero on entry and on return:
/// each node's adjoint is reset once it is passed on, and the inputs' once read.
fn sweep(t: &[Node], adj: &mut Vec<f64>, y: TapeVar, wrt: &[TapeVar]) -> Vec<f64> {
    if y.idx == NONE {
        return vec![0.0; wrt.len()];
    }
    if adj.len() < t.len() {
        adj.resize(t.len(), 0.0);
    }
    let y = y.idx as usize;
    adj[y] = 1.0;
    let mut inputs = Vec::with_capacity(wrt.len());
    // the nodes up to `y` and their adjoints, as slices of one length: the loop below then
    // indexes both without a check (a half-open range: an inclusive one costs a comparison more
    // per node); the parents' indices are still checked
    let (nodes, head) = (&t[..y + 1], &mut adj[..y + 1]);
    for i in (0..nodes.len()).rev() {
        let g = head[i];
        if g == 0.0 {
            continue;
        }
        let n = nodes[i];
        if n.a == NONE {
            // an input: its adjoint is final (its uses all come later on the tape)
            inputs.push((i as u32, g));
        } else {
            head[i] = 0.0;
            head[n.a as usize] += pd::mul(n.pa, g);
            if n.b != NONE {
                // a power's exponent partial, left to here ([`DEFERRED`]): the base is the
                // previous node's `pa`
                let pb = if n.b & DEFERRED == 0 { n.pb } else { exponent_partial(nodes, i) };
                head[(n.b & !DEFERRED) as usize] += pd::mul(pb, g);
            }
        }
    }
    let grad = wrt.iter().map(|x| inputs.iter().find(|(i, _)| *i == x.idx).map_or(0.0, |&(_, g)| g)).collect();
    for (i, _) in inputs {
        adj[i as usize] = 0.0;
    }
    grad
}

/// The exponent's partial of the deferred power at node `i` ([`DEFERRED`]), out of the sweep's
/// loop (a quarter of the live nodes' work would otherwise wait on the logarithm's registers).
#[inline(never)]
fn exponent_partial(nodes: &[Node], i: usize) -> f64 {
    pd::powf_e(nodes[i - 1].pa, nodes[i].pb)
}

impl Add for TapeVar {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        let v = self.v + o.v;
        match (self.idx == NONE, o.idx == NONE) {
            (false, true) => Self::alias(v, self),
            (true, false) => Self::alias(v, o),
            _ => Self::binary(v, self, 1.0, o, 1.0),
        }
    }
}

impl Sub for TapeVar {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        let v = self.v - o.v;
        if o.idx == NONE {
            return Self::alias(v, self);
        }
        Self::binary(v, self, 1.0, o, -1.0)
    }
}

impl Mul for TapeVar {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let (pa, pb) = pd::mul_ab(self.v, o.v);
        Self::binary(self.v * o.v, self, pa, o, pb)
    }
}

impl Div for TapeVar {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let r = self.v / o.v;
        let (pa, pb) = pd::div(self.v, o.v, r);
        Self::binary(r, self, pa, o, pb)
    }
}

impl Neg for TapeVar {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::unary(-self.v, self, -1.0)
    }
}

impl AddAssign for TapeVar {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl SubAssign for TapeVar {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl Real for TapeVar {
    type Mask = bool;

    #[inline(always)]
    fn cst(x: f64) -> Self {
        Self::constant(x)
    }
    #[inline(always)]
    fn first(self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let r = self.v.exp();
        Self::unary(r, self, pd::exp(self.v, r))
    }
    #[inline(always)]
    fn ln(self) -> Self {
        Self::unary(self.v.ln(), self, pd::ln(self.v))
    }
    #[inline(always)]
    fn powf(self, e: Self) -> Self {
        let r = Real::powf(self.v, e.v);
        if self.idx == NONE && e.idx == NONE {
            return Self::constant(r);
        }
        if self.is_active() && e.is_active() {
            // the exponent's partial `r·ln x` is left to the sweep ([`DEFERRED`]), which needs
            // it only where the adjoint reaches the power (a quarter of the powers in the Solling
            // log-likelihood): the base goes first, in a node nothing refers to
            push(NONE, self.v, NONE, 0.0);
            let idx = push(self.idx, pd::powf_x(self.v, e.v, r), e.idx | DEFERRED, r);
            return Self { v: r, idx };
        }
        // only the partials of active operands are recorded: no logarithm for a constant exponent
        let px = if self.is_active() { pd::powf_x(self.v, e.v, r) } else { 0.0 };
        let pe = if e.is_active() { pd::powf_e(self.v, r) } else { 0.0 };
        Self::binary(r, self, px, e, pe)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        Self::unary(r, self, pd::sqrt(self.v, r))
    }
    #[inline(always)]
    fn sin(self) -> Self {
        Self::unary(self.v.sin(), self, pd::sin(self.v))
    }
    #[inline(always)]
    fn cos(self) -> Self {
        Self::unary(self.v.cos(), self, pd::cos(self.v))
    }
    #[inline(always)]
    fn acos(self) -> Self {
        Self::unary(self.v.acos(), self, pd::acos(self.v))
    }
    #[inline(always)]
    fn atan(self) -> Self {
        Self::unary(self.v.atan(), self, pd::atan(self.v))
    }
    #[inline(always)]
    fn acos_vector_libm(self) -> Self {
        Self::unary(self.v.acos_vector_libm(), self, pd::acos(self.v))
    }
    #[inline(always)]
    fn atan_vector_libm(self) -> Self {
        Self::unary(self.v.atan_vector_libm(), self, pd::atan(self.v))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Self::unary(self.v.abs(), self, pd::abs(self.v))
    }
    #[inline(always)]
    fn trunc(self) -> Self {
        Self::constant(self.v.trunc())
    }
    #[inline(always)]
    fn round(self) -> Self {
        Self::constant(self.v.round())
    }
    compare_by_value!();
    /// The same value with the same derivatives: the same tape node (or both constants), or two
    /// nodes with the same parents and the same partials (`x / c` computed twice from the same
    /// `x`). So r3PG's second size call in a month finds its powers in the `PowCache` as the
    /// `f64` run does, instead of recording them again. Two inputs are never identical: leaves
    /// have no parents to compare.
    #[inline(always)]
    fn identical(self, o: Self) -> bool {
        if self.v.to_bits() != o.v.to_bits() {
            return false;
        }
        if self.idx == o.idx {
            return true;
        }
        if self.idx == NONE || o.idx == NONE {
            return false;
        }
        with_tape(|t| {
            let (x, y) = (&t[self.idx as usize], &t[o.idx as usize]);
            x.a != NONE
                && (x.a, x.b) == (y.a, y.b)
                && x.pa.to_bits() == y.pa.to_bits()
                && x.pb.to_bits() == y.pb.to_bits()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use threepg_core::PowCache;

    #[test]
    fn nodes_with_the_same_parents_and_partials_are_identical() {
        Tape::start();
        let x = TapeVar::input(2.0);
        let y = TapeVar::input(2.0);
        let c = TapeVar::constant(3.0);
        let (a, b) = (x / c, x / c);
        assert_ne!(a.index(), b.index());
        assert!(a.identical(b), "x/c twice");
        assert!(!x.identical(y), "two inputs of the same value");
        assert!(!(x / c).identical(y / c), "the same value from another input");
        assert!(!(x * c).identical(x + x + x), "the same value by other operations");
        assert!(!a.identical(x / TapeVar::constant(3.5)));
        assert!(c.identical(TapeVar::constant(3.0)) && !c.identical(TapeVar::constant(-3.0)));
    }

    #[test]
    fn a_remembered_power_of_a_recomputed_base_keeps_the_derivative() {
        // d/dx [ (x/c)^e + (x/c)^e ] = 2 e (x/c)^(e−1) / c, with the second power a cache hit
        let (x0, c, e) = (2.0, 3.0, 0.7);
        let want = 2.0 * e * (x0 / c).powf(e - 1.0) / c;
        Tape::start();
        let x = TapeVar::input(x0);
        let (c, e) = (TapeVar::constant(c), TapeVar::constant(e));
        let mut cache = PowCache::<TapeVar, 1>::default();
        let p1 = cache.pow(0, x / c, e);
        let before = Tape::len();
        let p2 = cache.pow(0, x / c, e);
        assert_eq!(Tape::len(), before + 1, "only the division is recorded again, not the power");
        assert_eq!(p1.index(), p2.index());
        let g = Tape::gradient(p1 + p2, &[x]);
        assert!((g[0] - want).abs() <= 1e-15 * want.abs(), "{} vs {want}", g[0]);
    }

    #[test]
    fn a_power_of_two_active_operands_gets_both_partials_in_the_sweep() {
        // y = x^e, the objective itself (its base node just before it): (e x^(e−1), x^e ln x)
        let (x0, e0) = (1.7, 0.6);
        Tape::start();
        let (x, e) = (TapeVar::input(x0), TapeVar::input(e0));
        let p = x.powf(e);
        assert_eq!(p.v.to_bits(), x0.powf(e0).to_bits());
        let g = Tape::gradient(p, &[x, e]);
        assert_eq!(g, vec![pd::powf_x(x0, e0, p.v), pd::powf_e(x0, p.v)]);
        assert!((g[1] - x0.powf(e0) * x0.ln()).abs() <= 1e-15);
        // a power the objective does not reach, and one it reaches through a product, each with
        // its base before it; a second power of the same operands is identical (cache reuse)
        let _unused = (x * TapeVar::constant(2.0)).powf(e);
        assert!(x.powf(e).identical(p) && !x.powf(x).identical(p));
        let q = (x * e).powf(e);
        let y = q * TapeVar::constant(3.0) + p;
        let g = Tape::gradient(y, &[x, e]);
        let u = x0 * e0;
        let (qx, qe) = (e0 * u.powf(e0 - 1.0) * e0, u.powf(e0) * (u.ln() + e0 / e0));
        let (px, pe) = (e0 * x0.powf(e0 - 1.0), x0.powf(e0) * x0.ln());
        assert!((g[0] - (3.0 * qx + px)).abs() <= 1e-14 * g[0].abs(), "{g:?}");
        assert!((g[1] - (3.0 * qe + pe)).abs() <= 1e-14 * g[1].abs(), "{g:?}");
        // a zero power: the exponent's partial is 0 (the limit), not 0 · −∞
        Tape::start();
        let (z, e) = (TapeVar::input(0.0), TapeVar::input(2.0));
        assert_eq!(Tape::gradient(z.powf(e), &[z, e]), vec![0.0, 0.0]);
    }

    #[test]
    fn sweeps_in_a_row_start_from_zero_adjoints() {
        // a long tape, then a short one, then the long one again: each sweep sees only its own
        // adjoints (the buffer is reset by the sweep itself)
        let long = || {
            Tape::start();
            let x = TapeVar::input(1.5);
            let mut y = x;
            for _ in 0..1000 {
                y = y * x - y * TapeVar::constant(0.5);
            }
            let g = Tape::gradient(y, &[x]);
            (y.v, g[0])
        };
        // y = x (x − 0.5)^1000: at x = 1.5, y = 1.5 and dy/dx = 1 + 1000 · 1.5 (all exact)
        let (v, g) = long();
        assert_eq!((v, g), (1.5, 1501.0));
        Tape::start();
        let (a, b) = (TapeVar::input(3.0), TapeVar::input(4.0));
        let g2 = Tape::gradient(a * b + a / b, &[a, b, TapeVar::constant(1.0)]);
        assert_eq!(g2, vec![4.0 + 0.25, 3.0 - 3.0 / 16.0, 0.0]);
        assert_eq!(long(), (v, g));
        Tape::start();
        let z = TapeVar::input(5.0);
        assert_eq!(Tape::gradient(TapeVar::constant(1.0) + TapeVar::constant(2.0), &[z]), vec![0.0]);
    }
}
