//! A stand's runs as one program: the set-up of a run (the *prelude*: everything the model
//! derives from the inputs before the first month, and the initial state) and the month step,
//! each traced once from the unchanged model with [`Trace`].
//!
//! Every month step is traced (cheap on the CPU) and canonicalised: its live operations with
//! their operands renumbered, and its *payload*, the values that enter it (constants of the
//! model, run inputs, climate of some month, prelude values). Months whose operations are the
//! same form one *class*, compiled once; a payload that differs between a class's months
//! (the month's age, day length or days in the month, the climate row) becomes a column of the
//! *calendar*, a table indexed by month that the kernel reads. So what the model decides from
//! the calendar (planting month, month of year, the age in the tables) is kernel data, not
//! recompilation, and a run of 50 years is compiled as a handful of month bodies.
//!
//! A month step may read only the carried numbers ([`threepg_core::Carried`]), the prelude and
//! its own values; any other reference (a value left by an earlier month outside the carried
//! state) is an error of [`trace`], never a silently wrong program.

use crate::trace::{self, Leaf, Node, Trace, TraceMask};
use std::cell::{Cell, RefCell};
use std::collections::{BTreeSet, HashMap};
use threepg_core::{run_stepwise, Carried, Climate, Inputs, MonthView, Observer, RunOptions, Var};

/// A value a program writes: a node (a number or a mask) or a truth value known for every run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Root {
    /// Node `id`, a number.
    Num(u32),
    /// Node `id`, a mask (stored as 1.0 or 0.0).
    Mask(u32),
    /// A truth value known for every run.
    Const(bool),
}

/// How a class of month steps gets one of its entering values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Col {
    /// The same constant in every month of the class.
    Lit(f64),
    /// The same run input in every month.
    Run(u32),
    /// Climate variable `var` of the month `rel` rows from the current one.
    Clim {
        /// Index in `Climate::VARIABLES`.
        var: u32,
        /// Rows from the current month.
        rel: i32,
    },
    /// The same slot of the prelude values.
    Pre(u32),
    /// A constant that differs between months: column `k` of the calendar's constants.
    LitTable(u32),
    /// A run input that differs between months: its index in column `k` of the calendar's indices.
    RunTable(u32),
    /// Climate that differs between months other than by the row: its index (`var · months + row`).
    ClimTable(u32),
    /// A prelude value that differs between months (as the day length of the calendar month).
    PreTable(u32),
}

/// A node of a class's month step: an operation on earlier nodes, or an entering value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TNode {
    /// An operation (operands index the class's nodes) or a carried value (`Leaf::State`,
    /// `Leaf::MaskState`).
    Op(Node),
    /// Entering value `k` of the class (see [`Class::cols`]).
    Col(u32),
}

/// One compiled month body.
#[derive(Debug, Clone)]
pub struct Class {
    /// The operations, in order.
    pub nodes: Vec<TNode>,
    /// How each entering value is read.
    pub cols: Vec<Col>,
    /// The carried values at the end of the month (numbers, then the flag).
    pub state_out: Vec<Root>,
    /// The output slots of the month.
    pub outputs: Vec<Root>,
}

/// Where one requested cell is written from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellSlot {
    /// Output row.
    pub row: usize,
    /// Output slot holding the value.
    pub value: usize,
    /// Output slot holding the mask (1: r3PG writes NA).
    pub mask: usize,
}

/// A stand's runs as a program for [`crate::codegen`].
#[derive(Debug, Clone)]
pub struct Program {
    /// Rows of a run (the initial state included).
    pub n_months: usize,
    /// Numbers of a run's inputs (the order of `Inputs::gather`).
    pub n_inputs: usize,
    /// Carried values (numbers, then the flag).
    pub n_state: usize,
    /// Output slots per month (requested values, then each species' mask).
    pub n_outputs: usize,
    /// The set-up: operations on run inputs, constants and the climate (operands index it).
    pub prelude: Vec<Node>,
    /// The initial carried values (prelude nodes).
    pub init_state: Vec<Root>,
    /// Row 0's output slots (prelude nodes).
    pub outputs0: Vec<Root>,
    /// The prelude nodes the month steps read, by slot.
    pub pre: Vec<u32>,
    /// The month bodies.
    pub classes: Vec<Class>,
    /// The class of every row ≥ 1 (row 0 unused).
    pub month_class: Vec<u32>,
    /// Calendar constants, `n_months × lit_width`.
    pub lit: Vec<f64>,
    /// Columns of [`Self::lit`].
    pub lit_width: usize,
    /// Calendar indices, `n_months × idx_width`.
    pub idx: Vec<i32>,
    /// Columns of [`Self::idx`].
    pub idx_width: usize,
    /// The requested cells.
    pub cells: Vec<CellSlot>,
}

