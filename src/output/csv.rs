//! Time series as CSV, units in the headers.

use crate::sim::SeriesRow;

/// Column headers of the series CSV.
pub const SERIES_HEADERS: [&str; 5] =
    ["time_s", "front_position_mm", "wetted_length_mm", "tip_travel_mm", "front_point_travel_mm"];

/// The series as CSV text.
pub fn series_csv(rows: &[SeriesRow]) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(SERIES_HEADERS)?;
    for r in rows {
        w.write_record([
            format!("{:.9e}", r.time),
            format!("{:.9e}", r.front_position * 1e3),
            format!("{:.9e}", r.wetted_length * 1e3),
            format!("{:.9e}", r.tip_travel * 1e3),
            format!("{:.9e}", r.front_point_travel * 1e3),
        ])?;
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}
