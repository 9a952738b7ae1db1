//! Save a rule-base as a rule file, as every command that writes one does.

use std::path::Path;

use super::output;
use crate::error::Diagnostics;
use crate::language;
use crate::model::RuleBase;

/// Write `rb` to `path` in the canonical form (`friq fmt`'s), atomically: a temp file beside
/// it, then a rename (README "Commands"). The folder is created if missing. The text must read
/// back as a rule file before anything is written, so a bad rule-base never replaces a good
/// file. For front ends that hold a rule-base in memory (the Python package's `save`).
///
/// ```
/// let dir = tempfile::tempdir()?;
/// let mut rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// rb.rules.truncate(4);
/// let path = dir.path().join("four.frb");
/// friq::workflow::save(&rb, &path)?;
/// assert_eq!(friq::load(&path)?.rules.len(), 4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// A path that is a folder or cannot be written, or a rule-base whose text does not read back.
pub fn save(rb: &RuleBase, path: &Path) -> Result<(), Diagnostics> {
    output::prepare_file(path)?;
    let text = language::print(rb);
    crate::check::parse_str(&path.display().to_string(), &text)?;
    crate::output::write_atomic(path, text.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_saved_rule_base_reads_back_and_leaves_no_temp_file() {
        let seed = Path::new(env!("CARGO_MANIFEST_DIR")).join("rulebases/mountaincar.frb");
        let rb = crate::check::load(&seed).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("sub/saved.frb");
        save(&rb, &out).unwrap();
        assert_eq!(crate::check::load(&out).unwrap().rules, rb.rules);
        assert_eq!(
            std::fs::read_dir(dir.path().join("sub")).unwrap().count(),
            1
        );
        let err = save(&rb, dir.path()).unwrap_err().to_string();
        assert!(err.contains("is a folder"), "{err}");
    }
}
