//! C source of a [`Program`]: one text that compiles as CUDA C++ under NVRTC (one thread per
//! run) and as C on the host (the check of the generated code without a GPU, `crate::host`).
//!
//! The model's arithmetic is written out operation by operation, in the trace's order; the
//! elementary functions are the C library's (`exp`, `log`, `pow`, ...) on the host and CUDA's
//! on the device. Contraction into fused multiply-adds is off on both (`-ffp-contract=off`,
//! `--fmad=false`), so that the host build computes the `f64` model's bits. In float32
//! ([`Precision::Single`]) the elementary functions are those of the CPU's float32 lanes: the
//! double function of the widened value, rounded to `float` (the power is the lanes' own on the
//! host, CUDA's double `pow` rounded on the device), so the host build computes the CPU float32
//! runs' bits.
//!
//! Layouts (run `i` of `n`): run inputs `in[k·n + i]`; climate series `clim[s·(9·months) +
//! var·months + row]`, run `i` reading series `cser[i]`; outputs `out[c·n + i]` and their NA
//! masks `outm[c·n + i]` (1.0 where r3PG writes NA) for requested cell `c`, the cells of each
//! row listed in [`cell_table`].

use crate::program::{Class, Col, Program, Root, TNode, N_CLIMATE};
use crate::trace::{Bin, Cmp, Leaf, Node, Un};
use std::fmt::Write;

/// The header shared by both compilers.
const HEADER: &str = r#"
#ifdef __CUDACC_RTC__
#define TP_FN __device__ static __forceinline__
typedef long long tp_long;
#define TP_LIBM_PARAMS
#define TP_LIBM_ARGS
#define tp_acos_v acos
#define tp_atan_v atan
TP_FN float tp_pow_s(float x, float e) { return (float)pow((double)x, (double)e); }
TP_FN double tp_bits(unsigned long long b) { return __longlong_as_double((long long)b); }
#else
#include <math.h>
#include <string.h>
#define TP_FN static inline
typedef long long tp_long;
#define TP_LIBM_PARAMS , double (*tp_acos_v)(double), double (*tp_atan_v)(double), float (*tp_pow_s)(float, float)
#define TP_LIBM_ARGS , tp_acos_v, tp_atan_v, tp_pow_s
TP_FN double tp_bits(unsigned long long b) { double d; memcpy(&d, &b, sizeof d); return d; }
#endif
/* the number type: double, or float with TP_SINGLE, which computes as threepg_batch::Single (the
   CPU's float32 lanes): float arithmetic, sqrt, fabs, trunc and round in float, every other
   elementary function on the value widened to double and its result rounded to float; the power
   tp_pow_s is the float32 lanes' own on the host (passed in), CUDA's double pow rounded on the
   device */
#ifdef TP_SINGLE
typedef float tp_real;
#define TP_WIDE(f, x) ((float)f((double)(x)))
#define TP_NARROW(name) name##f
#else
typedef double tp_real;
#define TP_WIDE(f, x) f(x)
#define TP_NARROW(name) name
#endif
TP_FN tp_real tp_exp(tp_real x) { return TP_WIDE(exp, x); }
TP_FN tp_real tp_log(tp_real x) { return TP_WIDE(log, x); }
TP_FN tp_real tp_sin(tp_real x) { return TP_WIDE(sin, x); }
TP_FN tp_real tp_cos(tp_real x) { return TP_WIDE(cos, x); }
TP_FN tp_real tp_acos(tp_real x) { return TP_WIDE(acos, x); }
TP_FN tp_real tp_atan(tp_real x) { return TP_WIDE(atan, x); }
#define TP_ACOS_V(x) TP_WIDE(tp_acos_v, x)
#define TP_ATAN_V(x) TP_WIDE(tp_atan_v, x)
/* the model's pow: exponents 1 and 0 are exact (as threepg_core's f64) */
#ifdef TP_SINGLE
TP_FN float tp_pow_with(float x, float e, float (*p)(float, float)) { return e == 1 ? x : (e == 0 ? 1.0f : p(x, e)); }
#define tp_pow(x, e) tp_pow_with(x, e, tp_pow_s)
#else
TP_FN double tp_pow(double x, double e) { return e == 1 ? x : (e == 0 ? 1.0 : pow(x, e)); }
#endif
"#;