/// Number of climate variables (`Climate::VARIABLES`).
pub const N_CLIMATE: usize = 9;

/// What enters a month step, before it is known whether it differs between months.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Payload {
    Lit(u64),
    Run(u32),
    Clim { var: u32, month: u32 },
    Pre(u32),
}

impl Payload {
    fn kind(self) -> u64 {
        match self {
            Payload::Lit(_) => 0,
            Payload::Run(_) => 1,
            Payload::Clim { .. } => 2,
            Payload::Pre(_) => 3,
        }
    }
}

/// A class being collected: its first month's form and every month's payload.
struct Collecting {
    class: Class,
    kinds: Vec<Payload>,
    months: Vec<(usize, Vec<Payload>)>,
}

/// A value handed to a program's root while tracing.
#[derive(Debug, Clone, Copy)]
enum Raw {
    Num(u32),
    Mask(TraceMask),
}

#[derive(Default)]
struct Tracer {
    wanted: Vec<(usize, Var)>,
    prelude: Vec<Node>,
    init_state: Vec<Raw>,
    outputs: Vec<Raw>,
    outputs0: Vec<Raw>,
    classes: Vec<Collecting>,
    by_key: HashMap<Vec<u64>, usize>,
    month_class: Vec<u32>,
    pre_used: BTreeSet<u32>,
    error: Option<String>,
}

struct Outputs<'t>(&'t RefCell<Tracer>);

impl Observer<Trace> for Outputs<'_> {
    /// The wanted variables only: the kernel leaves out the output-only quantities no one asks for.
    fn reads(&self, var: Var) -> bool {
        self.0.borrow().wanted.iter().any(|&(_, v)| v == var)
    }

    fn month(&mut self, view: &MonthView<'_, Trace>) {
        let mut t = self.0.borrow_mut();
        let mut out: Vec<Raw> = t.wanted.iter().map(|&(s, v)| Raw::Num(view.value(s, v).id())).collect();
        out.extend((0..view.n_species()).map(|s| Raw::Mask(view.masked(s))));
        t.outputs = out;
    }
}

fn carried(c: &mut Carried<'_, Trace>) -> Vec<Raw> {
    let mut v = Vec::new();
    let mut flag = None;
    c.visit(|x| v.push(Raw::Num(x.id())), |m| flag = Some(Raw::Mask(*m)));
    v.extend(flag);
    v
}

