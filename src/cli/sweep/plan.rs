//! `bmac sweep plan`: every case's index, id and values as CSV; and the Saltelli plan of
//! `bmac sensitivity`.

use crate::cli::{Cli, CliError};
use crate::files::atomic::check_writable;
use crate::files::write_atomic;
use crate::sweep::results::push_csv_text;
use crate::sweep::{self};

use super::{load, sampler_text, Loaded, PlanArgs};

pub(super) fn plan(cli: &Cli, args: &PlanArgs) -> Result<String, CliError> {
    let loaded = load(cli, &args.sweep)?;
    check_writable(&args.out, args.force)?;
    let ids = loaded.ids();
    let mut text = String::new();
    text.push_str("case_index,case_id");
    for k in loaded.plan.keys() {
        text.push(',');
        push_csv_text(&mut text, k);
    }
    text.push('\n');
    // The plan file is written whole (atomically); it holds no results, about 40 bytes a case.
    let mut values = Vec::new();
    let mut scratch = String::new();
    let mut ryu = ryu::Buffer::new();
    for k in 0..loaded.plan.len() {
        loaded.plan.fill(k, &mut values);
        let id = ids.id(&values, &mut scratch);
        text.push_str(&k.to_string());
        text.push(',');
        text.push_str(std::str::from_utf8(&id).unwrap_or(""));
        for v in &values {
            text.push(',');
            match v {
                sweep::ParamValue::Number(x) => text.push_str(ryu.format_finite(*x + 0.0)),
                sweep::ParamValue::Name(n) => push_csv_text(&mut text, n),
            }
        }
        text.push('\n');
    }
    write_atomic(&args.out, text.as_bytes(), args.force)?;
    Ok(format!(
        "wrote {} ({} cases, {})\n",
        args.out.display(),
        loaded.plan.len(),
        sampler_text(&loaded.sweep, &loaded.plan)
    ))
}

/// `loaded` made the Saltelli sweep of `n` rows that `bmac sensitivity` runs
/// ([`crate::sweep::study::into_saltelli`]).
pub fn into_saltelli(loaded: Loaded, n: u64) -> Result<(Loaded, Vec<String>), CliError> {
    Ok(crate::sweep::study::into_saltelli(loaded, n)?)
}