/// The number type of the generated code: [`Precision::Single`] is inputs, state and
/// arithmetic in `float`, outputs widened to double, and the elementary functions of the CPU's
/// float32 lanes ([`threepg_batch::Single`]): `exp`, `log`, `pow`, `sin`, `cos`, `acos`, `atan`
/// of the value widened to double, rounded to `float` (`sqrt`, `fabs`, `trunc`, `round` in
/// `float`, which is the same). On the host that is the CPU's float32 runs bit for bit; its
/// error against double is measured in docs/gpu.md, never hidden.
pub use threepg_batch::Precision;

/// A constant as a C expression with exactly its bits (rounded to the number type).
fn literal(x: f64) -> String {
    if x.is_finite() {
        format!("((tp_real){x:e})")
    } else {
        format!("((tp_real)tp_bits(0x{:016x}ULL))", x.to_bits())
    }
}

fn un(u: Un) -> &'static str {
    match u {
        Un::Neg => "-",
        Un::Exp => "tp_exp",
        Un::Ln => "tp_log",
        Un::Sqrt => "TP_NARROW(sqrt)",
        Un::Sin => "tp_sin",
        Un::Cos => "tp_cos",
        Un::Acos => "tp_acos",
        Un::Atan => "tp_atan",
        Un::AcosVector => "TP_ACOS_V",
        Un::AtanVector => "TP_ATAN_V",
        Un::Abs => "TP_NARROW(fabs)",
        Un::Trunc => "TP_NARROW(trunc)",
        Un::Round => "TP_NARROW(round)",
    }
}

fn bin(o: Bin, a: &str, b: &str) -> String {
    match o {
        Bin::Add => format!("{a} + {b}"),
        Bin::Sub => format!("{a} - {b}"),
        Bin::Mul => format!("{a} * {b}"),
        Bin::Div => format!("{a} / {b}"),
        Bin::Pow => format!("tp_pow({a}, {b})"),
    }
}

fn cmp(o: Cmp) -> &'static str {
    match o {
        Cmp::Lt => "<",
        Cmp::Le => "<=",
        Cmp::Gt => ">",
        Cmp::Ge => ">=",
        Cmp::Eq => "==",
        Cmp::Ne => "!=",
    }
}

/// One operation as `const T name = expr;` (`leaf` writes the entering values).
fn statement(out: &mut String, prefix: char, i: usize, node: &Node, leaf: &dyn Fn(&Leaf) -> String) {
    let v = |a: u32| format!("{prefix}{a}");
    let expr = match node {
        Node::Leaf(l) => leaf(l),
        Node::Un(Un::Neg, a) => format!("-{}", v(*a)),
        Node::Un(u, a) => format!("{}({})", un(*u), v(*a)),
        Node::Bin(o, a, b) => bin(*o, &v(*a), &v(*b)),
        Node::Cmp(o, a, b) => format!("{} {} {}", v(*a), cmp(*o), v(*b)),
        Node::And(a, b) => format!("{} & {}", v(*a), v(*b)),
        Node::Or(a, b) => format!("{} | {}", v(*a), v(*b)),
        Node::Not(a) => format!("!{}", v(*a)),
        Node::Select(m, a, b) => format!("{} ? {} : {}", v(*m), v(*a), v(*b)),
    };
    let ty = if node.is_mask() { "int" } else { "tp_real" };
    let _ = writeln!(out, "  const {ty} {prefix}{i} = {expr};");
}

fn root(prefix: char, r: &Root) -> String {
    match r {
        Root::Num(i) => format!("{prefix}{i}"),
        Root::Mask(i) => format!("(tp_real)({prefix}{i} ? 1 : 0)"),
        Root::Const(b) => (if *b { "(tp_real)1" } else { "(tp_real)0" }).to_string(),
    }
}