impl Tracer {
    /// Ends month `row`'s part (nodes from `start`): its class and payload.
    fn month_done(&mut self, row: usize, start: u32, nodes: &[Node], state: &[Raw]) -> Result<(), String> {
        let p = self.prelude.len() as u32;
        let local = |id: u32| -> Result<Option<usize>, String> {
            if id >= start {
                Ok(Some((id - start) as usize))
            } else if id < p {
                Ok(None)
            } else {
                Err(format!(
                    "the month step of row {row} reads a value of an earlier month that is not carried (node {id})"
                ))
            }
        };
        // liveness: the carried values and the outputs, back through the operands
        let mut live = vec![false; nodes.len()];
        let roots: Vec<Raw> = state.iter().chain(&self.outputs).copied().collect();
        let root_id = |r: &Raw| match *r {
            Raw::Num(id) | Raw::Mask(TraceMask::Node(id)) => Some(id),
            Raw::Mask(TraceMask::Const(_)) => None,
        };
        for id in roots.iter().filter_map(root_id) {
            if let Some(i) = local(id)? {
                live[i] = true;
            }
        }
        for i in (0..nodes.len()).rev() {
            if live[i] {
                for o in nodes[i].operands() {
                    if let Some(j) = local(o)? {
                        live[j] = true;
                    }
                }
            }
        }
        // the canonical form: live nodes renumbered, entering values as columns
        let mut map = vec![u32::MAX; nodes.len()];
        let mut pre_col: HashMap<u32, u32> = HashMap::new();
        let mut tnodes: Vec<TNode> = Vec::new();
        let mut payload: Vec<Payload> = Vec::new();
        // a prelude value is one column of the month, however often it is read; an entering
        // value of the prelude (a run input, the climate, a constant) is read as itself
        let prelude = &self.prelude;
        let mut operand = |id: u32, map: &[u32], tnodes: &mut Vec<TNode>, payload: &mut Vec<Payload>| -> u32 {
            if id >= start {
                map[(id - start) as usize]
            } else {
                *pre_col.entry(id).or_insert_with(|| {
                    tnodes.push(TNode::Col(payload.len() as u32));
                    payload.push(match prelude[id as usize] {
                        Node::Leaf(Leaf::Lit(b)) => Payload::Lit(b),
                        Node::Leaf(Leaf::Run(k)) => Payload::Run(k),
                        Node::Leaf(Leaf::Climate { var, month }) => Payload::Clim { var, month },
                        _ => Payload::Pre(id),
                    });
                    tnodes.len() as u32 - 1
                })
            }
        };
        for (i, node) in nodes.iter().enumerate() {
            if !live[i] {
                continue;
            }
            let col = |p: Payload, tnodes: &mut Vec<TNode>, payload: &mut Vec<Payload>| {
                tnodes.push(TNode::Col(payload.len() as u32));
                payload.push(p);
            };
            match *node {
                Node::Leaf(Leaf::Lit(b)) => col(Payload::Lit(b), &mut tnodes, &mut payload),
                Node::Leaf(Leaf::Run(k)) => col(Payload::Run(k), &mut tnodes, &mut payload),
                Node::Leaf(Leaf::Climate { var, month }) => {
                    col(Payload::Clim { var, month }, &mut tnodes, &mut payload)
                }
                Node::Leaf(_) => tnodes.push(TNode::Op(*node)),
                _ => {
                    let ops: Vec<u32> = node.operands().map(|o| operand(o, &map, &mut tnodes, &mut payload)).collect();
                    let mut it = ops.into_iter();
                    tnodes.push(TNode::Op(node.map(|_| it.next().expect("one per operand"))));
                }
            }
            map[i] = tnodes.len() as u32 - 1;
        }
        let mut root = |r: &Raw, tnodes: &mut Vec<TNode>, payload: &mut Vec<Payload>| match *r {
            Raw::Num(id) => Root::Num(operand(id, &map, tnodes, payload)),
            Raw::Mask(TraceMask::Node(id)) => Root::Mask(operand(id, &map, tnodes, payload)),
            Raw::Mask(TraceMask::Const(b)) => Root::Const(b),
        };
        let state_out: Vec<Root> = state.iter().map(|r| root(r, &mut tnodes, &mut payload)).collect();
        let outputs: Vec<Root> = self.outputs.iter().map(|r| root(r, &mut tnodes, &mut payload)).collect();
        for x in &payload {
            if let Payload::Pre(id) = x {
                self.pre_used.insert(*id);
            }
        }
        let key = structure_key(&tnodes, &payload, &state_out, &outputs);
        let class = match self.by_key.get(&key) {
            Some(&c) => c,
            None => {
                self.classes.push(Collecting {
                    class: Class { nodes: tnodes, cols: Vec::new(), state_out, outputs },
                    kinds: payload.clone(),
                    months: Vec::new(),
                });
                self.by_key.insert(key, self.classes.len() - 1);
                self.classes.len() - 1
            }
        };
        self.month_class[row] = class as u32;
        self.classes[class].months.push((row, payload));
        Ok(())
    }
}

/// The form of a month step without its payload's values: equal for months compiled alike.
fn structure_key(nodes: &[TNode], payload: &[Payload], state: &[Root], outputs: &[Root]) -> Vec<u64> {
    let mut k = Vec::with_capacity(nodes.len() * 4);
    for n in nodes {
        match *n {
            TNode::Col(c) => k.extend([1, payload[c as usize].kind()]),
            TNode::Op(Node::Leaf(Leaf::State(s))) => k.extend([2, s as u64]),
            TNode::Op(Node::Leaf(Leaf::MaskState(s))) => k.extend([3, s as u64]),
            TNode::Op(Node::Leaf(_)) => unreachable!("entering values are columns"),
            TNode::Op(Node::Un(u, a)) => k.extend([4, u as u64, a as u64]),
            TNode::Op(Node::Bin(o, a, b)) => k.extend([5, o as u64, a as u64, b as u64]),
            TNode::Op(Node::Cmp(o, a, b)) => k.extend([6, o as u64, a as u64, b as u64]),
            TNode::Op(Node::And(a, b)) => k.extend([7, a as u64, b as u64]),
            TNode::Op(Node::Or(a, b)) => k.extend([8, a as u64, b as u64]),
            TNode::Op(Node::Not(a)) => k.extend([9, a as u64]),
            TNode::Op(Node::Select(m, a, b)) => k.extend([10, m as u64, a as u64, b as u64]),
        }
    }
    for r in state.iter().chain(outputs) {
        match *r {
            Root::Num(i) => k.extend([11, i as u64]),
            Root::Mask(i) => k.extend([12, i as u64]),
            Root::Const(b) => k.extend([13, b as u64]),
        }
    }
    k
}

