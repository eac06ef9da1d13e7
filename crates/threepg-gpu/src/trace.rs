//! The tracing number type: [`Trace`] implements [`threepg_core::Real`] by recording every
//! operation the model performs into a graph instead of computing it, so that one pass of the
//! unchanged model (one month step, or the set-up of a run) becomes a straight-line program of
//! operations, with [`Real::select`] for its value-dependent branches.
//!
//! The graph lives in a thread-local [`Recorder`] that [`record`] installs for the duration of a
//! trace. Lane-wise "any"/"all" questions that the model asks to skip work ([`Mask::any`]) are
//! answered conservatively for a symbolic mask (some run may take either branch): both branches
//! are recorded and joined by a select, exactly as a SIMD batch does when its lanes disagree, so
//! the program computes what the `f64` model computes for every run. Masks that are constants
//! (`Mask::splat`) are folded, so that a branch the model decides for every run alike stays a
//! branch of the trace, not of the program.

use std::cell::RefCell;
use std::ops::{Add, AddAssign, BitAnd, BitOr, Div, Mul, Neg, Not, Sub, SubAssign};
use threepg_core::real::{Mask, Real};

/// A number whose value is not known while tracing: an index into the graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Trace(pub(crate) u32);

/// A truth value of the trace: known for every run alike, or a node of the graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TraceMask {
    /// The same truth value for every run.
    Const(bool),
    /// A comparison or a combination of comparisons (a node of the graph).
    Node(u32),
}

/// Where a value enters the program.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Leaf {
    /// A constant of the model (its bits).
    Lit(u64),
    /// Number `k` of a run's inputs (a parameter, a site value, an initial stock...).
    Run(u32),
    /// Climate variable `var` (the order of `Climate::VARIABLES`) of row `month`.
    Climate {
        /// Index of the variable.
        var: u32,
        /// Output row (0-based).
        month: u32,
    },
    /// Carried number `k` at the start of a month step.
    State(u32),
    /// Carried flag `k` at the start of a month step.
    MaskState(u32),
}

/// Functions of one number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Un {
    /// `-x`
    Neg,
    /// `exp(x)`
    Exp,
    /// `log(x)`
    Ln,
    /// `sqrt(x)`
    Sqrt,
    /// `sin(x)`
    Sin,
    /// `cos(x)`
    Cos,
    /// `acos(x)`
    Acos,
    /// `atan(x)`
    Atan,
    /// `acos(x)` of glibc's vector library ([`Real::acos_vector_libm`]).
    AcosVector,
    /// `atan(x)` of glibc's vector library.
    AtanVector,
    /// `fabs(x)`
    Abs,
    /// `trunc(x)`
    Trunc,
    /// `round(x)` (half away from zero)
    Round,
}

/// Functions of two numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Bin {
    /// `a + b`
    Add,
    /// `a - b`
    Sub,
    /// `a * b`
    Mul,
    /// `a / b`
    Div,
    /// `pow(a, b)`
    Pow,
}

/// Comparisons (IEEE: false with a NaN operand, except `Ne`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Cmp {
    /// `a < b`
    Lt,
    /// `a <= b`
    Le,
    /// `a > b`
    Gt,
    /// `a >= b`
    Ge,
    /// `a == b`
    Eq,
    /// `a != b`
    Ne,
}

/// One operation of the graph. Operands are node indices; nodes that are masks are those
/// made by `Cmp`, `And`, `Or`, `Not` and `Leaf::MaskState`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Node {
    /// A value entering the program.
    Leaf(Leaf),
    /// `f(a)`
    Un(Un, u32),
    /// `f(a, b)`
    Bin(Bin, u32, u32),
    /// A comparison, a mask.
    Cmp(Cmp, u32, u32),
    /// Mask `a & b`.
    And(u32, u32),
    /// Mask `a | b`.
    Or(u32, u32),
    /// Mask `!a`.
    Not(u32),
    /// `if mask { a } else { b }`.
    Select(u32, u32, u32),
}

impl Node {
    /// The operands, in order.
    pub fn operands(&self) -> impl Iterator<Item = u32> {
        let (a, b, c) = match *self {
            Node::Leaf(_) => (None, None, None),
            Node::Un(_, a) | Node::Not(a) => (Some(a), None, None),
            Node::Bin(_, a, b) | Node::Cmp(_, a, b) | Node::And(a, b) | Node::Or(a, b) => (Some(a), Some(b), None),
            Node::Select(m, a, b) => (Some(m), Some(a), Some(b)),
        };
        a.into_iter().chain(b).chain(c)
    }

    /// The same operation with every operand mapped by `f`.
    pub fn map(&self, mut f: impl FnMut(u32) -> u32) -> Node {
        match *self {
            Node::Leaf(l) => Node::Leaf(l),
            Node::Un(u, a) => Node::Un(u, f(a)),
            Node::Not(a) => Node::Not(f(a)),
            Node::Bin(o, a, b) => Node::Bin(o, f(a), f(b)),
            Node::Cmp(o, a, b) => Node::Cmp(o, f(a), f(b)),
            Node::And(a, b) => Node::And(f(a), f(b)),
            Node::Or(a, b) => Node::Or(f(a), f(b)),
            Node::Select(m, a, b) => Node::Select(f(m), f(a), f(b)),
        }
    }

