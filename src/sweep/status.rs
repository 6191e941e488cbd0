//! How one case of a sweep ended: the `status` column.

use crate::sim;

/// How one case ended. Its [`name`](CaseStatus::name) is the `status` column of a results
/// row and of `bmac size`'s evaluations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CaseStatus {
    /// Every solver and event finder converged.
    Ok,
    /// A solver or event finder stopped before its tolerance.
    NotConverged,
    /// The strip buckled.
    Unstable,
    /// Refused for its work or output budget before solving.
    OverBudget,
    /// The design rejects the case's values (e.g. a wet modulus above the dry one after a
    /// grade swap), or the case has not run.
    Invalid,
}

impl CaseStatus {
    /// Every status, in the order the run summary counts them.
    pub const ALL: [CaseStatus; 5] =
        [CaseStatus::Ok, CaseStatus::NotConverged, CaseStatus::Unstable, CaseStatus::OverBudget, CaseStatus::Invalid];

    /// The status of a finished run.
    pub fn of(status: &sim::Status) -> CaseStatus {
        match status {
            sim::Status::Ok => CaseStatus::Ok,
            sim::Status::Unstable { .. } => CaseStatus::Unstable,
            _ => CaseStatus::NotConverged,
        }
    }

    /// The machine name: `ok`, `not-converged`, `unstable`, `over-budget` or `invalid`.
    pub fn name(self) -> &'static str {
        match self {
            CaseStatus::Ok => "ok",
            CaseStatus::NotConverged => "not-converged",
            CaseStatus::Unstable => "unstable",
            CaseStatus::OverBudget => "over-budget",
            CaseStatus::Invalid => "invalid",
        }
    }

    /// Whether the case's numbers can be trusted.
    pub fn is_ok(self) -> bool {
        self == CaseStatus::Ok
    }
}

impl std::fmt::Display for CaseStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl serde::Serialize for CaseStatus {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_run_statuses_and_the_sweeps_own() {
        // The run's own names (`sim::Status::name`) for the statuses a run can end with.
        let unstable = sim::Status::Unstable { load: 1.0, critical: 2.0, time: 0.5 };
        for s in [sim::Status::Ok, unstable] {
            assert_eq!(CaseStatus::of(&s).name(), s.name());
        }
        let names: Vec<&str> = CaseStatus::ALL.iter().map(|s| s.name()).collect();
        assert_eq!(names, ["ok", "not-converged", "unstable", "over-budget", "invalid"]);
        assert_eq!(serde_json::to_string(&CaseStatus::OverBudget).unwrap(), "\"over-budget\"");
    }
}