/// The input read of run input `k`.
fn run_input(k: &str) -> String {
    format!("(tp_real)in[(tp_long)({k}) * n + i]")
}

fn month_function(out: &mut String, c: usize, class: &Class, n_months: usize) {
    let _ = writeln!(
        out,
        "TP_FN void tp_month_{c}(int r, tp_long n, tp_long i, const double* in, const double* cl, const tp_real* pre, \
         const double* lit, const int* idx, tp_real* S, tp_real* o TP_LIBM_PARAMS) {{"
    );
    let _ = writeln!(out, "  (void)r; (void)n; (void)i; (void)in; (void)cl; (void)pre; (void)lit; (void)idx;");
    for (i, n) in class.nodes.iter().enumerate() {
        match n {
            TNode::Op(node) => statement(out, 'v', i, node, &|l| match l {
                Leaf::State(k) => format!("S[{k}]"),
                Leaf::MaskState(k) => format!("S[{k}] != 0"),
                _ => unreachable!("entering values of a month are columns"),
            }),
            TNode::Col(k) => {
                let e = match class.cols[*k as usize] {
                    Col::Lit(x) => literal(x),
                    Col::Run(k) => run_input(&k.to_string()),
                    Col::Clim { var, rel } => format!("(tp_real)cl[{} + r + ({rel})]", var as usize * n_months),
                    Col::Pre(j) => format!("pre[{j}]"),
                    Col::LitTable(j) => format!("(tp_real)lit[{j}]"),
                    Col::RunTable(j) => run_input(&format!("idx[{j}]")),
                    Col::ClimTable(j) => format!("(tp_real)cl[idx[{j}]]"),
                    Col::PreTable(j) => format!("pre[idx[{j}]]"),
                };
                let _ = writeln!(out, "  const tp_real v{i} = {e};");
            }
        }
    }
    for (k, r) in class.state_out.iter().enumerate() {
        let _ = writeln!(out, "  S[{k}] = {};", root('v', r));
    }
    for (k, r) in class.outputs.iter().enumerate() {
        let _ = writeln!(out, "  o[{k}] = {};", root('v', r));
    }
    let _ = writeln!(out, "}}\n");
}

/// The table of requested cells by row that the kernel reads (`ctab`): for every row `r` the
/// start of its entries, `ctab[r]..ctab[r + 1]` (offsets from `months + 1`), then per entry the
/// cell, its value slot and its mask slot.
pub fn cell_table(p: &Program) -> Vec<i32> {
    let mut order: Vec<usize> = (0..p.cells.len()).collect();
    order.sort_by_key(|&c| p.cells[c].row);
    let mut table = vec![0; p.n_months + 1];
    let mut entries = Vec::with_capacity(3 * order.len());
    let mut next = 0;
    for (r, start) in table.iter_mut().take(p.n_months).enumerate() {
        *start = next as i32;
        while next < order.len() && p.cells[order[next]].row == r {
            let c = order[next];
            entries.extend([c as i32, p.cells[c].value as i32, p.cells[c].mask as i32]);
            next += 1;
        }
    }
    table[p.n_months] = next as i32;
    table.extend(entries);
    table
}

/// The code that writes row `r`'s cells from the output slots `o`.
fn store_cells(out: &mut String, nm: usize, indent: &str) {
    let _ = writeln!(out, "{indent}for (int j = ctab[r]; j < ctab[r + 1]; ++j) {{");
    let _ = writeln!(out, "{indent}  const int* e = ctab + {} + 3 * j;", nm + 1);
    let _ = writeln!(
        out,
        "{indent}  out[(tp_long)e[0] * n + i] = (double)o[e[1]]; outm[(tp_long)e[0] * n + i] = (double)o[e[2]];"
    );
    let _ = writeln!(out, "{indent}}}");
}

