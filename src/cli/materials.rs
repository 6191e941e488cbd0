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
    out.push_str(&format!("    {key:<24} {:>12}  {:<9} {}\n", format!("{}", v.value), v.quality.as_str(), v.source));
}

/// Run the command.
pub fn execute(cli: &Cli, args: &MaterialsArgs) -> Result<String, CliError> {
    let c = load_catalog(cli)?;
    if args.format == Format::Json {
        return Ok(to_json(&c));
    }
    let mut out = String::from("paper grades\n");
    for (name, e) in &c.paper {
        out.push_str(&format!("  {name}: {}\n", e.description));
        for (k, v) in [
            ("thickness_um", &e.thickness_um),
            ("basis_weight_g_m2", &e.basis_weight_g_m2),
            ("porosity", &e.porosity),
            ("modulus_dry_mpa", &e.modulus_dry_mpa),
            ("modulus_wet_mpa", &e.modulus_wet_mpa),
            ("hygro_strain_max", &e.hygro_strain_max),
            ("hygro_strain_exponent", &e.hygro_strain_exponent),
            ("washburn_mm2_per_s", &e.washburn_mm2_per_s),
            ("permeability_m2", &e.permeability_m2),
        ] {
            line(&mut out, k, v);
        }
    }
    out.push_str("\ntapes\n");
    for (name, e) in &c.tape {
        out.push_str(&format!("  {name}: {}\n", e.description));
        for (k, v) in
            [("thickness_um", &e.thickness_um), ("modulus_mpa", &e.modulus_mpa), ("density_kg_m3", &e.density_kg_m3)]
        {
            line(&mut out, k, v);
        }
    }
    out.push_str("\nfluids\n");
    for (name, e) in &c.fluid {
        out.push_str(&format!("  {name}: {}\n", e.description));
        for (k, v) in [
            ("density_kg_m3", &e.density_kg_m3),
            ("viscosity_mpa_s", &e.viscosity_mpa_s),
            ("surface_tension_mn_m", &e.surface_tension_mn_m),
            ("contact_angle_deg", &e.contact_angle_deg),
            ("swelling_factor", &e.swelling_factor),
        ] {
            line(&mut out, k, v);
        }
    }
    Ok(out)
}