/// The numbers of a run's inputs in the order [`trace`] numbers them (`Leaf::Run(k)`).
pub fn run_inputs(run: &Inputs<f64>, out: &mut Vec<f64>) {
    let values = RefCell::new(std::mem::take(out));
    Inputs::gather(std::slice::from_ref(run), |get| values.borrow_mut().push(get(run)), |_| Default::default());
    *out = values.into_inner();
}

/// A climate, variable by variable (`Climate::VARIABLES`), month by month.
pub fn run_climate(climate: &Climate<f64>, out: &mut Vec<f64>) {
    for name in Climate::<f64>::VARIABLES {
        out.extend_from_slice(climate.number(name).expect("a climate variable"));
    }
}

/// Traces runs shaped like `r0` into a program that writes, for every `(row, species, var)`
/// of `cells`, the value and r3PG's NA mask.
///
/// Errors say what could not be traced (a model change that keeps state outside
/// [`threepg_core::Carried`]).
pub fn trace(r0: &Inputs<f64>, cells: &[(usize, usize, Var)], options: &RunOptions) -> Result<Program, String> {
    let n_months = r0.n_months();
    let mut wanted: Vec<(usize, Var)> = Vec::new();
    let mut slots = Vec::new();
    for &(row, s, var) in cells {
        let k = wanted.iter().position(|&w| w == (s, var)).unwrap_or_else(|| {
            wanted.push((s, var));
            wanted.len() - 1
        });
        slots.push((row, k, s));
    }
    let n_values = wanted.len();
    let tracer = RefCell::new(Tracer { wanted, month_class: vec![0; n_months], ..Tracer::default() });
    let n_inputs = trace::record(|| {
        let counter = Cell::new(0u32);
        let inputs: Inputs<Trace> = Inputs::gather(
            std::slice::from_ref(r0),
            |_| {
                counter.set(counter.get() + 1);
                Trace::leaf(Leaf::Run(counter.get() - 1))
            },
            // the climate's leaves after the run's (numbered by variable and month)
            |_| {
                std::sync::Arc::new(Climate::from_numbers(|name| {
                    let var =
                        Climate::<f64>::VARIABLES.iter().position(|v| *v == name).expect("a climate variable") as u32;
                    (0..n_months as u32).map(|month| Trace::leaf(Leaf::Climate { var, month })).collect()
                }))
            },
        );
        let mut observer = Outputs(&tracer);
        run_stepwise(&inputs, options, &mut observer, |r, mut c| {
            let mut t = tracer.borrow_mut();
            if t.error.is_some() {
                return;
            }
            let state = carried(&mut c);
            let (start, nodes) = trace::with_recorder(|rec| rec.take_part());
            if r == 1 {
                t.prelude = nodes;
                t.init_state = state;
                t.outputs0 = std::mem::take(&mut t.outputs);
            } else if let Err(e) = t.month_done(r - 1, start, &nodes, &state) {
                t.error = Some(e);
                return;
            }
            if r < n_months {
                let k = Cell::new(0);
                c.visit(
                    |x| {
                        *x = Trace::leaf(Leaf::State(k.get()));
                        k.set(k.get() + 1);
                    },
                    |m| *m = TraceMask::leaf(k.get()),
                );
            }
        });
        counter.get() as usize
    });
    let t = tracer.into_inner();
    if let Some(e) = t.error {
        return Err(e);
    }
    finish(t, n_months, n_inputs, n_values, &slots)
}

