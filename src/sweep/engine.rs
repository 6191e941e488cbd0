//! Running the cases of a plan: apply each case's values to the resolved base (no TOML),
//! plan and run it, compute its metrics and feasibility, and write its row.
//!
//! A case costs about a microsecond with the reduced model, so the machinery around it is kept
//! as small: the base is resolved once, each worker reuses one copy of the inputs and one value
//! buffer, case ids reuse the hash state of their fixed head, numbers are formatted by ryu
//! (shortest round trip), and a block of rows goes into one byte buffer. A row depends only
//! on its case, so blocks computed on any number of threads give the same bytes (apart from
//! `wall_time_s`).

use std::time::Instant;

use super::base::{apply_order, key_value};
use super::case_id::CaseIds;
use super::metrics::{CaseMetrics, Metric};
use super::objectives::{evaluate, first_interval, Constraint, Objective, Target};
use super::results::{put_csv_text, put_json_text, put_whole, Columns, FileFormat};
use super::sample::Plan;
use super::schema::SWEEP_SCHEMA_VERSION;
use super::spec::{ParamValue, Sweep};
use super::status::CaseStatus;
use crate::design::apply::KeyedDesign;
use crate::design::robustness::Robustness;
use crate::design::DesignInputs;
use crate::sim::{self, RunOptions};

/// `"name":` for a JSON Lines row.
fn json_key(name: &str) -> String {
    let mut b = Vec::new();
    put_json_text(&mut b, name);
    b.push(b':');
    String::from_utf8(b).expect("JSON text is UTF-8")
}

/// One row being written: the separators (and, in JSON Lines, the keys) between its fields.
struct RowOut<'a> {
    out: &'a mut Vec<u8>,
    json: bool,
    keys: &'a [String],
    col: usize,
}

impl RowOut<'_> {
    /// Start the next field.
    fn sep(&mut self) {
        if self.json {
            self.out.push(if self.col == 0 { b'{' } else { b',' });
            self.out.extend_from_slice(self.keys[self.col].as_bytes());
        } else if self.col > 0 {
            self.out.push(b',');
        }
        self.col += 1;
    }

    /// An absent value: `null`, or an empty CSV field.
    fn null(&mut self) {
        if self.json {
            self.out.extend_from_slice(b"null");
        }
    }

    fn boolean(&mut self, b: Option<bool>) {
        match b {
            Some(true) => self.out.extend_from_slice(b"true"),
            Some(false) => self.out.extend_from_slice(b"false"),
            None => self.null(),
        }
    }

    fn text(&mut self, t: Option<&str>) {
        match t {
            Some(t) if self.json => put_json_text(self.out, t),
            Some(t) => put_csv_text(self.out, t),
            None => self.null(),
        }
    }

    /// Items joined by `;`; absent when there are none.
    fn list(&mut self, items: &[&str]) {
        if items.is_empty() {
            self.null();
        } else {
            self.text(Some(&items.join(";")));
        }
    }
}

/// What one case gave.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    /// The case's index in the plan.
    pub index: u64,
    /// The metrics (run metrics only for a case whose status is `ok`).
    pub metrics: CaseMetrics,
    /// Whether the valve closes.
    pub closes: bool,
    /// Whether it closes inside target ± window; `None` without a window.
    pub in_window: Option<bool>,
    /// Feasible: the run is ok, every constraint holds, every objective has its metric.
    pub feasible: bool,
    /// Violated constraints and missing objective metrics (`status` first for a failed run).
    pub violated: Vec<&'static str>,
    /// `reduced` or `full`; `None` when the case did not run.
    pub fidelity: Option<&'static str>,
    /// The beam model that ran.
    pub beam_model: Option<&'static str>,
    /// How the case ended.
    pub status: CaseStatus,
    /// What went wrong, for a case that is not ok.
    pub message: Option<String>,
    /// Codes of the run's warnings.
    pub warnings: Vec<&'static str>,
    /// Wall time of the case (applying its values, planning, running), s.
    pub wall_time: f64,
}