    /// Whether the node is a truth value.
    pub fn is_mask(&self) -> bool {
        matches!(self, Node::Cmp(..) | Node::And(..) | Node::Or(..) | Node::Not(_) | Node::Leaf(Leaf::MaskState(_)))
    }
}

/// The graph being recorded: the nodes of the current part (ids from `start`), after the
/// frozen nodes of earlier parts. A part may refer to its own nodes and to the prelude's (ids
/// below `prelude`); a reference to the nodes of another part is reported by the reader.
#[derive(Debug, Default)]
pub struct Recorder {
    /// Nodes of the current part; `nodes[i]` has the id `start + i`.
    pub nodes: Vec<Node>,
    /// Id of `nodes[0]`.
    pub start: u32,
}

impl Recorder {
    /// Ends the current part: its nodes, and the next part starts with the next id.
    pub fn take_part(&mut self) -> (u32, Vec<Node>) {
        let start = self.start;
        let nodes = std::mem::take(&mut self.nodes);
        self.start += nodes.len() as u32;
        (start, nodes)
    }
}

thread_local! {
    static RECORDER: RefCell<Option<Recorder>> = const { RefCell::new(None) };
}

/// Runs `f` with a fresh recorder installed on this thread (the [`Trace`] operations of `f`
/// record into it) and returns `f`'s result. `f` may end parts with [`with_recorder`].
///
/// # Panics
/// If a trace is already being recorded on this thread (a programming error).
pub fn record<T>(f: impl FnOnce() -> T) -> T {
    RECORDER.with(|r| {
        let mut r = r.borrow_mut();
        assert!(r.is_none(), "a trace is already being recorded on this thread");
        *r = Some(Recorder::default());
    });
    struct Uninstall;
    impl Drop for Uninstall {
        fn drop(&mut self) {
            RECORDER.with(|r| r.borrow_mut().take());
        }
    }
    let _guard = Uninstall;
    f()
}

/// Calls `f` on the recorder of this thread.
///
/// # Panics
/// Outside [`record`] (a programming error: a `Trace` exists only while recording).
pub fn with_recorder<T>(f: impl FnOnce(&mut Recorder) -> T) -> T {
    RECORDER.with(|r| f(r.borrow_mut().as_mut().expect("Trace values exist only inside threepg_gpu::trace::record")))
}

fn push(node: Node) -> u32 {
    with_recorder(|r| {
        r.nodes.push(node);
        r.start + r.nodes.len() as u32 - 1
    })
}

impl Trace {
    /// A value entering the program.
    pub fn leaf(l: Leaf) -> Trace {
        Trace(push(Node::Leaf(l)))
    }

    /// The node id.
    pub fn id(self) -> u32 {
        self.0
    }

    fn un(self, u: Un) -> Trace {
        Trace(push(Node::Un(u, self.0)))
    }

    fn bin(self, o: Bin, b: Trace) -> Trace {
        Trace(push(Node::Bin(o, self.0, b.0)))
    }

    fn cmp(self, o: Cmp, b: Trace) -> TraceMask {
        TraceMask::Node(push(Node::Cmp(o, self.0, b.0)))
    }
}

impl TraceMask {
    /// A carried flag at the start of a month step.
    pub fn leaf(k: u32) -> TraceMask {
        TraceMask::Node(push(Node::Leaf(Leaf::MaskState(k))))
    }
}

macro_rules! binary {
    ($Tr:ident, $f:ident, $op:ident) => {
        impl $Tr for Trace {
            type Output = Trace;
            fn $f(self, b: Trace) -> Trace {
                self.bin(Bin::$op, b)
            }
        }
    };
}
binary!(Add, add, Add);
binary!(Sub, sub, Sub);
binary!(Mul, mul, Mul);
binary!(Div, div, Div);

impl Neg for Trace {
    type Output = Trace;
    fn neg(self) -> Trace {
        self.un(Un::Neg)
    }
}

impl AddAssign for Trace {
    fn add_assign(&mut self, b: Trace) {
        *self = *self + b;
    }
}

impl SubAssign for Trace {
    fn sub_assign(&mut self, b: Trace) {
        *self = *self - b;
    }
}

impl BitAnd for TraceMask {
    type Output = TraceMask;
    fn bitand(self, b: TraceMask) -> TraceMask {
        match (self, b) {
            (TraceMask::Const(false), _) | (_, TraceMask::Const(false)) => TraceMask::Const(false),
            (TraceMask::Const(true), x) | (x, TraceMask::Const(true)) => x,
            (TraceMask::Node(a), TraceMask::Node(b)) if a == b => self,
            (TraceMask::Node(a), TraceMask::Node(b)) => TraceMask::Node(push(Node::And(a, b))),
        }
    }
}

