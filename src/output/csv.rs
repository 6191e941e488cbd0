//! Time series as CSV, units in the headers.

use crate::flow::hsmac::FlowSnapshot;
use crate::sim::SeriesRow;

/// Column headers of the series CSV.
pub const SERIES_HEADERS: [&str; 8] = [
    "time_s",
    "front_position_mm",
    "wetted_length_mm",
    "tip_travel_mm",
    "front_point_travel_mm",
    "design_hash",
    "bmac_version",
    "midplane_travel_mm",
];

/// Where a table comes from: the design's hash and the bmac version, repeated on every row so
/// that any row traces back to its inputs.
#[derive(Debug, Clone, Copy)]
pub struct Provenance<'a> {
    /// `DesignInputs::hash` of the design.
    pub design_hash: &'a str,
}

/// The series as CSV text.
pub fn series_csv(rows: &[SeriesRow], from: Provenance) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(SERIES_HEADERS)?;
    for r in rows {
        w.write_record([
            format!("{:.9e}", r.time),
            format!("{:.9e}", r.front_position * 1e3),
            format!("{:.9e}", r.wetted_length * 1e3),
            format!("{:.9e}", r.tip_travel * 1e3),
            format!("{:.9e}", r.front_point_travel * 1e3),
            from.design_hash.to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
            format!("{:.9e}", r.midplane_travel * 1e3),
        ])?;
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}

/// Column headers of the fields CSV (one row per cell and time).
pub const FIELD_HEADERS: [&str; 7] =
    ["time_s", "x_mm", "pressure_pa", "saturation", "darcy_velocity_mm_per_s", "design_hash", "bmac_version"];

/// Pressure, saturation and Darcy velocity (mean of the cell's two faces) per cell and time.
pub fn fields_csv(snapshots: &[FlowSnapshot], from: Provenance) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(FIELD_HEADERS)?;
    for s in snapshots {
        for i in 0..s.centres.len() {
            let u = 0.5 * (s.darcy_velocity[i] + s.darcy_velocity[i + 1]);
            w.write_record([
                format!("{:.9e}", s.time),
                format!("{:.9e}", s.centres[i] * 1e3),
                format!("{:.9e}", s.pressure[i]),
                format!("{:.9e}", s.saturation[i]),
                format!("{:.9e}", u * 1e3),
                from.design_hash.to_string(),
                env!("CARGO_PKG_VERSION").to_string(),
            ])?;
        }
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}