/// The source of `p` in `precision`: `threepg_runs` for NVRTC (`extern "C" __global__`, one thread per run)
/// and for the host (runs `first..end`, with the vector-library `acos`/`atan` passed in).
pub fn source(p: &Program, precision: Precision) -> String {
    let nm = p.n_months;
    let mut out = String::with_capacity(1 << 20);
    let _ = writeln!(
        out,
        "/* threepg-gpu: 3-PG runs of {nm} months, {} month bodies, generated from threepg-core's model. */",
        p.classes.len()
    );
    if precision == Precision::Single {
        out.push_str("#define TP_SINGLE 1\n");
    }
    out.push_str(HEADER);
    for (c, class) in p.classes.iter().enumerate() {
        month_function(&mut out, c, class, nm);
    }
    let _ = writeln!(
        out,
        "TP_FN void tp_run(tp_long i, tp_long n, const double* in, const double* clim, const int* cser, \
         const int* cls, const double* lit, const int* idx, const int* ctab, double* out, double* outm TP_LIBM_PARAMS) {{"
    );
    let _ = writeln!(out, "  const double* cl = clim + (tp_long)cser[i] * {};", N_CLIMATE * nm);
    let _ = writeln!(
        out,
        "  tp_real pre[{}]; tp_real S[{}]; tp_real o[{}];",
        p.pre.len().max(1),
        p.n_state.max(1),
        p.n_outputs.max(1)
    );
    let _ = writeln!(out, "  (void)cls; (void)lit; (void)idx; (void)pre; (void)S;");
    for (i, node) in p.prelude.iter().enumerate() {
        statement(&mut out, 'p', i, node, &|l| match *l {
            Leaf::Lit(b) => literal(f64::from_bits(b)),
            Leaf::Run(k) => run_input(&k.to_string()),
            Leaf::Climate { var, month } => format!("(tp_real)cl[{}]", var as usize * nm + month as usize),
            Leaf::State(_) | Leaf::MaskState(_) => unreachable!("no carried values before the first month"),
        });
    }
    for (j, id) in p.pre.iter().enumerate() {
        let _ = writeln!(out, "  pre[{j}] = p{id};");
    }
    for (k, r) in p.init_state.iter().enumerate() {
        let _ = writeln!(out, "  S[{k}] = {};", root('p', r));
    }
    for (k, r) in p.outputs0.iter().enumerate() {
        let _ = writeln!(out, "  o[{k}] = {};", root('p', r));
    }
    let _ = writeln!(out, "  {{ const int r = 0;");
    store_cells(&mut out, nm, "    ");
    let _ = writeln!(out, "  }}");
    let _ = writeln!(out, "  for (int r = 1; r < {nm}; ++r) {{");
    let _ = writeln!(
        out,
        "    const double* lr = lit + (tp_long)r * {}; const int* ir = idx + (tp_long)r * {};",
        p.lit_width, p.idx_width
    );
    let _ = writeln!(out, "    (void)lr; (void)ir;");
    let _ = writeln!(out, "    switch (cls[r]) {{");
    for c in 0..p.classes.len() {
        let _ = writeln!(out, "      case {c}: tp_month_{c}(r, n, i, in, cl, pre, lr, ir, S, o TP_LIBM_ARGS); break;");
    }
    let _ = writeln!(out, "      default: break;\n    }}");
    store_cells(&mut out, nm, "    ");
    let _ = writeln!(out, "  }}\n}}\n");
    out.push_str(
        r#"#ifdef __CUDACC_RTC__
extern "C" __global__ void threepg_runs(tp_long n, const double* in, const double* clim, const int* cser,
    const int* cls, const double* lit, const int* idx, const int* ctab, double* out, double* outm) {
  tp_long i = (tp_long)blockIdx.x * blockDim.x + threadIdx.x;
  if (i < n) tp_run(i, n, in, clim, cser, cls, lit, idx, ctab, out, outm);
}
#else
void threepg_runs(tp_long first, tp_long end, tp_long n, const double* in, const double* clim, const int* cser,
    const int* cls, const double* lit, const int* idx, const int* ctab, double* out, double* outm TP_LIBM_PARAMS) {
  for (tp_long i = first; i < end; ++i) tp_run(i, n, in, clim, cser, cls, lit, idx, ctab, out, outm TP_LIBM_ARGS);
}
#endif
"#,
    );
    out
}
