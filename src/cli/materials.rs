//! `bmac materials`: list the catalog.

use clap::Args;

use super::{load_catalog, to_json, Cli, CliError, Format};
use crate::design::catalog::Sourced;

/// Arguments of `bmac materials`.
#[derive(Debug, Args)]
pub struct MaterialsArgs {
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

fn line(out: &mut String, key: &str, v: &Sourced) {
    let value = if v.value != 0.0 && v.value.abs() < 1e-3 { format!("{:e}", v.value) } else { format!("{}", v.value) };
    out.push_str(&format!("    {key:<24} {value:>12}  {:<9} {}\n", v.quality.as_str(), v.source));
}

/// Run the command.
pub fn execute(cli: &Cli, args: &MaterialsArgs) -> Result<String, CliError> {
    let c = load_catalog(cli)?;
    if args.format == Format::Json {
        return Ok(to_json(&c));
    }
    let mut out = String::new();
    for (section, entries) in c.sections() {
        let title = match section {
            "paper" => "paper grades",
            "tape" => "tapes",
            _ => "fluids",
        };
        out.push_str(&format!("{}{title}\n", if out.is_empty() { "" } else { "\n" }));
        for (name, description, properties) in entries {
            out.push_str(&format!("  {name}: {description}\n"));
            for (key, v, _) in properties {
                line(&mut out, key, v);
            }
        }
    }
    Ok(out)
}
