//! Typed results of a valve simulation: small, cheap to stream from many runs.

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// The solver converged everywhere it was asked to.
    Ok,
    /// An iteration did not reach its tolerance.
    NotConverged {
        /// What did not converge.
        what: String,
        /// Residual reached.
        residual: f64,
        /// Simulated time at which it happened, s.
        time: f64,
    },
    /// The beam lost stability (buckling of the cantilever).
    Unstable {
        /// The compressive load `m_f u² − N` reached, N.
        load: f64,
        /// The critical load, N.
        critical: f64,
        /// Simulated time at which it happened, s.
        time: f64,
    },
}

impl Status {
    /// Machine name: "ok", "not-converged" or "unstable".
    pub fn name(&self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::NotConverged { .. } => "not-converged",
            Status::Unstable { .. } => "unstable",
        }
    }

    /// Whether the numbers of the run can be trusted.
    pub fn is_ok(&self) -> bool {
        matches!(self, Status::Ok)
    }
}

/// The flow model that ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlowModel {
    /// Closed-form sharp-front Lucas–Washburn on the path.
    WashburnExact,
    /// The HSMAC finite-volume solver.
    Hsmac,
}

impl FlowModel {
    /// Name in results: "washburn-exact" or "hsmac".
    pub fn name(self) -> &'static str {
        match self {
            FlowModel::WashburnExact => "washburn-exact",
            FlowModel::Hsmac => "hsmac",
        }
    }
}

/// The beam model that ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BeamModel {
    /// Exact arcs (with a fixed-point weight moment when gravity is on).
    ArcExact,
    /// Finite-difference beam, quasi-static.
    FdmQuasiStatic,
    /// Finite-difference beam, Newmark dynamics.
    FdmDynamic,
}

impl BeamModel {
    /// Name in results.
    pub fn name(self) -> &'static str {
        match self {
            BeamModel::ArcExact => "arc-exact",
            BeamModel::FdmQuasiStatic => "fdm-quasi-static",
            BeamModel::FdmDynamic => "fdm-dynamic",
        }
    }
}

/// Work counters of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Counters {
    /// Time steps of the flow solver (0 for the closed form).
    pub steps: u64,
    /// HSMAC sweeps summed over all pressure corrections (0 when every correction started
    /// converged from the flux-consistent predictor).
    pub pressure_iterations: u64,
    /// Pressure corrections solved (one per implicit front iterate).
    pub pressure_corrections: u64,
    /// Largest divergence residual left after the pressure correction, 1/s.
    pub max_divergence: f64,
    /// Beam solves (or shape evaluations of the reduced model).
    pub beam_solves: u64,
}

/// The outcome of one valve simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// How the run ended.
    pub status: Status,
    /// Whether the tip travel reached the gap by `t_end`.
    pub closes: bool,
    /// First time the tip travel reaches the gap, s.
    pub actuation_time: Option<f64>,
    /// Largest tip travel up to `t_end`, m.
    pub tip_travel_max: f64,
    /// Time at which the whole path is wet, s, if by `t_end`.
    pub full_wet_time: Option<f64>,
    /// Stress-free curvature of the fully wet laminate, 1/m.
    pub curvature_wet: f64,
    /// Flow model that ran.
    pub flow_model: FlowModel,
    /// Beam model that ran.
    pub beam_model: BeamModel,
    /// Why this fidelity was chosen.
    pub fidelity_reason: String,
    /// Work done.
    pub counters: Counters,
    /// Wall time of the solve, s.
    pub wall_time: f64,
    /// Whether the run stopped at actuation (maximum travel and wetting only up to then).
    pub stopped_at_actuation: bool,
}

/// One sample of the time series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesRow {
    /// Time, s.
    pub time: f64,
    /// Front position along the whole path, m.
    pub front_position: f64,
    /// Wetted length of the strip, m.
    pub wetted_length: f64,
    /// Tip travel toward the tape side, m.
    pub tip_travel: f64,
    /// Travel of the strip point at the wetting front, m.
    pub front_point_travel: f64,
}
