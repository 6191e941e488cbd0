//! `bmac init [--template NAME] PATH`: write a commented starter design (or sweep file).

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use crate::files::write_atomic;

/// Starter files, from `templates/`: (name, description, text).
pub const TEMPLATES: [(&str, &str, &str); 3] = [
    ("basic", "one strip fed at the clamp, no delay channel", include_str!("../../templates/basic.toml")),
    (
        "delay-channel",
        "a strip fed through a delay channel of two widths",
        include_str!("../../templates/delay-channel.toml"),
    ),
    (
        "sweep",
        "a sweep file: vary the delay channel and the strip, rank the cases (base valve.toml beside it)",
        include_str!("../../templates/sweep.toml"),
    ),
];

/// Arguments of `bmac init`.
#[derive(Debug, Args)]
pub struct InitArgs {
    /// Where to write the design file.
    pub path: PathBuf,
    /// Template name (basic, delay-channel, sweep).
    #[arg(long, default_value = "basic")]
    pub template: String,
    /// Overwrite an existing file.
    #[arg(long)]
    pub force: bool,
}

/// Run the command.
pub fn execute(args: &InitArgs) -> Result<String, CliError> {
    let Some((_, _, text)) = TEMPLATES.iter().find(|(n, _, _)| *n == args.template) else {
        let names: Vec<&str> = TEMPLATES.iter().map(|t| t.0).collect();
        let hint = crate::design::error::nearest(&args.template, names.iter().copied())
            .map(|n| format!("; did you mean `{n}`?"))
            .unwrap_or_default();
        return Err(CliError::Usage(format!(
            "unknown template `{}`{hint} (templates: {})",
            args.template,
            names.join(", ")
        )));
    };
    write_atomic(&args.path, text.as_bytes(), args.force)?;
    Ok(format!("wrote {} (template {})\n", args.path.display(), args.template))
}