impl BitOr for TraceMask {
    type Output = TraceMask;
    fn bitor(self, b: TraceMask) -> TraceMask {
        match (self, b) {
            (TraceMask::Const(true), _) | (_, TraceMask::Const(true)) => TraceMask::Const(true),
            (TraceMask::Const(false), x) | (x, TraceMask::Const(false)) => x,
            (TraceMask::Node(a), TraceMask::Node(b)) if a == b => self,
            (TraceMask::Node(a), TraceMask::Node(b)) => TraceMask::Node(push(Node::Or(a, b))),
        }
    }
}

impl Not for TraceMask {
    type Output = TraceMask;
    fn not(self) -> TraceMask {
        match self {
            TraceMask::Const(b) => TraceMask::Const(!b),
            TraceMask::Node(a) => TraceMask::Node(push(Node::Not(a))),
        }
    }
}

impl Mask for TraceMask {
    fn splat(b: bool) -> Self {
        TraceMask::Const(b)
    }
    /// Known for a constant; for a symbolic mask some run may be true: `true`.
    fn any(self) -> bool {
        match self {
            TraceMask::Const(b) => b,
            TraceMask::Node(_) => true,
        }
    }
    /// Known for a constant; for a symbolic mask some run may be false: `false`.
    fn all(self) -> bool {
        match self {
            TraceMask::Const(b) => b,
            TraceMask::Node(_) => false,
        }
    }
}

impl Real for Trace {
    type Mask = TraceMask;

    fn cst(x: f64) -> Self {
        Trace::leaf(Leaf::Lit(x.to_bits()))
    }
    /// Unknown while tracing: NaN. The model reads it only together with
    /// [`Real::identical`], which is false here, so no decision of the trace depends on it.
    fn first(self) -> f64 {
        f64::NAN
    }
    fn exp(self) -> Self {
        self.un(Un::Exp)
    }
    fn ln(self) -> Self {
        self.un(Un::Ln)
    }
    fn powf(self, e: Self) -> Self {
        self.bin(Bin::Pow, e)
    }
    fn sqrt(self) -> Self {
        self.un(Un::Sqrt)
    }
    fn sin(self) -> Self {
        self.un(Un::Sin)
    }
    fn cos(self) -> Self {
        self.un(Un::Cos)
    }
    fn acos(self) -> Self {
        self.un(Un::Acos)
    }
    fn atan(self) -> Self {
        self.un(Un::Atan)
    }
    fn acos_vector_libm(self) -> Self {
        self.un(Un::AcosVector)
    }
    fn atan_vector_libm(self) -> Self {
        self.un(Un::AtanVector)
    }
    fn abs(self) -> Self {
        self.un(Un::Abs)
    }
    fn trunc(self) -> Self {
        self.un(Un::Trunc)
    }
    fn round(self) -> Self {
        self.un(Un::Round)
    }
    fn lt(self, o: Self) -> TraceMask {
        self.cmp(Cmp::Lt, o)
    }
    fn le(self, o: Self) -> TraceMask {
        self.cmp(Cmp::Le, o)
    }
    fn gt(self, o: Self) -> TraceMask {
        self.cmp(Cmp::Gt, o)
    }
    fn ge(self, o: Self) -> TraceMask {
        self.cmp(Cmp::Ge, o)
    }
    fn eq(self, o: Self) -> TraceMask {
        self.cmp(Cmp::Eq, o)
    }
    fn ne(self, o: Self) -> TraceMask {
        self.cmp(Cmp::Ne, o)
    }
    fn select(m: TraceMask, a: Self, b: Self) -> Self {
        match m {
            TraceMask::Const(true) => a,
            TraceMask::Const(false) => b,
            TraceMask::Node(_) if a == b => a,
            TraceMask::Node(m) => Trace(push(Node::Select(m, a.0, b.0))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operations_are_recorded_and_constant_masks_folded() {
        let nodes = record(|| {
            let x = Trace::leaf(Leaf::Run(0));
            let y = (x * Trace::cst(2.0)).exp();
            let m = y.lt(x);
            assert!(m.any() && !m.all());
            assert_eq!(Trace::select(TraceMask::Const(true), x, y), x);
            assert_eq!((m & TraceMask::Const(false)), TraceMask::Const(false));
            assert_eq!((m | TraceMask::Const(false)), m);
            let _ = Trace::select(m, x, y);
            with_recorder(|r| r.take_part().1)
        });
        assert_eq!(nodes.len(), 6);
        assert_eq!(nodes[2], Node::Bin(Bin::Mul, 0, 1));
        assert_eq!(nodes[3], Node::Un(Un::Exp, 2));
        assert_eq!(nodes[4], Node::Cmp(Cmp::Lt, 3, 0));
        assert_eq!(nodes[5], Node::Select(4, 0, 3));
        assert!(nodes[4].is_mask() && !nodes[5].is_mask());
    }
}