/// The prelude's live part, the slots of the values the months read, and the calendar.
fn finish(
    t: Tracer,
    n_months: usize,
    n_inputs: usize,
    n_values: usize,
    slots: &[(usize, usize, usize)],
) -> Result<Program, String> {
    // prelude liveness and renumbering
    let np = t.prelude.len();
    let mut live = vec![false; np];
    let raw_id = |r: &Raw| match *r {
        Raw::Num(id) | Raw::Mask(TraceMask::Node(id)) => Some(id as usize),
        Raw::Mask(TraceMask::Const(_)) => None,
    };
    for id in t.init_state.iter().chain(&t.outputs0).filter_map(raw_id).chain(t.pre_used.iter().map(|&i| i as usize)) {
        if id >= np {
            return Err(format!("the set-up of a run reads node {id}, which is not in it"));
        }
        live[id] = true;
    }
    for i in (0..np).rev() {
        if live[i] {
            for o in t.prelude[i].operands() {
                live[o as usize] = true;
            }
        }
    }
    let mut dense = vec![u32::MAX; np];
    let mut prelude = Vec::new();
    for i in 0..np {
        if live[i] {
            dense[i] = prelude.len() as u32;
            prelude.push(t.prelude[i].map(|o| dense[o as usize]));
        }
    }
    let root = |r: &Raw| match *r {
        Raw::Num(id) => Root::Num(dense[id as usize]),
        Raw::Mask(TraceMask::Node(id)) => Root::Mask(dense[id as usize]),
        Raw::Mask(TraceMask::Const(b)) => Root::Const(b),
    };
    let pre_slot: HashMap<u32, u32> = t.pre_used.iter().enumerate().map(|(j, &id)| (id, j as u32)).collect();
    let pre: Vec<u32> = t.pre_used.iter().map(|&id| dense[id as usize]).collect();
    // the calendar: per class, the payload columns that differ between its months
    let n_state = t.init_state.len();
    let mut classes = Vec::with_capacity(t.classes.len());
    // (row, column, value)
    let mut lit_cells: Vec<(usize, usize, f64)> = Vec::new();
    let mut idx_cells: Vec<(usize, usize, i32)> = Vec::new();
    let (mut lit_width, mut idx_width) = (0, 0);
    for c in t.classes {
        let (mut nl, mut ni) = (0usize, 0usize);
        let mut cols = Vec::with_capacity(c.kinds.len());
        for (k, kind) in c.kinds.iter().enumerate() {
            let (row0, p0) = (c.months[0].0, c.months[0].1[k]);
            let same = c.months.iter().all(|(row, p)| match (p[k], p0) {
                (Payload::Clim { var, month }, Payload::Clim { var: v0, month: m0 }) => {
                    var == v0 && month as i64 - *row as i64 == m0 as i64 - row0 as i64
                }
                (a, b) => a == b,
            });
            let col = match (same, p0) {
                (true, Payload::Lit(b)) => Col::Lit(f64::from_bits(b)),
                (true, Payload::Run(r)) => Col::Run(r),
                (true, Payload::Clim { var, month }) => Col::Clim { var, rel: month as i32 - row0 as i32 },
                (true, Payload::Pre(id)) => Col::Pre(pre_slot[&id]),
                (false, _) if kind.kind() == 0 => {
                    nl += 1;
                    Col::LitTable(nl as u32 - 1)
                }
                (false, _) => {
                    ni += 1;
                    match kind {
                        Payload::Run(_) => Col::RunTable(ni as u32 - 1),
                        Payload::Clim { .. } => Col::ClimTable(ni as u32 - 1),
                        _ => Col::PreTable(ni as u32 - 1),
                    }
                }
            };
            for (row, p) in &c.months {
                match (col, p[k]) {
                    (Col::LitTable(j), Payload::Lit(b)) => lit_cells.push((*row, j as usize, f64::from_bits(b))),
                    (Col::RunTable(j), Payload::Run(r)) => idx_cells.push((*row, j as usize, r as i32)),
                    (Col::ClimTable(j), Payload::Clim { var, month }) => {
                        idx_cells.push((*row, j as usize, (var as usize * n_months + month as usize) as i32))
                    }
                    (Col::PreTable(j), Payload::Pre(id)) => idx_cells.push((*row, j as usize, pre_slot[&id] as i32)),
                    _ => {}
                }
            }
            cols.push(col);
        }
        lit_width = lit_width.max(nl);
        idx_width = idx_width.max(ni);
        classes.push(Class { cols, ..c.class });
    }
    let mut lit = vec![0.0; n_months * lit_width];
    for (row, j, v) in lit_cells {
        lit[row * lit_width + j] = v;
    }
    let mut idx = vec![0; n_months * idx_width];
    for (row, j, v) in idx_cells {
        idx[row * idx_width + j] = v;
    }
    let n_outputs = t.outputs0.len();
    Ok(Program {
        n_months,
        n_inputs,
        n_state,
        n_outputs,
        init_state: t.init_state.iter().map(root).collect(),
        outputs0: t.outputs0.iter().map(root).collect(),
        prelude,
        pre,
        classes,
        month_class: t.month_class,
        lit,
        lit_width,
        idx,
        idx_width,
        cells: slots.iter().map(|&(row, value, s)| CellSlot { row, value, mask: n_values + s }).collect(),
    })
}