impl CaseResult {
    /// A case that has not run: status `invalid` until it does.
    fn invalid(index: u64) -> Self {
        CaseResult {
            index,
            metrics: CaseMetrics::default(),
            closes: false,
            in_window: None,
            feasible: false,
            violated: Vec::new(),
            fidelity: None,
            beam_model: None,
            status: CaseStatus::Invalid,
            message: None,
            warnings: Vec::new(),
            wall_time: 0.0,
        }
    }
}

/// Per-worker scratch space, reused from case to case.
pub struct Scratch {
    values: Vec<ParamValue>,
    inputs: DesignInputs,
    digits: Vec<u64>,
    line: Vec<u8>,
    ryu: ryu::Buffer,
}

/// The text of every value of one grid axis, formatted once: the row's field and the case
/// id's canonical line.
struct AxisText {
    field: Vec<Vec<u8>>,
    id_line: Vec<Vec<u8>>,
}

/// Grid axes up to this many values have their texts formatted once.
const AXIS_CACHE_LIMIT: u64 = 4096;

/// Rows of consecutive cases, and what ranking needs of them.
#[derive(Debug, Clone, Default)]
pub struct Block {
    /// The rows, each ending in a newline.
    pub bytes: Vec<u8>,
    /// The feasible cases' indices.
    pub feasible: Vec<u64>,
    /// Their objective values, objective by objective.
    pub values: Vec<f64>,
    /// The 95 % interval of their first objective, where it has one.
    pub bounds: Vec<Option<[f64; 2]>>,
    /// How the cases ended.
    pub counts: Counts,
}

/// How many cases ended how.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    pub cases: u64,
    pub ok: u64,
    pub not_converged: u64,
    pub unstable: u64,
    pub over_budget: u64,
    pub invalid: u64,
    pub closes: u64,
    pub feasible: u64,
}

impl Counts {
    /// Add `other`.
    pub fn add(&mut self, other: &Counts) {
        self.cases += other.cases;
        self.ok += other.ok;
        self.not_converged += other.not_converged;
        self.unstable += other.unstable;
        self.over_budget += other.over_budget;
        self.invalid += other.invalid;
        self.closes += other.closes;
        self.feasible += other.feasible;
    }

    fn count(&mut self, r: &CaseResult) {
        self.cases += 1;
        match r.status {
            CaseStatus::Ok => self.ok += 1,
            CaseStatus::Unstable => self.unstable += 1,
            CaseStatus::OverBudget => self.over_budget += 1,
            CaseStatus::Invalid => self.invalid += 1,
            CaseStatus::NotConverged => self.not_converged += 1,
        }
        self.closes += u64::from(r.closes);
        self.feasible += u64::from(r.feasible);
    }
}

/// Runs the cases of one sweep on one base design.
pub struct Engine<'a> {
    plan: &'a Plan,
    keyed: KeyedDesign<'a>,
    order: Vec<usize>,
    options: RunOptions,
    target: Option<Target>,
    robustness: Option<Robustness>,
    constraints: Vec<Constraint>,
    objectives: Vec<Objective>,
    ids: CaseIds,
    format: FileFormat,
    columns: Columns,
    /// Per column, its JSON key with quotes and colon (`"case_id":`).
    json_keys: Vec<String>,
    /// The constant `bmac_version` and `design_hash` fields, with the separators around them.
    constant: Vec<u8>,
    /// Per parameter of a grid, its values' texts (`None` for long axes and the samplers).
    axes: Vec<Option<AxisText>>,
}

