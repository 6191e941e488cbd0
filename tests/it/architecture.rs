//! The layering of the crate: the physics and numerics (`materials`, `flow`, `beam`, `sim`,
//! `numerics`) know nothing of files, terminals or the test oracle — none of their modules
//! names `analytic`, `design`, `output`, `cli` or `sweep`.

use std::path::Path;

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn physics_layers_import_no_files_terminals_or_oracle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let forbidden = ["analytic", "design", "output", "cli", "sweep"];
    let mut checked = 0;
    for layer in ["materials", "flow", "beam", "sim", "numerics"] {
        let mut files = Vec::new();
        rust_files(&src.join(layer), &mut files);
        for file in files {
            let text = std::fs::read_to_string(&file).unwrap();
            for (n, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for name in forbidden {
                    let used = code.contains(&format!("crate::{name}")) || code.contains(&format!("bmac::{name}"));
                    assert!(!used, "{}:{}: the {layer} layer uses `{name}`: {line}", file.display(), n + 1);
                }
            }
            checked += 1;
        }
    }
    assert!(checked >= 25, "only {checked} files checked");
}