impl<'a> Engine<'a> {
    /// An engine for `sweep`'s `plan` on the resolved base `keyed`, whose hash is `base_hash`.
    pub fn new(
        sweep: &Sweep,
        plan: &'a Plan,
        keyed: KeyedDesign<'a>,
        base_hash: &str,
        options: RunOptions,
        format: FileFormat,
    ) -> Engine<'a> {
        let keys: Vec<&str> = plan.keys().collect();
        let columns = Columns::for_keys(keys.iter().copied());
        let json_keys = columns.names.iter().map(|n| json_key(n)).collect();
        let mut engine = Engine {
            plan,
            keyed,
            order: apply_order(plan.params()),
            options,
            target: sweep.target,
            robustness: sweep.robustness.clone(),
            constraints: sweep.constraints.clone(),
            objectives: sweep.objectives.clone(),
            ids: CaseIds::new(SWEEP_SCHEMA_VERSION, base_hash, &keys),
            format,
            columns,
            json_keys,
            constant: Vec::new(),
            axes: Vec::new(),
        };
        let grid = sweep.sampler == super::schema::Sampler::Grid;
        engine.axes = plan
            .params()
            .iter()
            .enumerate()
            .map(|(d, p)| {
                let n = p.domain.grid_len().filter(|&n| grid && n <= AXIS_CACHE_LIMIT)?;
                let mut ryu = ryu::Buffer::new();
                let (mut field, mut id_line) = (Vec::new(), Vec::new());
                for j in 0..n {
                    let v = p.domain.grid_value(j);
                    let mut f = Vec::new();
                    engine.value_field(&v, &mut ryu, &mut f);
                    field.push(f);
                    let mut l = Vec::new();
                    engine.ids.line(d, &v, &mut l);
                    id_line.push(l);
                }
                Some(AxisText { field, id_line })
            })
            .collect();
        engine.constant = engine.constant_fields(&keyed.design.inputs.hash());
        engine
    }

    /// The fields every row shares: `bmac_version`, `design_hash` (the base design's hash as
    /// `bmac run` prints it, [`DesignInputs::hash`]; the case ids are built on the sweep's
    /// base hash, which also covers the catalog entries its name values swap in), and the
    /// separator (and key) of `wall_time_s`.
    fn constant_fields(&self, design_hash: &str) -> Vec<u8> {
        let version = env!("CARGO_PKG_VERSION");
        let mut constant = Vec::new();
        match self.format {
            FileFormat::Csv => {
                constant.extend_from_slice(format!(",{version},{design_hash},").as_bytes());
            }
            FileFormat::Jsonl => {
                let at = self.columns.tail("bmac_version");
                constant.push(b',');
                constant.extend_from_slice(self.json_keys[at].as_bytes());
                put_json_text(&mut constant, version);
                constant.push(b',');
                constant.extend_from_slice(self.json_keys[at + 1].as_bytes());
                put_json_text(&mut constant, design_hash);
                constant.push(b',');
                constant.extend_from_slice(self.json_keys[at + 2].as_bytes());
            }
        }
        constant
    }

    /// The plan.
    pub fn plan(&self) -> &Plan {
        self.plan
    }

    /// The format of the rows.
    pub fn format(&self) -> FileFormat {
        self.format
    }

    /// The case ids.
    pub fn ids(&self) -> &CaseIds {
        &self.ids
    }

    /// The columns of the rows.
    pub fn columns(&self) -> &Columns {
        &self.columns
    }

    /// The objectives (the order of [`Block::values`]).
    pub fn objectives(&self) -> &[Objective] {
        &self.objectives
    }

    /// Fresh scratch space for one worker.
    pub fn scratch(&self) -> Scratch {
        Scratch {
            values: Vec::with_capacity(self.plan.params().len()),
            inputs: self.keyed.design.inputs.clone(),
            digits: Vec::with_capacity(self.plan.params().len()),
            line: Vec::with_capacity(128),
            ryu: ryu::Buffer::new(),
        }
    }

    /// A parameter value as its row field.
    fn value_field(&self, v: &ParamValue, ryu: &mut ryu::Buffer, out: &mut Vec<u8>) {
        match v {
            ParamValue::Number(x) => out.extend_from_slice(ryu.format_finite(*x + 0.0).as_bytes()),
            ParamValue::Name(n) if self.format == FileFormat::Jsonl => put_json_text(out, n),
            ParamValue::Name(n) => put_csv_text(out, n),
        }
    }

    /// Run case `k` (its values are left in the scratch space).
    pub fn run_case(&self, k: u64, s: &mut Scratch) -> CaseResult {
        let started = Instant::now();
        self.plan.fill(k, &mut s.values);
        s.inputs.clone_from(&self.keyed.design.inputs);
        let mut r = CaseResult::invalid(k);
        let params = self.plan.params();
        for &i in &self.order {
            if let Err(m) = self.keyed.apply(&mut s.inputs, &params[i].key, key_value(&s.values[i])) {
                r.message = Some(format!("`{}` = {}: {m}", params[i].key, s.values[i]));
                self.finish(&mut r, started);
                return r;
            }
        }
        let spec = s.inputs.spec();
        r.metrics.strip_area_mm2 = Some(spec.strip_length * spec.laminate.width * 1e6);
        r.metrics.path_length_mm = Some(spec.path.segments.iter().map(|seg| seg.length * 1e3).sum());
        match sim::plan(&spec, &self.options) {
            Err(e) => {
                r.status = CaseStatus::OverBudget;
                r.message = Some(e.to_string());
            }
            Ok(p) => {
                let (result, _) = p.run(&self.options);
                self.record(&mut r, s, &spec, &result);
            }
        }
        if crate::design::plausible::any(&s.inputs) {
            r.warnings.insert(0, crate::design::plausible::CODE);
        }
        self.finish(&mut r, started);
        r
    }

    /// A finished run's model, status, warnings and metrics into `r` (and its samples, with
    /// `[robustness]`); a failed status's kind and detail as the message.
    fn record(&self, r: &mut CaseResult, s: &mut Scratch, spec: &sim::ValveSpec, result: &sim::RunResult) {
        r.fidelity = Some(result.flow_model.fidelity());
        r.beam_model = Some(result.beam_model.name());
        r.status = CaseStatus::of(&result.status);
        r.warnings = result.warnings.iter().map(|w| w.code).collect();
        if result.status.is_ok() {
            let m = &mut r.metrics;
            r.closes = result.closes;
            m.actuation_time_s = result.actuation_time;
            m.actuation_error_s = self.target.as_ref().and_then(|t| result.actuation_time.map(|a| t.error(a)));
            let travel = result.tip_travel_max * 1e3;
            if travel.is_finite() {
                m.tip_travel_max_mm = Some(travel);
                m.margin_mm = Some(travel - spec.gap * 1e3);
            }
            m.midplane_travel_max_mm = Some(result.midplane_travel_max * 1e3).filter(|x| x.is_finite());
            m.uptake_ul = result.uptake_at_actuation.map(|v| v * 1e9);
            m.full_wet_time_s = result.full_wet_time;
            r.in_window = self.target.filter(|t| t.window_s.is_some()).map(|t| t.in_window(m.actuation_time_s));
            self.run_robust(r, s, result);
        } else {
            let kind = result.status.kind().unwrap_or("failed");
            let detail = result.status.detail().unwrap_or_default();
            r.message = Some(format!("{kind}: {detail}"));
        }
    }

    /// The case's `[robustness]` metrics, over samples seeded by its case id; a failed sample
    /// leaves them empty and says why in `message`.
    fn run_robust(&self, r: &mut CaseResult, s: &mut Scratch, nominal: &sim::RunResult) {
        let Some(rb) = &self.robustness else { return };
        let values = &s.values;
        let id = self.ids.id_with(&mut s.line, |i, out| self.ids.line(i, &values[i], out));
        let key = String::from_utf8_lossy(&id).into_owned();
        let target = self.target.filter(|t| t.window_s.is_some());
        let window = target.map(|t| move |x: f64| t.in_window(Some(x)));
        let window = window.as_ref().map(|w| w as &(dyn Fn(f64) -> bool + Sync));
        match crate::robust::evaluate(&self.keyed, &s.inputs, (nominal, &self.options), rb, &key, window) {
            Ok(summary) => r.metrics.set_robust(&summary),
            Err(e) => r.message = Some(e.to_string()),
        }
    }

    fn finish(&self, r: &mut CaseResult, started: Instant) {
        let ok = r.status.is_ok();
        let f = evaluate(&self.constraints, &self.objectives, &r.metrics);
        if !ok {
            r.violated.push("status");
        }
        r.violated.extend(f.violated.iter().map(|m| m.name()));
        r.feasible = ok && f.feasible;
        if let Some(m) = &mut r.message {
            if m.contains(['\n', '\r']) {
                *m = m.replace(['\n', '\r'], " ");
            }
        }
        r.wall_time = started.elapsed().as_secs_f64();
    }

    /// Run the cases `cases` (in order) and write their rows.
    pub fn run_block(&self, cases: &[u64]) -> Block {
        let mut s = self.scratch();
        let mut block = Block { bytes: Vec::with_capacity(cases.len() * 320), ..Block::default() };
        for &k in cases {
            let r = self.run_case(k, &mut s);
            self.write_row(&r, &mut s, &mut block.bytes);
            block.counts.count(&r);
            if r.feasible {
                block.feasible.push(k);
                block.values.extend(self.objectives.iter().map(|o| r.metrics.get(o.metric).expect("feasible")));
                block.bounds.push(first_interval(&self.objectives, &r.metrics));
            }
        }
        block
    }

    /// Write the row of `r` (whose case's values are in `s`) to `out`, with an empty
    /// `pareto_rank` (the ranks are filled in once every case has run).
    pub fn write_row(&self, r: &CaseResult, s: &mut Scratch, out: &mut Vec<u8>) {
        let grid = self.plan.grid_digits(r.index, &mut s.digits);
        let (axes, digits, values) = (&self.axes, &s.digits, &s.values);
        let id = self.ids.id_with(&mut s.line, |i, out| match (grid, &axes[i]) {
            (true, Some(a)) => out.extend_from_slice(&a.id_line[digits[i] as usize]),
            _ => self.ids.line(i, &values[i], out),
        });
        let json = self.format == FileFormat::Jsonl;
        let mut w = RowOut { out, json, keys: &self.json_keys, col: 0 };
        w.sep();
        if json {
            w.out.push(b'"');
            w.out.extend_from_slice(&id);
            w.out.push(b'"');
        } else {
            w.out.extend_from_slice(&id);
        }
        w.sep();
        put_whole(w.out, r.index);
        for (d, v) in s.values.iter().enumerate() {
            w.sep();
            match (grid, &self.axes[d]) {
                (true, Some(a)) => w.out.extend_from_slice(&a.field[s.digits[d] as usize]),
                _ => self.value_field(v, &mut s.ryu, w.out),
            }
        }
        for m in Metric::ALL {
            w.sep();
            match r.metrics.get(m) {
                Some(x) => w.out.extend_from_slice(s.ryu.format_finite(x + 0.0).as_bytes()),
                None => w.null(),
            }
        }
        w.sep();
        w.boolean(Some(r.closes));
        w.sep();
        w.boolean(r.in_window);
        w.sep();
        w.boolean(Some(r.feasible));
        w.sep();
        w.list(&r.violated);
        w.sep();
        w.null(); // pareto_rank
        for v in [r.fidelity, r.beam_model, Some(r.status.name()), r.message.as_deref()] {
            w.sep();
            w.text(v);
        }
        w.sep();
        w.list(&r.warnings);
        let out = w.out;
        // bmac_version, design_hash and the separator (and key) of wall_time_s.
        out.extend_from_slice(&self.constant);
        out.extend_from_slice(s.ryu.format_finite(r.wall_time).as_bytes());
        if json {
            out.push(b'}');
        }
        out.push(b'\n');
    }
}
